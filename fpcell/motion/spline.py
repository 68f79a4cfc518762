"""Clamped cubic splines through joint knots, with closed-form extrema and jerk integral.

Seed 001 §III.G: on each interval the acceleration is linear, so the spline is fixed by the
knot accelerations M (rad/s²), the solution of one tridiagonal system shared by all joints.
On interval i, with s = t − t_i ∈ [0, h_i]:

    q(s) = c0 + c1·s + c2·s² + c3·s³,  c0 = q_i,  c2 = M_i/2,  c3 = (M_{i+1} − M_i)/(6·h_i),
    c1 = (q_{i+1} − q_i)/h_i − h_i·(2·M_i + M_{i+1})/6.
"""

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_banded


@dataclass(frozen=True)
class CubicSpline:
    """A C² piecewise-cubic joint trajectory, n knots, J joints.

    t: (n,) s, strictly increasing knot times; q: (n, J) rad, knot positions;
    coeffs: (n − 1, 4, J), coeffs[i, k] multiplies (t − t_i)^k on [t_i, t_{i+1}]
    (units rad/s^k).
    """

    t: np.ndarray
    q: np.ndarray
    coeffs: np.ndarray

    @property
    def duration(self) -> float:
        """Total time t[-1] − t[0] in s."""
        return float(self.t[-1] - self.t[0])

    def evaluate(self, times, order=0):
        """Derivative `order` (0 position … 3 jerk) at `times` (m,) s → (m, J) rad/s^order.

        Times outside [t[0], t[-1]] extrapolate the end pieces; at a knot the right-hand piece is used.
        """
        times = np.asarray(times, dtype=np.float64)
        i = np.clip(np.searchsorted(self.t, times, side="right") - 1, 0, len(self.t) - 2)
        s = (times - self.t[i])[:, None]
        c = self.coeffs[i]
        if order == 0:
            return c[:, 0] + s * (c[:, 1] + s * (c[:, 2] + s * c[:, 3]))
        if order == 1:
            return c[:, 1] + s * (2 * c[:, 2] + 3 * s * c[:, 3])
        if order == 2:
            return 2 * c[:, 2] + 6 * s * c[:, 3]
        if order == 3:
            return 6 * c[:, 3]
        raise ValueError(f"CubicSpline.evaluate: order must be 0..3, got {order}")


def tridiagonal(h):
    """Banded (3, n) form of the symmetric matrix A of the clamped system A·M = r; h: (n − 1,) s."""
    ab = np.zeros((3, len(h) + 1))
    ab[0, 1:] = h
    ab[2, :-1] = h
    ab[1, :-1] = 2 * h
    ab[1, 1:] += 2 * h
    return ab


def knot_accelerations(h, q, v_start, v_end):
    """Knot accelerations M: (n, J) rad/s² of the clamped spline.

    h: (n − 1,) s intervals; q: (n, J) rad; v_start, v_end: (J,) rad/s end velocities.
    """
    d = np.diff(q, axis=0) / h[:, None]
    r = np.empty_like(q)
    r[0] = d[0] - v_start
    r[1:-1] = d[1:] - d[:-1]
    r[-1] = v_end - d[-1]
    return solve_banded((1, 1), tridiagonal(h), 6 * r, check_finite=False)


def coefficients(h, q, M):
    """Per-interval coefficients (n − 1, 4, J) from intervals h (n − 1,) s, q (n, J) rad, M (n, J) rad/s²."""
    hc = h[:, None]
    c = np.empty((len(h), 4, q.shape[1]))
    c[:, 0] = q[:-1]
    c[:, 1] = np.diff(q, axis=0) / hc - hc * (2 * M[:-1] + M[1:]) / 6
    c[:, 2] = M[:-1] / 2
    c[:, 3] = np.diff(M, axis=0) / (6 * hc)
    return c


def fit(t, q, v_start=None, v_end=None):
    """Clamped cubic spline through q (n, J) rad at times t (n,) s, n ≥ 2.

    v_start, v_end: (J,) rad/s end velocities, default zero (rest to rest).
    """
    t = np.asarray(t, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or t.shape != (q.shape[0],) or len(t) < 2:
        raise ValueError("fit: q must be (n, J) and t (n,) with n ≥ 2")
    h = np.diff(t)
    if not (h > 0).all():
        raise ValueError("fit: knot times must be strictly increasing")
    zero = np.zeros(q.shape[1])
    v0 = zero if v_start is None else np.asarray(v_start, dtype=np.float64)
    v1 = zero if v_end is None else np.asarray(v_end, dtype=np.float64)
    M = knot_accelerations(h, q, v0, v1)
    return CubicSpline(t=t, q=q, coeffs=coefficients(h, q, M))


def interval_peaks(spline):
    """Exact per-interval maxima of |velocity|, |acceleration|, |jerk|: three (n − 1, J) arrays.

    Velocity is quadratic on an interval: its extremes are at the ends or at the vertex, where the
    acceleration (linear) crosses zero inside the interval. Acceleration peaks at an end; jerk is constant.
    """
    c = spline.coeffs
    h = np.diff(spline.t)[:, None]
    v0 = c[:, 1]
    v1 = c[:, 1] + h * (2 * c[:, 2] + 3 * h * c[:, 3])
    a0 = 2 * c[:, 2]
    a1 = a0 + 6 * h * c[:, 3]
    jerk = 6 * c[:, 3]
    inside = a0 * a1 < 0
    vertex = np.where(inside, v0 - a0**2 / (2 * np.where(inside, jerk, 1.0)), 0.0)
    v_peak = np.maximum(np.maximum(np.abs(v0), np.abs(v1)), np.abs(vertex))
    return v_peak, np.maximum(np.abs(a0), np.abs(a1)), np.abs(jerk)


def jerk_integral(spline):
    """∫ jerk² dt per interval and joint, (n − 1, J) rad²/s⁵ (jerk is constant: h·jerk²)."""
    return np.diff(spline.t)[:, None] * (6 * spline.coeffs[:, 3]) ** 2
