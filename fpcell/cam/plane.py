"""Method ``plane``: courses are sections of the surface by parallel planes (docs/path.md).

Each plane contains the fiber direction d and the rosette normal n; the planes' normal is
m = n × d and they sit at offsets k·width along m from the rosette origin. Metres, radians.
"""

from dataclasses import dataclass

import numpy as np

from fpcell.cam.config import PlyConfig
from fpcell.cam.polyline import contours, orient, trim
from fpcell.cam.surface import Surface, SurfaceCurve

GRAZE_TOL_M = 1e-9


@dataclass(frozen=True)
class PlyFrame:
    """A ply's directions at its rosette: ``origin`` (3,) m, unit fiber direction ``d`` (3,),
    unit plane normal ``m`` = n × d (3,), and the rosette plane axes ``u`` (reference) and ``v``
    (n × reference) (3,) in which a ply's trim polygon is given (relative to the origin)."""

    origin: np.ndarray
    d: np.ndarray
    m: np.ndarray
    u: np.ndarray
    v: np.ndarray

    def uv(self, points: np.ndarray) -> np.ndarray:
        """Rosette plane coordinates (n, 2) m of points (n, 3)."""
        rel = points - self.origin
        return np.stack([rel @ self.u, rel @ self.v], axis=1)


def ply_frame(surface: Surface, ply: PlyConfig) -> PlyFrame:
    """The frame of ``ply`` on ``surface``; no rosette origin = the surface's bounding-box centre."""
    ros = ply.rosette
    origin = surface.mesh.bounds.mean(axis=0) if ros.origin is None else np.asarray(ros.origin, float)
    d = ros.direction(ply.angle)
    m = np.cross(ros.normal, d)
    return PlyFrame(origin, d, m / np.linalg.norm(m), ros.direction(0.0), ros.direction(np.pi / 2))


def plane_courses(surface: Surface, ply: PlyConfig, width: float, min_length: float) -> list[SurfaceCurve]:
    """Courses of a ``plane`` ply: sections by the planes at ``ply.offsets`` (m along m), or at
    every k·``width`` (m, k integer) inside the surface's extent along m (planes within
    GRAZE_TOL_M of its extreme are skipped: they would only touch an edge). Sections are
    oriented along d (closed loops counter-clockwise about m, starting at their smallest d
    projection), trimmed to ``ply.boundary``, and pieces shorter than ``min_length`` m dropped.
    Ordered by plane offset, then along d. A plane that misses the surface gives no course."""
    frame = ply_frame(surface, ply)
    if ply.offsets is None:
        h = (surface.mesh.vertices - frame.origin) @ frame.m
        k = np.arange(np.ceil(h.min() / width), np.floor(h.max() / width) + 1)
        offsets = k[(k * width > h.min() + GRAZE_TOL_M) & (k * width < h.max() - GRAZE_TOL_M)] * width
    else:
        offsets = np.sort(np.asarray(ply.offsets, float))
    return finish_courses(plane_sections(surface, frame, offsets), frame, ply.boundary, min_length)


def plane_sections(surface: Surface, frame: PlyFrame, offsets: np.ndarray) -> list[list[SurfaceCurve]]:
    """Untrimmed sections (as :func:`contours` gives them) by the planes at ``offsets`` (L,) m along m."""
    return contours(surface.mesh, (surface.mesh.vertices - frame.origin) @ frame.m, offsets)


def finish_courses(sections: list[list[SurfaceCurve]], frame: PlyFrame, boundary: np.ndarray | None,
                   min_length: float) -> list[SurfaceCurve]:
    """Trim each curve of each group (a plane, a level) to ``boundary`` (k, 2) (rosette plane
    coordinates, None = no trim), orient it (see :func:`polyline.orient`), drop pieces shorter
    than ``min_length`` m, and order by group, then by the start point's projection on d."""
    out = []
    for group in sections:
        pieces = [p for c in group for p in ([c] if boundary is None else trim(c, frame.uv(c.points), boundary))]
        pieces = [orient(p, frame.d, frame.m) for p in pieces if p.length >= min_length]
        out += sorted(pieces, key=lambda p: float(p.points[0] @ frame.d))
    return out
