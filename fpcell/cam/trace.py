"""Geodesic tracing across triangles: go straight on the surface from a point and a direction.

Inside a triangle the path is a straight segment; at an edge the neighbour triangle is unfolded
into the plane of the current one, so the path keeps its angle to the crossed edge. A path that
meets a vertex (within 1e-5 of an edge length) goes through it and leaves it with equal angles
on both sides (half the vertex's total angle each side: the "straightest" continuation, which
keeps paths along vertex lines of structured meshes on those lines). The trace ends at a mesh
boundary (edge or vertex), at a length limit (always given: a closed mesh has no end) or when a
stop predicate says so. Metres, radians, part frame.

Each triangle gets a 2-D frame (origin at its first corner, x along its first edge); the walk
runs on those 2-D coordinates with plain Python floats, which for three edges per step is much
faster than small numpy arrays. Crossing points are turned into 3-D in bulk.
"""

import math
import weakref
from collections.abc import Callable

import numpy as np

from fpcell.cam.surface import Surface, SurfaceCurve

SNAP = 1e-5           # a crossing this close to an edge's end (× edge length) goes through the vertex
MAX_STALLS = 1000     # steps in a row too short to add a point before the trace gives up
CHUNK = 256           # crossings traced between two calls of the stop predicate
_OTHER = ((1, 2), (0, 2), (0, 1))   # edges to leave by after entering through edge k
_OPPOSITE = ((1,), (2,), (0,))      # the edge to leave by from corner k

_tracers: "weakref.WeakKeyDictionary[Surface, Tracer]" = weakref.WeakKeyDictionary()


def tracer(surface: Surface) -> "Tracer":
    """The surface's `Tracer`, built on first use and cached for the life of the surface."""
    t = _tracers.get(surface)
    if t is None:
        t = _tracers[surface] = Tracer(surface)
    return t


class Tracer:
    """Geodesic tracer of one surface: per-triangle 2-D frames and the triangle across each edge.

    Half-edge ``h = 3·face + k`` is the face's edge from corner k to corner k+1 (mod 3); corners
    run counter-clockwise seen from outside (along the face normal).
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
        twin = _twins(faces)
        angles = mesh.face_angles                                      # (F, 3) rad at each corner
        self.surface = surface
        self._faces, self._origin, self._x, self._y, self._corners = faces, tri[:, 0], x, y, corners
        self._v0 = faces.ravel()                                       # (3F,) corner k of each half-edge
        self._v1 = np.roll(faces, -1, axis=1).ravel()
        total = np.bincount(faces.ravel(), angles.ravel(), len(mesh.vertices))
        total[self._v0[twin < 0]] = np.nan                             # boundary vertex: open fan
        # plain-Python tables for the walk
        self._px, self._py = corners[..., 0].ravel().tolist(), corners[..., 1].ravel().tolist()
        self._ux, self._uy = unit[..., 0].ravel().tolist(), unit[..., 1].ravel().tolist()
        self._len = length.ravel().tolist()
        self._twin = twin.tolist()
        self._angle = angles.ravel().tolist()
        self._vertex = self._v0.tolist()
        self._total = total.tolist()                                   # (V,) angle around each vertex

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
        norm = math.hypot(dx, dy)
        if not norm > 1e-9 * np.linalg.norm(d):
            raise ValueError("the trace direction is normal to the surface (or zero)")
        dx, dy = dx / norm, dy / norm
        qx, qy = self._inside(face, np.asarray(point, float))
        start = self._origin[face] + qx * self._x[face] + qy * self._y[face]
        f, cands = face, (0, 1, 2)
        corner = self._corner_at(face, qx, qy)
        if corner >= 0:                                # start on a vertex: pick the triangle ahead
            start = self.surface.mesh.vertices[self._vertex[3 * face + corner]]
            left = self._from_vertex(face, corner, d)
            if left is None:                           # a boundary vertex, heading off the surface
                return SurfaceCurve(start[None], np.array([face]))
            f, corner, dx, dy = left
            qx, qy, cands = self._px[3 * f + corner], self._py[3 * f + corner], _OPPOSITE[corner]

        px, py, ux, uy, ln, twin = self._px, self._py, self._ux, self._uy, self._len, self._twin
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
            if through:                                # through the vertex, equal angles each side
                corner = h - base if s <= SNAP else (h - base + 1) % 3
                e = base + corner
                t = math.hypot(px[e] - qx, py[e] - qy)
                total = self._total[self._vertex[e]]
                left = None
                if not math.isnan(total):              # the way back, as an angle around the vertex
                    back = math.atan2(uy[e] * dx - ux[e] * dy, -ux[e] * dx - uy[e] * dy)
                    left = self._leave(f, corner, back + 0.5 * total)
                s = 0.0 if s <= SNAP else 1.0
                ahead = -1 if left is None else left[0]
            else:
                g = twin[h]
                ahead = -1 if g < 0 else g // 3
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
                f, corner, dx, dy = left
                qx, qy, cands = px[3 * f + corner], py[3 * f + corner], _OPPOSITE[corner]
            else:
                along = dx * ux[h] + dy * uy[h]        # unfold: keep the angle to the crossed edge
                across = dx * uy[h] - dy * ux[h]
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
            points.append((self._origin[f] + end[0] * self._x[f] + end[1] * self._y[f])[None])
            faces.append(f)
        pts = np.concatenate(points)
        if stop is not None:
            hit = np.flatnonzero(stop(pts))
            if hit.size:
                return _curve(pts[:hit[0] + 1], faces)
        return _curve(pts, faces)

    def _from_vertex(self, face: int, corner: int, d: np.ndarray) -> tuple[int, int, float, float] | None:
        """Leave the vertex at ``corner`` of ``face`` into the triangle around it that ``d`` (3,),
        projected into each triangle's plane, points into (or misses least): as `_leave`."""
        v = self._vertex[3 * face + corner]
        best = (math.inf, face, corner, 0.0)
        for g in np.flatnonzero((self._faces == v).any(axis=1)).tolist():
            k = int(np.flatnonzero(self._faces[g] == v)[0])
            e = 3 * g + k
            dx, dy = float(d @ self._x[g]), float(d @ self._y[g])
            turn = math.atan2(self._ux[e] * dy - self._uy[e] * dx, self._ux[e] * dx + self._uy[e] * dy)
            miss = max(-turn, turn - self._angle[e], 0.0)
            if miss < best[0]:
                best = (miss, g, k, min(max(turn, 0.0), self._angle[e]))
        miss, g, k, turn = best
        if miss > 1e-9 and math.isnan(self._total[v]):
            return None
        return self._leave(g, k, turn)

    def _leave(self, face: int, corner: int, turn: float) -> tuple[int, int, float, float] | None:
        """Leave the vertex at ``corner`` of ``face`` at angle ``turn`` rad from the face's edge
        ``corner`` (counter-clockwise positive), going around the vertex through as many triangles
        as that takes: (face, its corner at the vertex, 2-D direction there), or None where the
        turn runs off the surface (a boundary vertex)."""
        while turn > self._angle[3 * face + corner]:                  # counter-clockwise
            turn -= self._angle[3 * face + corner]
            h = self._twin[3 * face + (corner + 2) % 3]
            if h < 0:
                return None
            face, corner = h // 3, h % 3
        while turn < 0.0:                                             # clockwise
            h = self._twin[3 * face + corner]
            if h < 0:
                return None
            face, corner = h // 3, (h % 3 + 1) % 3
            turn += self._angle[3 * face + corner]
        e = 3 * face + corner
        c, s = math.cos(turn), math.sin(turn)
        return face, corner, c * self._ux[e] - s * self._uy[e], s * self._ux[e] + c * self._uy[e]

    def _inside(self, face: int, point: np.ndarray) -> tuple[float, float]:
        """2-D coordinates of ``point`` in the triangle's frame, moved onto the triangle if outside."""
        rel = point - self._origin[face]
        q = np.array([rel @ self._x[face], rel @ self._y[face]])
        c = self._corners[face]
        b = np.linalg.solve(np.column_stack([c[1] - c[0], c[2] - c[0]]), q - c[0])
        bary = np.clip([1.0 - b.sum(), b[0], b[1]], 0.0, None)
        q = (bary / bary.sum()) @ c
        return float(q[0]), float(q[1])

    def _corner_at(self, face: int, qx: float, qy: float) -> int:
        """The corner of ``face`` at 2-D point (qx, qy) (within SNAP of its shortest edge), or -1."""
        reach = SNAP * min(self._len[3 * face:3 * face + 3])
        for k in (0, 1, 2):
            if math.hypot(self._px[3 * face + k] - qx, self._py[3 * face + k] - qy) <= reach:
                return k
        return -1

    def _crossings(self, half_edges: list[int], params: list[float]) -> np.ndarray:
        """3-D points (n, 3) at parameters along half-edges."""
        v = self.surface.mesh.vertices
        h = np.asarray(half_edges, int)
        s = np.asarray(params, float)[:, None]
        return v[self._v0[h]] * (1.0 - s) + v[self._v1[h]] * s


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
