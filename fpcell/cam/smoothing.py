"""Smooth courses: task frames from a smooth curve fitted to a course's polyline, not from the
facets it was traced on.

A course traced on a part mesh carries the facets in it: its points lie on flat triangles
(inside the true surface by up to the facets' sagitta), its tangents turn at every facet edge and
its smoothly interpolated vertex normals still kink where the surface changes (a cylinder meeting
a dome). A jerk-limited motion through such knots follows the noise (jerk ≈ 24·d/h³ for an
alternating error d at knot spacing h). So a course is fitted by cubic smoothing splines against
the polyline's arc length — one for the positions, one for the surface normals along it — that
smooth at the scale of one task-point step: the weight λ makes the spline's bandwidth
(λ·Δ)^¼ equal to ``spacing`` (Δ the mean input step; wavelengths of two steps are cut to 1 %,
a curve of radius r ≫ spacing keeps its shape to (spacing/r)⁴), or less where that would leave
an input point by more than ``fit_tolerance`` or an input normal by more than
``angle_tolerance``. The task points are then taken at equal arc-length
steps of the fitted curve (no more than ``spacing`` apart, fewer where a chord would leave the
curve by more than ``chord_tolerance``: the step shrinks for the whole course), and the frames'
X axes are the fitted curve's own tangents. Metres, radians, part frame.
"""

import numpy as np
from scipy.interpolate import PPoly

from fpcell.cam.surface import Surface, SurfaceCurve
from fpcell.core.smoothing_spline import smoothest_within

MIN_POINTS = 5             # fewer points are densified first
_LOG_LAM_MIN = -16.0       # bisection floor of log10 λ (λ → 0: the interpolating spline)
_MIN_STEP = 1e-7           # m: input points closer than this are merged
_DENSE = 8                 # fitted-curve samples per task-point step for arc length and chord error
_MAX_STEP_ROUNDS = 12


def smooth_course(surface: Surface, curve: SurfaceCurve, spacing: float, chord_tolerance: float,
                  fit_tolerance: float, angle_tolerance: float) -> tuple[np.ndarray, bool]:
    """Task frames T_part_task (n, 4, 4) of a course and whether it is a closed loop (its last
    input point repeats the first; the loop is then sampled without repeating it). Z is the
    fitted outward normal, X the fitted tangent made normal to Z, Y = Z × X."""
    points, normals, closed = _clean(surface, curve)
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    period = u[-1] + np.linalg.norm(points[0] - points[-1]) if closed else None
    log_lam = (_LOG_LAM_MIN, np.log10(spacing**4 / np.diff(u).mean()))
    position = _fit_within(u, points, period, fit_tolerance, lambda f, y: np.linalg.norm(f - y, axis=1), log_lam)
    normal = _fit_within(u, normals, period, angle_tolerance, _angles, log_lam)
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
    """Frame noise of a course in rad: the rms, over its inner points, of the angle between each
    frame's X (and Z) and the mean of its two neighbours' — 0 for frames turning uniformly, the
    size of the facet-to-facet jitter otherwise (the larger of X's and Z's)."""
    if len(frames) < 3:
        return 0.0
    worst = 0.0
    for axis in (0, 2):
        a = frames[:, :3, axis]
        if closed:
            mid, before, after = a, np.roll(a, 1, axis=0), np.roll(a, -1, axis=0)
        else:
            mid, before, after = a[1:-1], a[:-2], a[2:]
        mean = before + after
        mean /= np.linalg.norm(mean, axis=1, keepdims=True)
        worst = max(worst, float(np.sqrt(np.mean(_angles(mid, mean) ** 2))))
    return worst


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


def _fit_within(u: np.ndarray, y: np.ndarray, period: float | None, tolerance: float, deviation, log_lam) -> PPoly:
    """The cubic smoothing spline y(u) of weight 10^log_lam[1], or the smoothest whose
    ``deviation(fit, y)`` stays within ``tolerance`` at every input point, each point weighted
    by its share of the length (weights of mean 1: λ is in m³ per m of input step); a closed
    loop (of parameter ``period``) is fitted with a third of it repeated on either side, so that
    its ends join smoothly."""
    if period is not None:
        k = min(len(u), max(MIN_POINTS, len(u) // 3))
        ue = np.concatenate([u[-k:] - period, u, u[:k] + period])
        ye = np.concatenate([y[-k:], y, y[:k]])
    else:
        ue, ye = u, y
    step = np.diff(ue)
    w = np.concatenate([[step[0]], step[:-1] + step[1:], [step[-1]]])
    inner = slice(k, k + len(u)) if period is not None else slice(None)
    return smoothest_within(ue, ye, tolerance, lambda g, _: deviation(g[inner], y), w=w / w.mean(), log_lam=log_lam)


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
