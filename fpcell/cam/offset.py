"""Method ``offset``: a reference course and its neighbours at geodesic distance k·width (docs/path.md).

The reference is the plane course through the rosette origin (the longest piece of that
section); the other courses are level sets of the signed geodesic distance from it, so
neighbouring courses keep the course width between them along the surface where plane sections
spread or bunch up. Metres.

Distance: potpourri3d's signed heat method (``MeshSignedHeatSolver``, Feng & Crane 2024) from
the reference's exact points on the mesh edges (not nearest vertices). Accuracy, measured: lines
parallel to a generator of a 0.2 m cylinder come out within 0.01 mm (5 mm edges); on the mold
saddle the median distance is within 0.1 mm of the Euclidean distance to the reference (a close
lower bound there), and neighbouring courses are 1 ± 0.005 widths apart (plane courses: up to
1.04). Where a vertex's nearest reference point is an end of the reference (corners the reference
meets obliquely) the field is a generalised signed distance that continues the courses smoothly,
not the distance to that end (up to 56 mm off on the mold saddle at 45°). Cost: 0.04 s on 4k
triangles, 0.25 s on 16k, 1.2 s on 50k, 3.3 s on 100k. Rejected after measuring: the unsigned
heat method from nearest vertices (``MeshHeatMethodDistanceSolver``: the first neighbour off by
1-8 % of a 50.8 mm width on 2.6-5.2 mm edges) and fast marching (distances up to 10 % long where
fronts run oblique to the triangulation).
"""

import numpy as np
import potpourri3d as pp3d
import trimesh
from scipy.sparse.csgraph import connected_components

from fpcell.cam.config import PlyConfig
from fpcell.cam.plane import finish_courses, plane_sections, ply_frame
from fpcell.cam.polyline import contours
from fpcell.cam.surface import Surface, SurfaceCurve

VERTEX_TOL = 1e-9   # an edge point this close (edge parameter) to an end is that vertex


def offset_courses(surface: Surface, ply: PlyConfig, width: float, min_length: float) -> list[SurfaceCurve]:
    """Courses of an ``offset`` ply: the reference (k = 0) and the level sets at signed geodesic
    distance k·``width`` m from it (k = ±1, ±2, … while the level lies strictly inside the
    distance range; ``ply.max_courses`` > 0 keeps that many levels, nearest |k| first, +k before
    −k). Oriented, trimmed to ``ply.boundary`` and filtered by ``min_length`` m like plane
    courses; ordered by k (−m side first), then along d. No course if the plane through the
    rosette origin misses the surface."""
    frame = ply_frame(surface, ply)
    pieces = plane_sections(surface, frame, np.zeros(1))[0]
    if not pieces:
        return []
    reference = max(pieces, key=lambda c: c.length)
    side = (surface.mesh.vertices - frame.origin) @ frame.m
    dist = signed_distance(surface.mesh, reference, side)
    k = _levels(dist, width, ply.max_courses)
    others = iter(contours(surface.mesh, dist, k[k != 0] * width))
    groups = [[reference] if ki == 0 else next(others) for ki in k]
    return finish_courses(groups, frame, ply.boundary, min_length)


def signed_distance(mesh: trimesh.Trimesh, curve: SurfaceCurve, side: np.ndarray) -> np.ndarray:
    """Signed geodesic distance (V,) m of every vertex from ``curve`` (points on mesh edges, as
    sections give them). Its sign agrees with ``side`` (V,), a vertex field that changes sign
    across the curve (the reference plane's offset for a section), next to the curve; beyond
    the curve's ends it continues smoothly (generalised signed distance). NaN on parts of the
    surface not connected to the curve."""
    solver = pp3d.MeshSignedHeatSolver(mesh.vertices, mesh.faces)
    dist = np.asarray(solver.compute_distance([_surface_points(mesh, curve)]), float)
    near = mesh.faces[curve.faces].ravel()
    if dist[near] @ side[near] < 0:
        dist = -dist
    _, label = connected_components(mesh.edges_sparse, directed=False)
    dist[~np.isin(label, label[near])] = np.nan
    return dist


def _surface_points(mesh: trimesh.Trimesh, curve: SurfaceCurve) -> list[tuple[int, list[float]]]:
    """The curve's points as potpourri3d surface points: (vertex, []) or (edge, [t]) with the
    edge of ``pp3d.edges`` they lie on (point = (1 − t)·start + t·end)."""
    faces = mesh.faces[curve.faces]
    bary = trimesh.triangles.points_to_barycentric(mesh.triangles[curve.faces], curve.points)
    j = np.argmin(bary, axis=1)                       # the corner opposite the point's edge
    rows = np.arange(len(j))
    a, b = faces[rows, (j + 1) % 3], faces[rows, (j + 2) % 3]
    t = bary[rows, (j + 2) % 3] / (bary[rows, (j + 1) % 3] + bary[rows, (j + 2) % 3])
    edges = pp3d.edges(mesh.vertices, mesh.faces)
    n = len(mesh.vertices)
    keys = edges.min(axis=1) * n + edges.max(axis=1)
    order = np.argsort(keys)
    edge = order[np.searchsorted(keys[order], np.minimum(a, b) * n + np.maximum(a, b))]
    t = np.where(edges[edge, 0] == a, t, 1.0 - t)
    return [(int(edges[e, 0 if s < 0.5 else 1]), []) if min(s, 1.0 - s) < VERTEX_TOL else (e, [s])
            for e, s in zip(edge.tolist(), t.tolist())]


def _levels(dist: np.ndarray, width: float, max_courses: int) -> np.ndarray:
    """Sorted integers k (0 included) with k·width strictly inside the finite range of dist;
    max_courses > 0 keeps the first that many by |k|, +k before −k."""
    lo, hi = np.nanmin(dist), np.nanmax(dist)
    k = np.arange(np.ceil(lo / width), np.floor(hi / width) + 1)
    k = k[((k * width > lo) & (k * width < hi)) | (k == 0)]
    if max_courses > 0:
        k = k[np.lexsort((k < 0, np.abs(k)))][:max_courses]
    return np.sort(k)
