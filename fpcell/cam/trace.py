"""Geodesic tracing across triangles: go straight on the surface from a point and a direction.

Inside a triangle the path is a straight segment; at an edge the neighbour triangle is unfolded
into the plane of the current one, so the path keeps its angle to the crossed edge. The trace
ends at a mesh boundary edge, at a length limit (always given: a closed mesh has no end) or
when a stop predicate says so. A path that would hit a vertex exactly is nudged to one side of
it by 1e-9 of the edge length (deterministic), so it always goes on. Metres, part frame.

Each triangle gets a 2-D frame (origin at its first vertex, x along its first edge); the walk
works on those 2-D coordinates with plain Python floats, which for three edges per step is much
faster than small numpy arrays. Crossing points are turned into 3-D in bulk.
"""

import weakref
from collections.abc import Callable

import numpy as np

from fpcell.cam.surface import Surface, SurfaceCurve

VERTEX_NUDGE = 1e-9   # fraction of an edge kept between a crossing and the edge's ends
MERGE = 1e-8          # a step shorter than this fraction of the edge adds no point
MAX_STALLS = 1000     # steps in a row without progress before the trace gives up
CHUNK = 256           # crossings traced between two calls of the stop predicate

_tracers: "weakref.WeakKeyDictionary[Surface, Tracer]" = weakref.WeakKeyDictionary()


def tracer(surface: Surface) -> "Tracer":
    """The surface's `Tracer`, built on first use and cached for the life of the surface."""
    t = _tracers.get(surface)
    if t is None:
        t = _tracers[surface] = Tracer(surface)
    return t


class Tracer:
    """Geodesic tracer of one surface: per-triangle 2-D frames and the triangle across each edge.

    Half-edge ``h = 3·face + k`` is the face's edge from corner k to corner k+1 (mod 3).
    """

    def __init__(self, surface: Surface):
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
        self.surface = surface
        self._origin, self._x, self._y = tri[:, 0], x, y
        self._corners = corners
        self._v0 = faces.ravel()                                       # (3F,) start vertex of each half-edge
        self._v1 = np.roll(faces, -1, axis=1).ravel()
        # plain-Python tables for the walk
        self._px, self._py = corners[..., 0].ravel().tolist(), corners[..., 1].ravel().tolist()
        self._ux, self._uy = unit[..., 0].ravel().tolist(), unit[..., 1].ravel().tolist()
        self._len = length.ravel().tolist()
        self._twin = _twins(faces).tolist()

    def trace(self, face: int, point: np.ndarray, direction: np.ndarray, max_length: float,
              stop: Callable[[np.ndarray], np.ndarray] | None = None) -> SurfaceCurve:
        """Trace from ``point`` (3,) m on triangle ``face`` along ``direction`` (3,) (projected into
        the triangle's plane) for at most ``max_length`` m.

        ``stop`` (optional) is called every few hundred crossings with the points traced so far
        (n, 3) and returns a bool mask (n,): the trace ends at the first True point. Returns the
        polyline with one point per edge crossing plus start and end; ``faces[i]`` is the triangle
        holding the segment from point i to i+1 (the last point's own triangle for the last).
        Raises ValueError for a direction (nearly) normal to the triangle.
        """
        d = np.asarray(direction, float)
        dx, dy = float(d @ self._x[face]), float(d @ self._y[face])
        norm = np.hypot(dx, dy)
        if not norm > 1e-9 * np.linalg.norm(d):
            raise ValueError("the trace direction is normal to the surface (or zero)")
        dx, dy = dx / norm, dy / norm
        qx, qy = self._inside(face, np.asarray(point, float))
        start = self._origin[face] + qx * self._x[face] + qy * self._y[face]

        px, py, ux, uy, ln, twin = self._px, self._py, self._ux, self._uy, self._len, self._twin
        crossed, params, faces = [], [], [face]       # half-edge and edge parameter per crossing
        points = [start[None]]                        # 3-D chunks, filled every CHUNK crossings
        f, entry, remaining, stalls, end = face, -1, float(max_length), 0, None
        while True:
            base = 3 * f
            t, h = np.inf, -1
            for k in (0, 1, 2):                       # leave through the nearest edge ahead
                if k == entry:
                    continue
                e = base + k
                out = dx * uy[e] - dy * ux[e]         # speed along the edge's outward normal
                if out > 0.0:
                    te = ((px[e] - qx) * uy[e] - (py[e] - qy) * ux[e]) / out
                    if te < t:
                        t, h = te, e
            if h < 0:                                 # grazing an edge: no way ahead (numerically)
                break
            t = max(t, 0.0)
            if t >= remaining:
                end = (qx + remaining * dx, qy + remaining * dy)
                break
            remaining -= t
            s = ((qx + t * dx - px[h]) * ux[h] + (qy + t * dy - py[h]) * uy[h]) / ln[h]
            s = min(max(s, VERTEX_NUDGE), 1.0 - VERTEX_NUDGE)
            g = twin[h]
            progress = t > MERGE * ln[h]
            if progress or g < 0:
                crossed.append(h)
                params.append(s)
                faces.append(f if g < 0 else g // 3)
                stalls = 0
            else:                                     # too short to be a point: only change face
                faces[-1] = g // 3
                stalls += 1
            if g < 0 or stalls > MAX_STALLS:
                break
            along = dx * ux[h] + dy * uy[h]           # unfold: keep the angle to the crossed edge
            across = dx * uy[h] - dy * ux[h]
            dx, dy = -(along * ux[g] + across * uy[g]), -(along * uy[g] - across * ux[g])
            back = (1.0 - s) * ln[g]
            qx, qy = px[g] + back * ux[g], py[g] + back * uy[g]
            f, entry = g // 3, g - 3 * (g // 3)
            if stop is not None and len(crossed) % CHUNK == 0 and progress:
                points.append(self._crossings(crossed[-CHUNK:], params[-CHUNK:]))
                hit = np.flatnonzero(stop(np.concatenate(points)))
                if hit.size:
                    return _curve(np.concatenate(points)[:hit[0] + 1], faces[:hit[0] + 1])

        done = (len(points) - 1) * CHUNK
        points.append(self._crossings(crossed[done:], params[done:]))
        if end is not None:
            points.append((self._origin[f] + end[0] * self._x[f] + end[1] * self._y[f])[None])
            faces.append(f)
        pts = np.concatenate(points)
        if stop is not None:
            hit = np.flatnonzero(stop(pts))
            if hit.size:
                return _curve(pts[:hit[0] + 1], faces[:hit[0] + 1])
        return _curve(pts, faces)

    def _inside(self, face: int, point: np.ndarray) -> tuple[float, float]:
        """2-D coordinates of ``point`` in the triangle's frame, moved onto the triangle if outside."""
        rel = point - self._origin[face]
        q = np.array([rel @ self._x[face], rel @ self._y[face]])
        c = self._corners[face]
        m = np.column_stack([c[1] - c[0], c[2] - c[0]])
        b = np.linalg.solve(m, q - c[0])
        bary = np.clip([1.0 - b.sum(), b[0], b[1]], 0.0, None)
        q = (bary / bary.sum()) @ c
        return float(q[0]), float(q[1])

    def _crossings(self, half_edges: list[int], params: list[float]) -> np.ndarray:
        """3-D points (n, 3) at parameters along half-edges."""
        v = self.surface.mesh.vertices
        h = np.asarray(half_edges, int)
        s = np.asarray(params, float)[:, None]
        return v[self._v0[h]] * (1.0 - s) + v[self._v1[h]] * s


def _twins(faces: np.ndarray) -> np.ndarray:
    """Half-edge across each half-edge (3F,), -1 on a boundary (the mesh is manifold and
    consistently wound, so a shared edge is walked in opposite directions)."""
    v0, v1 = faces.ravel(), np.roll(faces, -1, axis=1).ravel()
    n = int(faces.max()) + 1
    key = v0.astype(np.int64) * n + v1
    order = np.argsort(key)
    sorted_keys = key[order]
    reverse = v1.astype(np.int64) * n + v0
    pos = np.searchsorted(sorted_keys, reverse).clip(max=len(key) - 1)
    found = sorted_keys[pos] == reverse
    return np.where(found, order[pos], -1)


def _curve(points: np.ndarray, faces: list[int]) -> SurfaceCurve:
    return SurfaceCurve(points, np.asarray(faces[:len(points)], int))
