"""Geodesic tracing across triangles: go straight on the surface from a point and a direction.

Inside a triangle the path is a straight segment. Its direction is carried along the path by
the surface's smooth normals: from one edge crossing to the next it turns only with the normal
(the smallest rotation taking one normal to the next, i.e. parallel transport: no turning within
the tangent plane), and in each triangle it is that direction turned into the triangle's plane.
The normals are blended per triangle corner from the triangles around the vertex that are
within 30° of it, so creases (a cylinder's rim, a mold's edge) stay sharp. Where the normal is
the face normal (flat or truly faceted parts) this is exactly unfolding the next triangle across
the edge (the path keeps its angle to the crossed edge); on the mesh of a smooth part it follows
the smooth surface's geodesic far more closely than unfolding alone, whose curvature sits in the
vertices and bends paths passing near them. Should the turned direction point back over the
edge just crossed (a very coarse mesh), that step unfolds instead.

A path that meets a vertex (within 1e-5 of an edge length) goes through it, into the triangle
around it that its direction points into. The trace ends at a mesh boundary (edge or vertex),
at a length limit (always given: a closed mesh has no end) or when a stop predicate says so.
Metres, radians, part frame.

Each triangle gets a 2-D frame (origin at its first corner, x along its first edge); the walk
runs on plain Python floats, which for three edges per step is much faster than small numpy
arrays. Crossing points are turned into 3-D in bulk.
"""

import math
import weakref
from collections.abc import Callable

import numpy as np

from fpcell.cam.surface import Surface, SurfaceCurve

SNAP = 1e-5           # a crossing this close to an edge's end (× edge length) goes through the vertex
MAX_STALLS = 1000     # steps in a row too short to add a point before the trace gives up
CHUNK = 256           # crossings traced between two calls of the stop predicate
CREASE = np.radians(30.0)  # triangles meeting at a vertex at more than this don't share a normal
_OTHER = ((1, 2), (0, 2), (0, 1))   # edges to leave by after entering through edge k
_OPPOSITE = ((1,), (2,), (0,))      # the edge to leave by from corner k

Vec = tuple[float, float, float]

_tracers: "weakref.WeakKeyDictionary[Surface, dict[float, Tracer]]" = weakref.WeakKeyDictionary()


def tracer(surface: Surface, crease: float = CREASE) -> "Tracer":
    """The surface's `Tracer` for ``crease``, built on first use and cached for the life of the surface."""
    by_crease = _tracers.setdefault(surface, {})
    if crease not in by_crease:
        by_crease[crease] = Tracer(surface, crease)
    return by_crease[crease]


class Tracer:
    """Geodesic tracer of one surface: per-triangle 2-D frames, the triangle across each edge and
    the triangles around each vertex.

    Half-edge ``h = 3·face + k`` is the face's edge from corner k to corner k+1 (mod 3); corners
    run counter-clockwise seen from outside (along the face normal). ``crease`` rad: triangles
    meeting at a vertex at a larger angle keep their normals apart; 0 makes every edge a crease,
    so the direction is carried by unfolding alone (the exact geodesic of the faceted surface).
    """

    def __init__(self, surface: Surface, crease: float = CREASE):
        mesh = surface.mesh
        faces = np.asarray(mesh.faces)
        tri = np.asarray(mesh.vertices)[faces]                        # (F, 3, 3)
        x = tri[:, 1] - tri[:, 0]
        x /= np.linalg.norm(x, axis=1, keepdims=True)
        y = np.cross(mesh.face_normals, x)
        rel = tri - tri[:, :1]
        corners = np.stack([np.einsum("fkd,fd->fk", rel, x), np.einsum("fkd,fd->fk", rel, y)], axis=-1)
        edge = np.roll(corners, -1, axis=1) - corners                  # (F, 3, 2)
        length = np.linalg.norm(edge, axis=2)
        unit = edge / length[..., None]
        twin = _twins(faces)
        v0 = faces.ravel()                                             # (3F,) vertex at corner k
        by_vertex = np.argsort(v0, kind="stable")                      # half-edges grouped by vertex
        self.surface = surface
        self._origin, self._corners = tri[:, 0], corners
        self._v0, self._v1 = v0, np.roll(faces, -1, axis=1).ravel()
        # plain-Python tables for the walk
        self._px, self._py = corners[..., 0].ravel().tolist(), corners[..., 1].ravel().tolist()
        self._ux, self._uy = unit[..., 0].ravel().tolist(), unit[..., 1].ravel().tolist()
        self._len = length.ravel().tolist()
        self._twin = twin.tolist()
        self._angle = mesh.face_angles.ravel().tolist()               # rad at corner k
        self._ex, self._ey = [tuple(r) for r in x.tolist()], [tuple(r) for r in y.tolist()]
        self._normal = [tuple(r) for r in mesh.face_normals.tolist()]
        self._cnormal = [tuple(r) for r in _corner_normals(mesh, by_vertex, crease).tolist()]  # (3F,)
        self._next = (np.arange(3 * len(faces)) - np.arange(3 * len(faces)) % 3
                      + (np.arange(3 * len(faces)) + 1) % 3).tolist()   # half-edge after h in its face
        self._corner_of = v0.tolist()
        self._fan = by_vertex.tolist()
        self._fan_start = np.concatenate([[0], np.cumsum(np.bincount(v0, minlength=len(mesh.vertices)))]).tolist()
        self._boundary = np.isin(np.arange(len(mesh.vertices)), v0[twin < 0]).tolist()

    def trace(self, face: int, point: np.ndarray, direction: np.ndarray, max_length: float,
              stop: Callable[[np.ndarray], np.ndarray] | None = None) -> SurfaceCurve:
        """Trace from ``point`` (3,) m on triangle ``face`` along ``direction`` (3,) (projected into
        the tangent plane) for at most ``max_length`` m.

        ``stop`` (optional) is called every few hundred crossings with the points traced so far
        (n, 3) and returns a bool mask (n,): the trace ends at the first True point. Returns the
        polyline with one point per edge crossing plus start and end; ``faces[i]`` is the triangle
        holding the segment from point i to i+1 (the last point's own triangle for the last).
        Raises ValueError for a direction (nearly) normal to the surface.
        """
        begun = self._begin(face, np.asarray(point, float), np.asarray(direction, float))
        if begun is None:                              # from a boundary vertex, heading off the surface
            return SurfaceCurve(np.asarray(point, float)[None], np.array([face]))
        start, f, qx, qy, cands, dx, dy, d_s, n_p = begun

        px, py, ux, uy, ln, twin = self._px, self._py, self._ux, self._uy, self._len, self._twin
        cn, nxt = self._cnormal, self._next
        crossed, params, faces = [], [], [f]           # half-edge and parameter per crossing
        points = [start[None]]                         # 3-D chunks, filled every CHUNK crossings
        remaining, stalls, end = float(max_length), 0, None
        while True:
            base = 3 * f
            t, h = math.inf, -1
            for k in cands:                            # leave through the nearest edge ahead
                e = base + k
                out = dx * uy[e] - dy * ux[e]          # speed along the edge's outward normal
                if out > 0.0:
                    te = ((px[e] - qx) * uy[e] - (py[e] - qy) * ux[e]) / out
                    if te < t:
                        t, h = te, e
            if h < 0:                                  # grazing an edge: no way ahead (numerically)
                break
            t = max(t, 0.0)
            if t >= remaining:
                end = (qx + remaining * dx, qy + remaining * dy)
                break
            s = ((qx + t * dx - px[h]) * ux[h] + (qy + t * dy - py[h]) * uy[h]) / ln[h]
            through = s <= SNAP or s >= 1.0 - SNAP
            if through:                                # through the vertex
                corner = h - base if s <= SNAP else (h - base + 1) % 3
                t = math.hypot(px[base + corner] - qx, py[base + corner] - qy)
                s = 0.0 if s <= SNAP else 1.0
                n_q = cn[base + corner]
                left = self._from_vertex(base + corner, _turn(d_s, n_p, n_q), n_q)
                ahead = -1 if left is None else left[0]
            else:
                a, b = cn[h], cn[nxt[h]]
                n_q = _blend(a, b, s)
                d_s = _turn(d_s, n_p, n_q)
                n_p = n_q
                g = twin[h]
                ahead = -1 if g < 0 else g // 3
                if ahead >= 0 and (cn[g] != b or cn[nxt[g]] != a):    # a crease: the normal jumps
                    n_q = _blend(cn[nxt[g]], cn[g], s)
                    d_s = _turn(d_s, n_p, n_q)
                    n_p = n_q
            remaining = max(remaining - t, 0.0)
            if ahead < 0 or t > SNAP * ln[h]:
                crossed.append(h)
                params.append(s)
                faces.append(f if ahead < 0 else ahead)
                stalls = 0
            else:                                      # too short to be a point: only change face
                faces[-1] = ahead
                stalls += 1
            if ahead < 0 or stalls > MAX_STALLS:
                break
            if through:
                f, corner, dx, dy, d_s, n_p = left
                qx, qy, cands = px[3 * f + corner], py[3 * f + corner], _OPPOSITE[corner]
            else:
                along = dx * ux[h] + dy * uy[h]        # the unfolded direction, for the fallback
                across = dx * uy[h] - dy * ux[h]
                dx, dy = self._in_plane(ahead, d_s, n_p)
                if dx * uy[g] - dy * ux[g] >= 0.0:     # would go back over the edge: unfold
                    dx, dy = -(along * ux[g] + across * uy[g]), -(along * uy[g] - across * ux[g])
                back = (1.0 - s) * ln[g]
                qx, qy = px[g] + back * ux[g], py[g] + back * uy[g]
                f = ahead
                cands = _OTHER[g - 3 * f]
            if stop is not None and stalls == 0 and len(crossed) % CHUNK == 0:
                points.append(self._crossings(crossed[-CHUNK:], params[-CHUNK:]))
                hit = np.flatnonzero(stop(np.concatenate(points)))
                if hit.size:
                    return _curve(np.concatenate(points)[:hit[0] + 1], faces)

        done = (len(points) - 1) * CHUNK
        points.append(self._crossings(crossed[done:], params[done:]))
        if end is not None:
            points.append(self._point(f, *end)[None])
            faces.append(f)
        pts = np.concatenate(points)
        if stop is not None:
            hit = np.flatnonzero(stop(pts))
            if hit.size:
                return _curve(pts[:hit[0] + 1], faces)
        return _curve(pts, faces)

    def _begin(self, face: int, point: np.ndarray, d: np.ndarray) -> tuple | None:
        """Where the walk starts: (3-D start point, triangle, 2-D point, edges to leave by, unit
        2-D direction, surface direction, normal); on a vertex, in the triangle around it that
        ``d`` points into (None if that is off the surface)."""
        qx, qy, bary = self._inside(face, point)
        normal = bary @ np.asarray(self._cnormal[3 * face:3 * face + 3])
        normal /= np.linalg.norm(normal)
        d_s = d - (d @ normal) * normal                                # along the surface
        if not np.linalg.norm(d_s) > 1e-6 * np.linalg.norm(d):
            raise ValueError("the trace direction is normal to the surface (or zero)")
        d_s, n_p = tuple((d_s / np.linalg.norm(d_s)).tolist()), tuple(normal.tolist())
        corner = self._corner_at(face, qx, qy)
        if corner < 0:
            dx, dy = self._in_plane(face, d_s, n_p)
            return self._point(face, qx, qy), face, qx, qy, (0, 1, 2), dx, dy, d_s, n_p
        left = self._from_vertex(3 * face + corner, d_s, n_p)
        if left is None:
            return None
        f, k, dx, dy, d_s, n_p = left
        start = self.surface.mesh.vertices[self._corner_of[3 * face + corner]]
        return start, f, self._px[3 * f + k], self._py[3 * f + k], _OPPOSITE[k], dx, dy, d_s, n_p

    def _in_plane(self, face: int, d_s: Vec, n: Vec) -> tuple[float, float]:
        """Unit 2-D direction in the triangle's frame of the surface direction ``d_s`` at normal ``n``."""
        d = _turn(d_s, n, self._normal[face])
        ex, ey = self._ex[face], self._ey[face]
        dx, dy = d[0] * ex[0] + d[1] * ex[1] + d[2] * ex[2], d[0] * ey[0] + d[1] * ey[1] + d[2] * ey[2]
        norm = math.hypot(dx, dy)
        return dx / norm, dy / norm

    def _from_vertex(self, corner: int, d_s: Vec, n: Vec) -> tuple[int, int, float, float, Vec, Vec] | None:
        """Leave the vertex at half-edge ``corner`` (its start) along the surface direction ``d_s``
        at normal ``n``: into the triangle around the vertex whose corner the direction, turned to
        that corner's normal and into its plane, points into (or misses least). Returns (face, its
        corner at the vertex, unit 2-D direction there, surface direction, normal), or None where
        the direction heads off the surface from a boundary vertex."""
        v = self._corner_of[corner]
        best = (math.inf, -1, 0.0)
        for e in self._fan[self._fan_start[v]:self._fan_start[v + 1]]:
            dx, dy = self._in_plane(e // 3, _turn(d_s, n, self._cnormal[e]), self._cnormal[e])
            turn = math.atan2(self._ux[e] * dy - self._uy[e] * dx, self._ux[e] * dx + self._uy[e] * dy)
            miss = max(-turn, turn - self._angle[e], 0.0)
            if miss < best[0]:
                best = (miss, e, min(max(turn, 0.0), self._angle[e]))
        miss, e, turn = best
        if miss > 1e-9 and self._boundary[v]:
            return None
        c, s = math.cos(turn), math.sin(turn)
        return (e // 3, e % 3, c * self._ux[e] - s * self._uy[e], s * self._ux[e] + c * self._uy[e],
                _turn(d_s, n, self._cnormal[e]), self._cnormal[e])

    def _inside(self, face: int, point: np.ndarray) -> tuple[float, float, np.ndarray]:
        """2-D coordinates of ``point`` in the triangle's frame and its barycentric coordinates
        (3,), moved onto the triangle if outside."""
        rel = point - self._origin[face]
        q = np.array([rel @ self._ex[face], rel @ self._ey[face]])
        c = self._corners[face]
        b = np.linalg.solve(np.column_stack([c[1] - c[0], c[2] - c[0]]), q - c[0])
        bary = np.clip([1.0 - b.sum(), b[0], b[1]], 0.0, None)
        bary /= bary.sum()
        q = bary @ c
        return float(q[0]), float(q[1]), bary

    def _corner_at(self, face: int, qx: float, qy: float) -> int:
        """The corner of ``face`` at 2-D point (qx, qy) (within SNAP of its shortest edge), or -1."""
        reach = SNAP * min(self._len[3 * face:3 * face + 3])
        for k in (0, 1, 2):
            if math.hypot(self._px[3 * face + k] - qx, self._py[3 * face + k] - qy) <= reach:
                return k
        return -1

    def _point(self, face: int, qx: float, qy: float) -> np.ndarray:
        """3-D point (3,) at 2-D coordinates in the triangle's frame."""
        return self._origin[face] + qx * np.asarray(self._ex[face]) + qy * np.asarray(self._ey[face])

    def _crossings(self, half_edges: list[int], params: list[float]) -> np.ndarray:
        """3-D points (n, 3) at parameters along half-edges."""
        v = self.surface.mesh.vertices
        h = np.asarray(half_edges, int)
        s = np.asarray(params, float)[:, None]
        return v[self._v0[h]] * (1.0 - s) + v[self._v1[h]] * s


def _corner_normals(mesh, by_vertex: np.ndarray, crease: float) -> np.ndarray:
    """Unit normal (3F, 3) at each triangle corner: the corner-angle weighted mean of the normals
    of the triangles around its vertex within ``crease`` rad of the triangle's own (always
    including itself). ``by_vertex`` (3F,) orders the corners by vertex."""
    corner_vertex = mesh.faces.ravel()
    count = np.bincount(corner_vertex, minlength=len(mesh.vertices))
    first = np.concatenate([[0], np.cumsum(count)])[:-1]
    size = count[corner_vertex[by_vertex]]                             # per sorted corner: its fan size
    i = np.repeat(np.arange(len(by_vertex)), size)                     # all pairs in each fan
    j = first[corner_vertex[by_vertex]][i] + np.arange(len(i)) - np.repeat(np.cumsum(size) - size, size)
    ci, cj = by_vertex[i], by_vertex[j]
    fn = mesh.face_normals
    keep = (np.einsum("nd,nd->n", fn[ci // 3], fn[cj // 3]) >= np.cos(crease)) | (ci // 3 == cj // 3)
    ci, cj = ci[keep], cj[keep]
    weighted = fn[cj // 3] * mesh.face_angles.ravel()[cj, None]
    acc = np.stack([np.bincount(ci, weighted[:, d], len(by_vertex)) for d in range(3)], axis=1)
    return acc / np.linalg.norm(acc, axis=1, keepdims=True)


def _turn(v: Vec, a: Vec, b: Vec) -> Vec:
    """``v`` turned by the smallest rotation taking unit ``a`` to unit ``b`` (identity if opposite)."""
    c = 1.0 + a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    if c < 1e-12:
        return v
    w = (a[0] + b[0], a[1] + b[1], a[2] + b[2])
    k = (w[0] * v[0] + w[1] * v[1] + w[2] * v[2]) / c
    m = 2.0 * (a[0] * v[0] + a[1] * v[1] + a[2] * v[2])
    return (v[0] - k * w[0] + m * b[0], v[1] - k * w[1] + m * b[1], v[2] - k * w[2] + m * b[2])


def _blend(a: Vec, b: Vec, s: float) -> Vec:
    """Unit vector along (1 - s)·a + s·b."""
    v = ((1.0 - s) * a[0] + s * b[0], (1.0 - s) * a[1] + s * b[1], (1.0 - s) * a[2] + s * b[2])
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / n, v[1] / n, v[2] / n)


def _twins(faces: np.ndarray) -> np.ndarray:
    """Half-edge across each half-edge (3F,), -1 on a boundary (the mesh is manifold and
    consistently wound, so a shared edge is walked in opposite directions)."""
    v0, v1 = faces.ravel().astype(np.int64), np.roll(faces, -1, axis=1).ravel().astype(np.int64)
    n = int(faces.max()) + 1
    key = v0 * n + v1
    order = np.argsort(key)
    pos = np.searchsorted(key[order], v1 * n + v0).clip(max=len(key) - 1)
    return np.where(key[order][pos] == v1 * n + v0, order[pos], -1)


def _curve(points: np.ndarray, faces: list[int]) -> SurfaceCurve:
    return SurfaceCurve(points, np.asarray(faces[:len(points)], int))
