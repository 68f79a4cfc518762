"""Course and ply analytics: arc length, curvatures, steering radius, fiber-angle deviation,
coverage, and gaps/overlaps between neighbouring courses."""

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

CURVATURE_WINDOW = 0.05  # m: curvature is a difference of tangents this far apart (smooths facets)
PARALLEL_COS = np.cos(np.radians(15.0))  # neighbours count only where the courses run alongside


@dataclass(frozen=True)
class CourseCurvature:
    """Per point (n,): arc length s (m), geodesic (in-plane steering) and normal curvature (1/m),
    and the deviation of the fiber direction from the nominal (rad, signed about Z)."""

    s: np.ndarray
    geodesic: np.ndarray
    normal: np.ndarray
    angle_deviation: np.ndarray


def course_curvature(frames: np.ndarray, closed: bool, nominal: np.ndarray | None) -> CourseCurvature:
    """Curvatures of a course from its task frames (n, 4, 4); ``nominal`` (n, 3) or (3,) is the
    intended fiber direction (None: no deviation is measured, zeros)."""
    p, x, y, z = frames[:, :3, 3], frames[:, :3, 0], frames[:, :3, 1], frames[:, :3, 2]
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = len(p)
    spacing = s[-1] / max(n - 1, 1)
    w = max(1, int(round(0.5 * CURVATURE_WINDOW / max(spacing, 1e-12))))
    idx = np.arange(n)
    if closed:
        lo, hi = (idx - w) % n, (idx + w) % n
        ds = np.where(hi > lo, s[hi] - s[lo], s[hi] + s[-1] + np.linalg.norm(p[0] - p[-1]) - s[lo])
    else:
        lo, hi = np.clip(idx - w, 0, n - 1), np.clip(idx + w, 0, n - 1)
        ds = s[hi] - s[lo]
    kappa = (x[hi] - x[lo]) / np.maximum(ds, 1e-12)[:, None]
    kg = np.einsum("ij,ij->i", kappa, y)
    kn = np.einsum("ij,ij->i", kappa, z)
    if nominal is None:
        dev = np.zeros(n)
    else:
        d = np.broadcast_to(np.asarray(nominal, float), (n, 3))
        d = d - np.einsum("ij,ij->i", d, z)[:, None] * z
        dev = np.arctan2(np.einsum("ij,ij->i", np.cross(d, x), z), np.einsum("ij,ij->i", d, x))
    return CourseCurvature(s, kg, kn, dev)


@dataclass(frozen=True)
class PlyCoverage:
    """Area fraction of the lay-up region under some course, and the largest gap / overlap (m)
    between neighbouring courses (0 where there is none)."""

    coverage: float
    max_gap: float
    max_overlap: float


def ply_coverage(course_frames: list[np.ndarray], width: float, spacing: float,
                 face_centres: np.ndarray, face_areas: np.ndarray) -> PlyCoverage:
    """Coverage and neighbour gaps of one ply's courses (frames (n_i, 4, 4) each)."""
    if not course_frames:
        return PlyCoverage(0.0, 0.0, 0.0)
    pts = np.concatenate([f[:, :3, 3] for f in course_frames])
    dirs = np.concatenate([f[:, :3, 0] for f in course_frames])
    owner = np.concatenate([np.full(len(f), i) for i, f in enumerate(course_frames)])
    tree = cKDTree(pts)
    reach = np.hypot(0.5 * width, 0.5 * spacing)
    d, _ = tree.query(face_centres, distance_upper_bound=reach)
    coverage = float(face_areas[np.isfinite(d)].sum() / face_areas.sum())
    # nearest point of another, parallel course within 3 widths, for every point
    k = min(len(pts), 24)
    dist, nb = tree.query(pts, k=k, distance_upper_bound=3.0 * width)
    valid = np.isfinite(dist)
    nb_safe = np.where(valid, nb, 0)
    other = owner[nb_safe] != owner[:, None]
    parallel = np.abs(np.einsum("nkd,nd->nk", dirs[nb_safe], dirs)) >= PARALLEL_COS
    ok = valid & other & parallel
    if not ok.any():
        return PlyCoverage(coverage, 0.0, 0.0)
    nearest = np.where(ok, dist, np.inf).min(axis=1)
    nearest = nearest[np.isfinite(nearest)]
    return PlyCoverage(coverage, float(max(0.0, (nearest - width).max())),
                       float(max(0.0, (width - nearest).max())))
