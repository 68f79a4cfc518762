"""Polylines on a triangle mesh: level sets of a vertex field, trimming to a polygon, orientation.

Every curve made here keeps one convention on top of :class:`SurfaceCurve`'s: ``faces[i]`` is
the triangle containing the whole segment from point ``i`` to ``i + 1`` (the last point names
the triangle of the last segment). A closed loop repeats its first point at the end.
Metres, part frame.
"""

import numpy as np
import trimesh

from fpcell.cam.surface import SurfaceCurve

REPEAT_TOL_M = 1e-12   # consecutive points closer than this are merged (a vertex on the level)


def contours(mesh: trimesh.Trimesh, values: np.ndarray, levels: np.ndarray) -> list[list[SurfaceCurve]]:
    """Level sets ``values == level`` of a piecewise-linear vertex field (V,) for each of
    ``levels`` (L,), by marching triangles: one straight segment per crossed triangle, its ends
    interpolated linearly on the triangle's edges, chained through the shared edges into
    polylines (open pieces end on the mesh boundary; closed loops repeat their first point).

    A vertex counts as above a level when its value is >= the level, so a level through
    vertices still gives simple curves. NaN values leave their triangles out. The mesh must be
    manifold and share vertices between neighbouring triangles (as ``load_part_mesh`` gives).
    Returns, per level in the given order, its polylines in a deterministic order.
    """
    levels = np.asarray(levels, float)
    order = np.argsort(levels, kind="stable")
    sorted_levels = levels[order]
    fv = values[mesh.faces]                                             # (F, 3)
    lo = np.searchsorted(sorted_levels, fv.min(axis=1), side="right")   # first level above the min
    hi = np.searchsorted(sorted_levels, fv.max(axis=1), side="right")   # past the last level <= max
    count = hi - lo
    face = np.repeat(np.arange(len(fv)), count)                         # (P,) one per segment
    first = np.cumsum(count) - count
    level = np.repeat(lo, count) + np.arange(len(face)) - np.repeat(first, count)
    above = fv[face] >= sorted_levels[level][:, None]                   # (P, 3)
    # face edge k joins corners k and k+1; exactly two of the three edges are crossed
    uncrossed = np.argmin(above != np.roll(above, -1, axis=1), axis=1)
    face_edges = mesh.faces_unique_edges[face]
    rows = np.arange(len(face))
    n_edges = len(mesh.edges_unique)
    ends = np.concatenate([face_edges[rows, (uncrossed + 1) % 3],
                           face_edges[rows, (uncrossed + 2) % 3]]) + np.tile(level, 2) * n_edges
    keys, node = np.unique(ends, return_inverse=True)
    seg_nodes = node.reshape(2, -1).T                                   # (P, 2) node ids
    edge = mesh.edges_unique[keys % n_edges]
    fa, fb = values[edge[:, 0]], values[edge[:, 1]]
    t = ((sorted_levels[keys // n_edges] - fa) / (fb - fa))[:, None]
    node_points = (1.0 - t) * mesh.vertices[edge[:, 0]] + t * mesh.vertices[edge[:, 1]]

    out: list[list[SurfaceCurve]] = [[] for _ in levels]
    for nodes, segs in _chains(seg_nodes, len(keys)):
        faces = face[segs]
        curve = _drop_repeats(node_points[nodes], np.append(faces, faces[-1]), nodes[0] == nodes[-1])
        if curve is not None:
            out[order[level[segs[0]]]].append(curve)
    return out


def _chains(seg_nodes: np.ndarray, n_nodes: int):
    """Walk a graph of segments (P, 2) whose nodes have degree <= 2: yields (node ids, segment
    ids) of each path (from its lower-numbered free end) and then of each cycle."""
    ends = seg_nodes.T.ravel()
    by_node = np.argsort(ends, kind="stable")
    slot = np.arange(len(ends)) - np.searchsorted(ends[by_node], ends[by_node])
    node_segs = np.full((n_nodes, 2), -1)
    node_segs[ends[by_node], slot] = by_node % len(seg_nodes)
    seg_list, node_list = seg_nodes.tolist(), node_segs.tolist()
    used = [False] * len(seg_list)

    def walk(n, s):
        nodes, segs = [n], []
        while s >= 0 and not used[s]:
            used[s] = True
            segs.append(s)
            a, b = seg_list[s]
            n = b if a == n else a
            nodes.append(n)
            s0, s1 = node_list[n]
            s = s1 if s0 == s else s0
        return np.array(nodes), np.array(segs)

    for n in np.flatnonzero(node_segs[:, 1] < 0).tolist():
        if not used[node_list[n][0]]:
            yield walk(n, node_list[n][0])
    for s in range(len(seg_list)):
        if not used[s]:
            yield walk(seg_list[s][0], s)


def _drop_repeats(points: np.ndarray, faces: np.ndarray, closed: bool) -> SurfaceCurve | None:
    """Merge consecutive points closer than REPEAT_TOL_M (keeping the later one, whose outgoing
    segment is real); None if fewer than two distinct points remain."""
    if closed:
        ring = points[:-1]
        keep = np.linalg.norm(np.roll(ring, -1, axis=0) - ring, axis=1) > REPEAT_TOL_M
        if keep.sum() < 3:
            return None
        idx = np.flatnonzero(keep)
        return SurfaceCurve(points[np.append(idx, idx[0])], faces[np.append(idx, idx[-1])])
    keep = np.append(np.linalg.norm(np.diff(points, axis=0), axis=1) > REPEAT_TOL_M, True)
    if keep.sum() < 2:
        return None
    faces = faces[keep].copy()
    faces[-1] = faces[-2]
    return SurfaceCurve(points[keep], faces)


def is_closed(curve: SurfaceCurve) -> bool:
    """True for a closed loop (first point repeated at the end)."""
    return len(curve.points) > 2 and bool(np.array_equal(curve.points[0], curve.points[-1]))


def trim(curve: SurfaceCurve, uv: np.ndarray, polygon: np.ndarray) -> list[SurfaceCurve]:
    """The parts of ``curve`` inside ``polygon`` (k, 2) (even-odd rule), cut exactly where the
    curve's segments cross the polygon's edges (linear interpolation in 3-D at the crossing's
    parameter). ``uv`` (n, 2) are the curve's points in the polygon's plane coordinates. A
    closed loop cut open is rejoined across its start point; one wholly inside stays closed."""
    a, b = uv[:-1, None, :], uv[1:, None, :]                          # (s, 1, 2)
    c, e = polygon[None, :, :], np.roll(polygon, -1, axis=0)[None]     # (1, k, 2)
    r, q, w = b - a, e - c, c - a
    denom = _cross(r, q)
    with np.errstate(divide="ignore", invalid="ignore"):
        t, s = _cross(w, q) / denom, _cross(w, r) / denom
    hit = (denom != 0) & (t > 0) & (t < 1) & (s >= 0) & (s < 1)
    seg, _ = np.nonzero(hit)
    params = np.unique(np.concatenate([np.arange(len(uv), dtype=float), seg + t[hit]]))
    i = np.minimum(params.astype(int), len(uv) - 2)
    f = (params - i)[:, None]
    points = (1.0 - f) * curve.points[i] + f * curve.points[i + 1]
    puv = (1.0 - f) * uv[i] + f * uv[i + 1]
    faces = curve.faces[i]
    inside = _inside(0.5 * (puv[:-1] + puv[1:]), polygon)              # per piece j → j + 1
    if inside.all():
        return [curve]
    pieces = _runs(inside)
    if is_closed(curve) and inside[0] and inside[-1]:
        pieces[0] = np.concatenate([pieces.pop()[:-1], pieces[0]])
    out = []
    for idx in pieces:
        fi = faces[idx]
        fi[-1] = fi[-2]
        out.append(SurfaceCurve(points[idx], fi))
    return out


def _cross(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return x[..., 0] * y[..., 1] - x[..., 1] * y[..., 0]


def _inside(p: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test of points (m, 2) against polygon (k, 2)."""
    c, e = polygon[None, :, :], np.roll(polygon, -1, axis=0)[None]
    y = p[:, None, 1]
    straddle = (c[..., 1] > y) != (e[..., 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = c[..., 0] + (y - c[..., 1]) * (e[..., 0] - c[..., 0]) / (e[..., 1] - c[..., 1])
    return (np.sum(straddle & (p[:, None, 0] < x), axis=1) % 2) == 1


def _runs(mask: np.ndarray) -> list[np.ndarray]:
    """Point indices of each run of True pieces (piece j joins points j and j + 1)."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return [np.arange(a, b + 1) for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1))]


def orient(curve: SurfaceCurve, d: np.ndarray, m: np.ndarray) -> SurfaceCurve:
    """Run an open curve along ``d`` (3,) (end − start has a non-negative component on d). Run a
    closed loop counter-clockwise about ``m`` (3,) (its vector area has a non-negative component
    on m) and start it at its point of smallest projection on d (first such point)."""
    p = curve.points
    if not is_closed(curve):
        return curve.reversed() if (p[-1] - p[0]) @ d < 0 else curve
    rel = p - p[0]
    if np.cross(rel[:-1], rel[1:]).sum(axis=0) @ m < 0:
        curve = curve.reversed()
    ring, faces = curve.points[:-1], curve.faces[:-1]
    j = int(np.argmin(ring @ d))
    idx = np.append(np.roll(np.arange(len(ring)), -j), j)
    f = faces[idx]
    f[-1] = f[-2]
    return SurfaceCurve(ring[idx], f)
