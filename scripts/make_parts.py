"""Generate the part meshes of the reference cells (binary STL, metres), deterministically.

    python scripts/make_parts.py           # write cells/<cell>/<part>.stl and print a report
    python scripts/make_parts.py --check   # verify the committed files equal freshly generated ones

Parts (all closed solids, outward normals):
  kr210-liner/liner.stl        pressure-vessel liner: cylinder r 0.3 m × 1.2 m + hemispherical domes,
                               axis = part X, centre at the origin (total length 1.8 m); 96 segments
                               around, 24 per dome quarter, 60 along the cylinder: edge chord error
                               0.16 mm, largest face deviation 0.32 mm, about 1 MB
  irb6700-mold/mold.stl        solid mold block 1.2 × 0.8 m, flat bottom at z = 0, saddle-shaped
                               lay-up surface on top: z = 0.15 + x²/(2·2.5) − y²/(2·2.0)
  planar-2r/contour_plate.stl  elliptic plate 0.6 × 0.4 m (semi-axes 0.3, 0.2), z = 0 … 0.05;
                               its side wall is the contour to follow
"""

import argparse
import io
import sys
from pathlib import Path

import numpy as np
import trimesh

CELLS = Path(__file__).resolve().parents[1] / "cells"
MAX_BYTES = 2_000_000

# Liner: cylinder radius, cylindrical length, segments around, along the cylinder, per dome quarter.
LINER_R, LINER_L = 0.3, 1.2
LINER_N_AROUND, LINER_N_CYL, LINER_N_DOME = 96, 60, 24
# Mold: footprint, top surface z = H0 + x²/(2 RX) − y²/(2 RY) (saddle), grid segments.
MOLD_X, MOLD_Y, MOLD_H0, MOLD_RX, MOLD_RY = 1.2, 0.8, 0.15, 2.5, 2.0
MOLD_NX, MOLD_NY = 60, 40
# Contour plate: ellipse semi-axes, thickness, segments around.
PLATE_A, PLATE_B, PLATE_T, PLATE_N = 0.3, 0.2, 0.05, 360


def liner():
    """Revolve the profile (pole → dome → cylinder → dome → pole) about the X axis."""
    r, h = LINER_R, LINER_L / 2
    th = np.linspace(0.0, np.pi / 2, LINER_N_DOME + 1)[1:]            # dome angle from the pole
    left = np.stack([-h - r * np.cos(th), r * np.sin(th)], axis=1)      # ends at (-h, r)
    cyl = np.stack([np.linspace(-h, h, LINER_N_CYL + 1)[1:-1], np.full(LINER_N_CYL - 1, r)], axis=1)
    right = left[::-1] * [-1.0, 1.0]                                    # starts at (h, r)
    ring_profile = np.concatenate([left, cyl, right])                   # (R, 2): x, radius
    phi = 2 * np.pi * np.arange(LINER_N_AROUND) / LINER_N_AROUND
    x = np.repeat(ring_profile[:, 0], LINER_N_AROUND)
    rr = np.repeat(ring_profile[:, 1], LINER_N_AROUND)
    ph = np.tile(phi, len(ring_profile))
    rings = np.stack([x, rr * np.cos(ph), rr * np.sin(ph)], axis=1)
    poles = np.array([[-h - r, 0.0, 0.0], [h + r, 0.0, 0.0]])
    v = np.concatenate([rings, poles])
    n, R = LINER_N_AROUND, len(ring_profile)
    p0, p1 = len(rings), len(rings) + 1
    j = np.arange(n)
    jn = (j + 1) % n
    faces = [np.stack([np.full(n, p0), jn, j], axis=1)]                 # fan at the -X pole
    for i in range(R - 1):                                              # quad bands
        a, b, c, d = i * n + j, i * n + jn, (i + 1) * n + jn, (i + 1) * n + j
        faces += [np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)]
    last = (R - 1) * n
    faces.append(np.stack([np.full(n, p1), last + j, last + jn], axis=1))  # fan at the +X pole
    return v, np.concatenate(faces)


def liner_error(points):
    """Distance of points from the exact liner surface (cylinder + spherical domes)."""
    r, h = LINER_R, LINER_L / 2
    x = points[:, 0]
    rad = np.hypot(points[:, 1], points[:, 2])
    xc = np.clip(x, -h, h)                        # nearest point on the axis segment
    return np.abs(np.hypot(x - xc, rad) - r)


def mold():
    """Solid block: saddle top grid, vertical walls, flat bottom fanned from its centre."""
    xs = np.linspace(-MOLD_X / 2, MOLD_X / 2, MOLD_NX + 1)
    ys = np.linspace(-MOLD_Y / 2, MOLD_Y / 2, MOLD_NY + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    top = np.stack([X.ravel(), Y.ravel(), mold_z(X, Y).ravel()], axis=1)
    idx = np.arange(len(top)).reshape(X.shape)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    c, d = idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    faces = [np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)]  # normals +Z
    # boundary loop of the top grid, counter-clockwise seen from +Z
    loop = np.concatenate([idx[:, 0], idx[-1, 1:], idx[-2::-1, -1], idx[0, -2:0:-1]])
    bottom = top[loop] * [1.0, 1.0, 0.0]
    centre = len(top) + len(bottom)
    v = np.concatenate([top, bottom, [[0.0, 0.0, 0.0]]])
    k = np.arange(len(loop))
    kn = (k + 1) % len(loop)
    bk, bkn = len(top) + k, len(top) + kn
    faces += [np.stack([bk, bkn, loop[kn]], axis=1), np.stack([bk, loop[kn], loop[k]], axis=1)]  # walls
    faces.append(np.stack([np.full(len(k), centre), bkn, bk], axis=1))                        # bottom
    return v, np.concatenate(faces)


def mold_z(x, y):
    """Lay-up surface height: saddle with radii 2.5 m (along X, concave up) and 2.0 m (along Y)."""
    return MOLD_H0 + x**2 / (2 * MOLD_RX) - y**2 / (2 * MOLD_RY)


def mold_error(points):
    """Height error of top-surface points (walls and bottom are exact planes)."""
    on_top = points[:, 2] > mold_z(points[:, 0], points[:, 1]) - 1e-3
    err = np.zeros(len(points))
    err[on_top] = np.abs(points[on_top, 2] - mold_z(points[on_top, 0], points[on_top, 1]))
    return err


def plate():
    """Elliptic extrusion: top and bottom caps fanned from their centres, side wall of quads."""
    t = 2 * np.pi * np.arange(PLATE_N) / PLATE_N
    ring = np.stack([PLATE_A * np.cos(t), PLATE_B * np.sin(t)], axis=1)  # counter-clockwise
    n = PLATE_N
    v = np.concatenate([np.c_[ring, np.zeros(n)], np.c_[ring, np.full(n, PLATE_T)],
                        [[0.0, 0.0, 0.0], [0.0, 0.0, PLATE_T]]])
    k = np.arange(n)
    kn = (k + 1) % n
    faces = [np.stack([np.full(n, 2 * n), kn, k], axis=1),               # bottom, normal -Z
             np.stack([np.full(n, 2 * n + 1), n + k, n + kn], axis=1),   # top, normal +Z
             np.stack([k, kn, n + kn], axis=1), np.stack([k, n + kn, n + k], axis=1)]  # wall
    return v, np.concatenate(faces)


def plate_error(points):
    """Radial distance of wall points from the exact ellipse (caps are exact planes)."""
    x, y = points[:, 0], points[:, 1]
    s = np.hypot(x / PLATE_A, y / PLATE_B)         # 1 on the ellipse
    on_wall = s > 0.99
    err = np.zeros(len(points))
    err[on_wall] = np.hypot(x, y)[on_wall] * np.abs(1 - 1 / s[on_wall])
    return err


PARTS = {  # file under cells/ → (generator, exact-surface error function, header text)
    "kr210-liner/liner.stl": (liner, liner_error, "pressure-vessel liner r0.3 L1.8"),
    "irb6700-mold/mold.stl": (mold, mold_error, "saddle mold block 1.2 x 0.8"),
    "planar-2r/contour_plate.stl": (plate, plate_error, "elliptic contour plate 0.6 x 0.4 x 0.05"),
}


def stl_bytes(vertices, faces, header):
    """Binary STL (float32, normals from the float32 vertices); byte-identical for equal input."""
    tri = vertices.astype(np.float32)[faces]                        # (F, 3, 3)
    t64 = tri.astype(np.float64)
    nrm = np.cross(t64[:, 1] - t64[:, 0], t64[:, 2] - t64[:, 0])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    rec = np.zeros(len(faces), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec["n"], rec["v"] = nrm, tri
    head = f"fpcell make_parts.py: {header} (m)".encode().ljust(80, b" ")
    return head + np.uint32(len(faces)).astype("<u4").tobytes() + rec.tobytes()


def quality(data, error_fn):
    """Load the STL bytes back with trimesh and measure what the cells rely on."""
    m = trimesh.load(io.BytesIO(data), file_type="stl")
    tri = m.triangles
    w = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, 1, 1], [1, 0, 1], [1, 1, 1],
                  [2, 1, 1], [1, 2, 1], [1, 1, 2]], dtype=float)
    w /= w.sum(axis=1, keepdims=True)                               # barycentric sample points
    pts = np.einsum("sk,fkd->fsd", w, tri).reshape(-1, 3)
    return {"triangles": len(m.faces), "bytes": len(data), "watertight": m.is_watertight,
            "winding": m.is_winding_consistent, "volume_m3": m.volume,
            "min_area_m2": float(m.area_faces.min()), "max_error_m": float(error_fn(pts).max()),
            "extents_m": m.extents}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed files, write nothing")
    args = ap.parse_args(argv)
    ok = True
    for rel, (make, error_fn, header) in PARTS.items():
        v, f = make()
        data = stl_bytes(v, f, header)
        q = quality(data, error_fn)
        good = (q["watertight"] and q["winding"] and q["volume_m3"] > 0 and q["min_area_m2"] > 1e-8
                and q["bytes"] <= MAX_BYTES)
        path = CELLS / rel
        if args.check:
            same = path.is_file() and path.read_bytes() == data
            status = "same" if same else ("DIFFERS" if path.is_file() else "MISSING")
            good = good and same
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
            status = "written"
        ok = ok and good
        ext = " × ".join(f"{e:.3f}" for e in q["extents_m"])
        print(f"{rel}: {status}; {q['triangles']} triangles, {q['bytes']} bytes, extents {ext} m, "
              f"watertight {q['watertight']}, winding consistent {q['winding']}, "
              f"volume {q['volume_m3']:.5f} m³, min face area {q['min_area_m2']:.2e} m², "
              f"max deviation from the exact surface {q['max_error_m'] * 1e3:.3f} mm"
              + ("" if good else "  <-- FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
