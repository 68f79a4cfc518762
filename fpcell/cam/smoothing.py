"""Smooth courses: task frames from a smooth curve fitted to a course's polyline, not from the
facets it was traced on.

A course traced on a part mesh carries the facets in it: its points lie on flat triangles
(inside the true surface by up to the facets' sagitta), its tangents turn at every facet edge and
its smoothly interpolated vertex normals still kink where the surface changes (a cylinder meeting
a dome). A jerk-limited motion through such knots follows the noise (jerk ≈ 24·d/h³ for an
alternating error d at knot spacing h). So a course is fitted by cubic smoothing splines against
the polyline's arc length — one for the positions, one for the surface normals along it — of
bandwidth ``bandwidth`` (the weight λ = bandwidth⁴ / Δ, Δ the mean input step: wavelengths of
about 2·bandwidth and shorter are cut, a curve of radius r ≫ bandwidth keeps its shape to
(bandwidth/r)⁴), except where that would leave an input point by more than ``fit_tolerance`` or
an input normal by more than ``angle_tolerance``: there the points' weights are raised until the
fit stays within both (``locally_smoothest``), so a tight bend is followed without giving up the
smoothing along the rest of the course. The task points are then taken at equal arc-length
steps of the fitted curve (no more than ``spacing`` apart, fewer where a chord would leave the
curve by more than ``chord_tolerance``: the step shrinks for the whole course), and the frames'
X axes are the fitted curve's own tangents. Metres, radians, part frame.
"""

import numpy as np
from scipy.interpolate import PPoly
from scipy.spatial.transform import Rotation

from fpcell.cam.surface import Surface, SurfaceCurve
from fpcell.core.smoothing_spline import locally_smoothest

MIN_POINTS = 5             # fewer points are densified first
_MIN_STEP = 1e-7           # m: input points closer than this are merged
LOOP_BANDWIDTHS = 12       # a closed loop is fitted repeated over at least this many bandwidths each side
_DENSE = 8                 # fitted-curve samples per task-point step for arc length and chord error
_MAX_STEP_ROUNDS = 12


def smooth_course(surface: Surface, curve: SurfaceCurve, spacing: float, chord_tolerance: float,
                  fit_tolerance: float, angle_tolerance: float, bandwidth: float) -> tuple[np.ndarray, bool]:
    """Task frames T_part_task (n, 4, 4) of a course and whether it is a closed loop (its last
    input point repeats the first; the loop is then sampled without repeating it). Z is the
    fitted outward normal, X the fitted tangent made normal to Z, Y = Z × X."""
    points, normals, closed = _clean(surface, curve)
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    period = u[-1] + np.linalg.norm(points[0] - points[-1]) if closed else None
    position = _fit_within(u, points, period, fit_tolerance, lambda f, y: np.linalg.norm(f - y, axis=1), bandwidth)
    normal = _fit_within(u, normals, period, angle_tolerance, _angles, bandwidth)
    s = _equal_steps(position, period or u[-1], spacing, chord_tolerance, closed)
    z = normal(s)
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    x = position.derivative()(s)
    x -= np.einsum("ij,ij->i", x, z)[:, None] * z
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    T = np.zeros((len(s), 4, 4))
    T[:, :3, 0], T[:, :3, 1], T[:, :3, 2], T[:, :3, 3] = x, np.cross(z, x), z, position(s)
    T[:, 3, 3] = 1.0
    return T, closed


def frame_noise(frames: np.ndarray, closed: bool) -> float:
    """Frame noise of a course in rad: the rms, over its inner points, of the change of the step
    rotation R_iᵀ·R_i+1 from one step to the next (the angle of the difference of the two rotation
    vectors, in the frame's own axes) — 0 for frames that turn uniformly about any axis (a helix
    on a cylinder, a circle, a line), the size of the facet-to-facet jitter otherwise."""
    if len(frames) < 3:
        return 0.0
    R = frames[:, :3, :3]
    if closed:
        R = np.concatenate([R, R[:2]])
    steps = Rotation.from_matrix(np.swapaxes(R[:-1], 1, 2) @ R[1:]).as_rotvec()
    return float(np.sqrt(np.mean(np.sum(np.diff(steps, axis=0) ** 2, axis=1))))


def _clean(surface: Surface, curve: SurfaceCurve):
    """The polyline's points without repeats, their interpolated surface normals, whether it is
    closed (then without its repeated end), densified to at least MIN_POINTS points."""
    pts, faces = curve.points, curve.faces
    keep = np.concatenate([np.linalg.norm(np.diff(pts, axis=0), axis=1) > _MIN_STEP, [True]])
    pts, faces = pts[keep], faces[keep]
    closed = len(pts) > 3 and np.linalg.norm(pts[-1] - pts[0]) <= 1e-9
    normals = surface.normals_at(faces, pts)
    if closed:
        pts, normals = pts[:-1], normals[:-1]
    while len(pts) < MIN_POINTS:  # a short straight course: put points between its points
        pts = np.insert(pts, range(1, len(pts)), 0.5 * (pts[1:] + pts[:-1]), axis=0)
        mid = normals[1:] + normals[:-1]
        normals = np.insert(normals, range(1, len(normals)), mid / np.linalg.norm(mid, axis=1, keepdims=True), axis=0)
    return pts, normals, closed


def _angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angles (n,) rad between rows of a and b (any lengths)."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))


def _fit_within(u: np.ndarray, y: np.ndarray, period: float | None, tolerance: float, deviation,
                bandwidth: float) -> PPoly:
    """The cubic smoothing spline y(u) of bandwidth ``bandwidth`` (m; λ = bandwidth⁴ / mean step)
    that stays within ``tolerance`` of every input point by ``deviation(fit, y)``
    (``locally_smoothest``), each point weighted by its share of the length (weights of mean 1).
    A closed loop (of parameter ``period``) is fitted repeated on either side over
    max(period / 3, LOOP_BANDWIDTHS · bandwidth), so that the free ends of the spline are too far
    away to bend it where the loop closes."""
    index = np.arange(len(u))
    if period is not None:
        reach = max(period / 3, LOOP_BANDWIDTHS * bandwidth)
        tiles = int(np.ceil(reach / period))
        ue = np.concatenate([u + j * period for j in range(-tiles, tiles + 1)])
        index = np.tile(index, 2 * tiles + 1)
        keep = (ue >= -reach) & (ue <= u[-1] + reach)
        ue, index = ue[keep], index[keep]
    else:
        ue = u
    own = np.flatnonzero((ue >= u[0]) & (ue <= u[-1]))  # the loop itself, once
    step = np.diff(ue)
    w = np.concatenate([[step[0]], step[:-1] + step[1:], [step[-1]]])

    def each_point(g, _):  # per fitted point: a repeated point counts as the point it repeats
        return deviation(g[own], y)[index]

    return locally_smoothest(ue, y[index], tolerance, each_point, bandwidth**4 / np.diff(u).mean(), w=w / w.mean())


def _equal_steps(position: PPoly, length: float, spacing: float, chord_tolerance: float, closed: bool) -> np.ndarray:
    """Parameters u (n,) of task points at equal arc-length steps of the fitted curve over
    [0, length] (a loop: length = its period, without the end), as few as keep each step ≤
    spacing and every chord within chord_tolerance of the curve (a loop: at least 3)."""
    n = max(3 if closed else 1, int(np.ceil(length / spacing - 1e-9)))  # a loop of fewer points is no loop
    for _ in range(_MAX_STEP_ROUNDS):
        dense_u = np.linspace(0.0, length, n * _DENSE + 1)
        p = position(dense_u)
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        s = np.interp(np.linspace(0.0, arc[-1], n + 1), arc, dense_u)
        if _chord_error(position, s) <= chord_tolerance:
            break
        n = int(np.ceil(n * 1.25))
    return s[:-1] if closed else s


def _chord_error(position: PPoly, s: np.ndarray) -> float:
    """Largest distance (m) of the fitted curve from the chords between consecutive parameters s."""
    a, b = position(s[:-1]), position(s[1:])
    t = np.linspace(0.0, 1.0, _DENSE + 1)[1:-1]
    p = position(s[:-1, None] + t[None, :] * np.diff(s)[:, None])  # (n, m, 3)
    ab = (b - a)[:, None, :]
    along = np.clip(np.einsum("nmd,nmd->nm", p - a[:, None, :], ab) / np.maximum(np.einsum("nmd,nmd->nm", ab, ab), 1e-300), 0, 1)
    return float(np.linalg.norm(p - (a[:, None, :] + along[..., None] * ab), axis=2).max(initial=0.0))
