"""Clamped cubic splines through joint knots, with closed-form extrema and jerk integral.

Seed 001 §III.G: on each interval the acceleration is linear, so the spline is fixed by the
knot accelerations M (rad/s²), the solution of one tridiagonal system shared by all joints.
On interval i, with s = t − t_i ∈ [0, h_i]:

    q(s) = c0 + c1·s + c2·s² + c3·s³,  c0 = q_i,  c2 = M_i/2,  c3 = (M_{i+1} − M_i)/(6·h_i),
    c1 = (q_{i+1} − q_i)/h_i − h_i·(2·M_i + M_{i+1})/6.

`fit` clamps the end velocities only: a rest-to-rest spline then starts and stops with an
acceleration step. `fit_at_rest` also makes the end accelerations 0 (Lin, Chang & Luh 1983, the
construction seed 001's timing uses): two virtual knots are added, in the middle of the first and
of the last interval (at its thirds when there is only one), and their positions are solved
together with the knot accelerations so that M = 0 at both ends. With the unknowns ordered
z = (δp, M_1 … M_{N−2}, δp′) — δp, δp′ the virtual positions' offsets from their chord points —
the clamped system with M_0 = M_{N−1} = 0 is K·z = 6·r: K is A with its first and last columns
replaced by −6·∂r/∂p (three entries each), a banded matrix with two sub- and two
super-diagonals, not symmetric. The spline stays cubic on every interval (N = n + 2 knots), so
the closed forms below hold unchanged.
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
    real: np.ndarray | None = None  # (n,) indices of the knots asked for (`fit_at_rest`), None: all

    @property
    def duration(self) -> float:
        """Total time t[-1] − t[0] in s."""
        return float(self.t[-1] - self.t[0])

    @property
    def knot_t(self) -> np.ndarray:
        """Times (n,) s of the knots asked for (without the virtual ones)."""
        return self.t if self.real is None else self.t[self.real]

    @property
    def knot_q(self) -> np.ndarray:
        """Positions (n, J) rad of the knots asked for (without the virtual ones)."""
        return self.q if self.real is None else self.q[self.real]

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


def _residual(h, q, v_start, v_end):
    """Right-hand side r (n, J) of the clamped system A·M = 6·r."""
    d = np.diff(q, axis=0) / h[:, None]
    r = np.empty_like(q)
    r[0] = d[0] - v_start
    r[1:-1] = d[1:] - d[:-1]
    r[-1] = v_end - d[-1]
    return r


def knot_accelerations(h, q, v_start, v_end):
    """Knot accelerations M: (n, J) rad/s² of the clamped spline.

    h: (n − 1,) s intervals; q: (n, J) rad; v_start, v_end: (J,) rad/s end velocities.
    """
    return solve_banded((1, 1), tridiagonal(h), 6 * _residual(h, q, v_start, v_end), check_finite=False)


def virtual_layout(n):
    """Where `fit_at_rest` puts its virtual knots among n ≥ 2 knots: (interval, fraction, real).

    The spline's N − 1 = n + 1 intervals: interval k is fraction[k] of the given interval
    interval[k] (halves of the first and the last, thirds when n = 2); real (n,): the indices of the
    given knots among the N.
    """
    if n < 2:
        raise ValueError("virtual_layout: at least 2 knots")
    if n == 2:
        interval, fraction = np.zeros(3, dtype=np.int64), np.full(3, 1 / 3)
    else:
        interval = np.concatenate([[0, 0], np.arange(1, n - 2), [n - 2, n - 2]])
        fraction = np.concatenate([[0.5, 0.5], np.ones(n - 3), [0.5, 0.5]])
    real = np.concatenate([[0], np.cumsum(np.bincount(interval, minlength=n - 1))])
    return interval, fraction, real


def chord_points(q, interval, fraction, real):
    """Knots (N, J) rad: q (n, J) at the real ones, the virtual ones on the chord of their interval
    (the start of the solve in `rest_accelerations`)."""
    at = np.concatenate([[0.0], np.cumsum(fraction)])  # knot index + fraction of the interval run
    i = np.clip(np.floor(at).astype(np.int64), 0, len(q) - 2)
    out = q[i] + (at - i)[:, None] * (q[i + 1] - q[i])
    out[real] = q
    return out


def rest_matrix(h):
    """K·S in banded (5, N) form (2 sub-, 2 super-diagonals) and the column scale S (N,): K of the
    zero-end-acceleration system over N ≥ 4 knots with intervals h (N − 1,) s.

    Columns 1 … N − 2 are A's; column 0 (virtual knot 1) is −6·∂r/∂q_1 = 6·(−1/h_0, 1/h_0 + 1/h_1,
    −1/h_1) on rows 0, 1, 2, column N − 1 likewise at the other end. S scales those two columns by
    h_0·h_1/6 (and h_{−2}·h_{−1}/6), so every entry is of the order of an interval (conditioning).
    """
    N = len(h) + 1
    ab = np.zeros((5, N))  # ab[2 + i − j, j] = (K·S)[i, j]
    k = np.arange(1, N - 1)
    ab[1, k] = h[k - 1]
    ab[2, k] = 2 * (h[k - 1] + h[k])
    ab[3, k] = h[k]
    ab[2:5, 0] = (-h[1], h[0] + h[1], -h[0])
    ab[0:3, -1] = (-h[-1], h[-2] + h[-1], -h[-2])
    scale = np.ones(N)
    scale[0], scale[-1] = h[0] * h[1] / 6, h[-2] * h[-1] / 6
    return ab, scale


def transposed(ab):
    """The transpose of a banded (5, N) matrix (2 sub-, 2 super-diagonals), same form."""
    out = np.zeros_like(ab)
    out[2] = ab[2]
    for o in (1, 2):
        out[2 - o, o:] = ab[2 + o, :-o]
        out[2 + o, :-o] = ab[2 - o, o:]
    return out


def rest_accelerations(h, q0):
    """(M, q): knot accelerations (N, J) rad/s², zero at both ends, and knots (N, J) rad with the
    virtual ones (1 and N − 2) solved; h: (N − 1,) s intervals, q0: (N, J) rad knots with the
    virtual ones at a first guess (e.g. `chord_points`), zero end velocities."""
    ab, scale = rest_matrix(h)
    zero = np.zeros(q0.shape[1])
    z = scale[:, None] * solve_banded((2, 2), ab, 6 * _residual(h, q0, zero, zero), check_finite=False)
    q = q0.copy()
    q[1] += z[0]
    q[-2] += z[-1]
    z[0] = z[-1] = 0.0
    return z, q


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


def fit_at_rest(t, q):
    """Cubic spline through q (n, J) rad at times t (n,) s, n ≥ 2, with velocity and acceleration 0
    at both ends: two virtual knots (see the module doc), so the result has n + 2 knots and
    ``real`` gives the given ones."""
    t = np.asarray(t, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    if q.ndim != 2 or t.shape != (q.shape[0],) or len(t) < 2:
        raise ValueError("fit_at_rest: q must be (n, J) and t (n,) with n ≥ 2")
    h = np.diff(t)
    if not (h > 0).all():
        raise ValueError("fit_at_rest: knot times must be strictly increasing")
    interval, fraction, real = virtual_layout(len(t))
    H = fraction * h[interval]
    T = np.concatenate([[t[0]], t[0] + np.cumsum(H)])
    T[real] = t  # the given times exactly
    H = np.diff(T)
    M, qf = rest_accelerations(H, chord_points(q, interval, fraction, real))
    return CubicSpline(t=T, q=qf, coeffs=coefficients(H, qf, M), real=real)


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
