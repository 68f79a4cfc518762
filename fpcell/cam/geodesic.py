"""Method ``geodesic``: courses going straight on the surface from a start point (docs/path.md).

The first course starts at ``start_m`` (default: the rosette origin, itself defaulting to the
part's bounding-box centre, moved onto the surface) in the ply direction projected into the
tangent plane, and is traced both ways until it leaves the surface (or, on a closed part, for
5 bounding-box diagonals each way). Further courses start on a geodesic perpendicular to the
first one, at multiples of the course width to its left (normal × fiber direction), each in the
first direction carried along that geodesic (so the courses start parallel, one width apart).
Courses whose start would lie beyond the surface are not made. Metres, radians.
"""

import numpy as np
import trimesh

from fpcell.cam.config import PlyConfig
from fpcell.cam.surface import Surface, SurfaceCurve
from fpcell.cam.trace import Tracer, tracer
from fpcell.core.errors import ConfigError

REACH = 5.0           # length cap of each half-course, in bounding-box diagonals
START_TOLERANCE = 0.01  # largest distance of start_m from the surface, in bounding-box diagonals
MIN_TANGENT = 0.02    # |fiber direction projected into the tangent plane| below this is an error


def geodesic_courses(surface: Surface, ply: PlyConfig, width: float) -> list[SurfaceCurve]:
    """``ply.count`` geodesic courses spaced by ``width`` m, each from boundary to boundary."""
    diag = float(np.linalg.norm(surface.mesh.extents))
    face, point = _start(surface, ply, diag)
    normal = surface.normals_at(np.array([face]), point[None])[0]
    fiber = ply.rosette.direction(ply.angle)
    tangent = fiber - (fiber @ normal) * normal
    if np.linalg.norm(tangent) < MIN_TANGENT:
        raise ConfigError(f"path.plies[{ply.name}]: the fiber direction is along the surface normal at the "
                          f"start point {np.round(point, 4).tolist()} m; change angle_deg, the rosette or start_m")
    tangent /= np.linalg.norm(tangent)
    trace = tracer(surface)
    starts = [(face, point, tangent)]
    if ply.count > 1:
        side = trace.trace(face, point, np.cross(normal, tangent), (ply.count - 1) * width)
        starts += _along(surface, side, width * np.arange(1, ply.count))
    return [_both_ways(trace, f, p, t, REACH * diag) for f, p, t in starts]


def _start(surface: Surface, ply: PlyConfig, diag: float) -> tuple[int, np.ndarray]:
    """Start triangle and point (3,) on the surface."""
    if ply.start is not None:
        wanted = np.asarray(ply.start, float)
    elif ply.rosette.origin is not None:
        wanted = np.asarray(ply.rosette.origin, float)
    else:
        wanted = surface.mesh.bounds.mean(axis=0)
    closest, distance, faces = trimesh.proximity.closest_point(surface.mesh, wanted[None])
    if ply.start is not None and distance[0] > START_TOLERANCE * diag:
        raise ConfigError(f"path.plies[{ply.name}]: start_m {np.round(wanted, 4).tolist()} is "
                          f"{distance[0] * 1e3:.1f} mm from the part surface; give a point on the surface "
                          f"(within {START_TOLERANCE * diag * 1e3:.1f} mm)")
    return int(faces[0]), closest[0]


def _along(surface: Surface, side: SurfaceCurve, distances: np.ndarray) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """(face, point, course direction) at arc lengths ``distances`` along the perpendicular
    geodesic ``side``; the direction is the side direction turned back by 90° about the normal."""
    seg = np.diff(side.points, axis=0)
    seg_len = np.linalg.norm(seg, axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg_len)])
    out = []
    for d in distances[distances <= arc[-1] + 1e-12]:
        i = min(int(np.searchsorted(arc, d, side="right")) - 1, len(seg) - 1)
        u = seg[i] / seg_len[i]
        point = side.points[i] + (d - arc[i]) * u
        face = int(side.faces[i])
        out.append((face, point, np.cross(u, surface.normals_at(np.array([face]), point[None])[0])))
    return out


def _both_ways(trace: Tracer, face: int, point: np.ndarray, tangent: np.ndarray, cap: float) -> SurfaceCurve:
    """The geodesic through ``point`` along ±``tangent``, ordered along +``tangent``, each half at
    most ``cap`` m long."""
    ahead = trace.trace(face, point, tangent, cap)
    behind = trace.trace(face, point, -tangent, cap)
    return SurfaceCurve(np.concatenate([behind.points[:0:-1], ahead.points]),
                        np.concatenate([behind.faces[:-1][::-1], ahead.faces]))
