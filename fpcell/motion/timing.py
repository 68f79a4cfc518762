"""Time-jerk optimal timing of a clamped cubic spline through joint knots (seed 001 §III.F–H).

Variables are the knot intervals h (n − 1,) s. Objective k_T·Σh_i + k_J·Σ_j ∫ jerk_j² dt; constraints:
every interval's peak |velocity|, |acceleration|, |jerk| (closed form, `spline.interval_peaks`) within
the joint limits, h_i ≥ min_interval. The trajectory is rest to rest.

1. Feasible start (seed §III.H): scaling every interval by λ divides velocities by λ, accelerations by
   λ², jerks by λ³, so h = λ·h0 with λ = max(λ1, λ2^½, λ3^⅓) (λ_k: worst peak-to-limit ratio of order
   k) just meets the tightest limit.
2. Windowed SLSQP. The spline couples all intervals through the tridiagonal solve, and a full problem
   has a dense Jacobian of size (≈8·n·J) × n. Instead, overlapping windows of `window` intervals are
   optimised with the rest fixed, on a local clamped spline spanning the window plus `margin` intervals
   each side with end velocities taken from the current global spline (so the local model is exact at
   the start of each window). The local Jacobian is analytic: A·∂M/∂h_k = ∂r/∂h_k − (∂A/∂h_k)·M with the
   same tridiagonal A. A window is solved in y = log(h/h_start) within a box |y| ≤ STEP_BOX, with the
   constraints in the scale-linear form g = −log(|x|/limit)/order ≥ 0, and only those that the box can
   make active (see `_solve_window`). Sweeps repeat until the objective improves by less than `rtol`;
   the measured choice (scripts/bench_timing.py) is window 40, margin 10: a margin of 5 stalls.
3. A window's influence outside its margin decays like (2 − √3)^distance, so the final global spline
   may exceed a limit by a hair; it is rescaled by its own λ when above 1.
4. The result is verified on dense samples; on any violation the feasible scaled timing of step 1 is
   returned with status `TimingStatus.SCALED_FALLBACK`.
"""

import enum
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_banded
from scipy.optimize import minimize

from fpcell.motion.spline import (CubicSpline, fit, interval_peaks, jerk_integral, knot_accelerations,
                                  tridiagonal)

VERIFY_DT = 1e-3  # s, dense-sample period of the verification
VERIFY_RTOL = 1e-9  # a sample violates when |x| > limit·(1 + VERIFY_RTOL)
ACCEPT_RTOL = 1e-6  # a window result may exceed a limit by this much (or by as much as its start did)
STEP_BOX = np.log(2.0)  # a window solve keeps each log interval within ±STEP_BOX of its start
SCREEN = STEP_BOX  # constraints with g above this at a window's start are left out
TINY_RATIO = 1e-6  # |x|/limit below this counts as zero (its constraint is inactive)


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits, J joints: velocity (J,) rad/s, acceleration (J,) rad/s², jerk (J,) rad/s³.

    Each > 0; np.inf means no limit of that order.
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray

    def __post_init__(self):
        for name in ("velocity", "acceleration", "jerk"):
            value = np.ascontiguousarray(getattr(self, name), dtype=np.float64)
            if value.ndim != 1 or value.shape != np.shape(self.velocity) or not (value > 0).all():
                raise ValueError(f"JointLimits: {name} must be a (J,) array of values > 0, like velocity")
            object.__setattr__(self, name, value)


class TimingStatus(enum.Enum):
    OPTIMISED = "optimised"  # the optimised timing passed dense verification
    SCALED_FALLBACK = "scaled_fallback"  # optimised timing failed verification: scaled timing returned


@dataclass(frozen=True)
class TimingResult:
    """Result of `retime`, n knots, J joints.

    t: (n,) s knot times from 0; spline: the returned trajectory; initial_time: s, duration of the
    feasible scaled timing; optimised_time: s, duration of the returned timing; initial_objective,
    objective: k_T·Σh + k_J·Σ∫jerk² of the scaled and of the returned timing; iterations: SLSQP
    iterations over all windows; sweeps: window sweeps; velocity_ratio, acceleration_ratio, jerk_ratio:
    max over joints and intervals of peak/limit of the returned timing (≤ 1); violations: dense-sample
    violations of the returned timing (0 unless the fallback itself failed); status: see TimingStatus.
    """

    t: np.ndarray
    spline: CubicSpline
    initial_time: float
    optimised_time: float
    initial_objective: float
    objective: float
    iterations: int
    sweeps: int
    velocity_ratio: float
    acceleration_ratio: float
    jerk_ratio: float
    violations: int
    status: TimingStatus


def peak_ratios(spline, limits):
    """Worst peak/limit ratio of velocity, acceleration and jerk over all intervals and joints: (3,)."""
    return np.array([(p / lim).max() for p, lim in
                     zip(interval_peaks(spline), (limits.velocity, limits.acceleration, limits.jerk))])


def scale_factor(ratios):
    """Uniform interval scale λ = max(λ1, λ2^½, λ3^⅓) that brings the worst ratio to exactly 1."""
    return max(ratios[0], np.sqrt(ratios[1]), np.cbrt(ratios[2]))


def verify(spline, limits, dt=VERIFY_DT):
    """Dense-sample check: number of samples (every dt s and at each knot) where some joint exceeds a
    limit by more than a factor 1 + VERIFY_RTOL, plus knots where the pieces do not meet in position."""
    h = np.diff(spline.t)[:, None]
    c = spline.coeffs
    end = c[:, 0] + h * (c[:, 1] + h * (c[:, 2] + h * c[:, 3]))
    scale = 1 + np.abs(spline.q).max()
    gaps = int((np.abs(end - spline.q[1:]) > 1e-9 * scale).any(axis=1).sum())
    gaps += int((np.abs(c[:, 0] - spline.q[:-1]) > 1e-9 * scale).any(axis=1).sum())
    times = np.union1d(np.arange(spline.t[0], spline.t[-1], dt), spline.t)
    bad = np.zeros(len(times), dtype=bool)
    for order, lim in ((1, limits.velocity), (2, limits.acceleration), (3, limits.jerk)):
        bad |= (np.abs(spline.evaluate(times, order)) > lim * (1 + VERIFY_RTOL)).any(axis=1)
    return gaps + int(bad.sum())


def _knot_velocities(h, q, M):
    """Velocities (n, J) rad/s at the knots of the spline with accelerations M."""
    hc = h[:, None]
    d = np.diff(q, axis=0) / hc
    v = np.empty_like(q)
    v[:-1] = d - hc * (2 * M[:-1] + M[1:]) / 6
    v[-1] = d[-1] + hc[-1] * (M[-2] + 2 * M[-1]) / 6
    return v


class _Window:
    """Local clamped spline over m intervals with variables h[cols]; values and analytic gradients.

    For x/limit = r of x: interior knot velocities, knot accelerations, interval jerks, and interval
    vertex velocities (0 where the acceleration does not cross zero inside), of time order k = 1, 2,
    3, 1, the constraints are g = −log|r|/k ≥ 0: a uniform scaling of all intervals by λ adds exactly
    log λ to every g, which keeps the constraints close to linear in log h. Only the rows in
    `self.rows` (a boolean mask, set by the caller) go to the solver.
    """

    def __init__(self, h, q, v_start, v_end, cols, limits, k_T, k_J):
        self.h, self.q, self.v0, self.v1, self.cols = h, q, v_start, v_end, cols
        self.inv = [1 / limits.velocity, 1 / limits.acceleration, 1 / limits.jerk, 1 / limits.velocity]
        self.k_T, self.k_J = k_T, k_J
        self.x = None

    def _evaluate(self, x):
        if self.x is not None and np.array_equal(x, self.x):
            return
        h = self.h.copy()
        h[self.cols] = x
        q, cols, w = self.q, self.cols, len(self.cols)
        hc = h[:, None]
        M = knot_accelerations(h, q, self.v0, self.v1)
        d = np.diff(q, axis=0) / hc
        jerk = np.diff(M, axis=0) / hc
        b = d - hc * (2 * M[:-1] + M[1:]) / 6
        inside = M[:-1] * M[1:] < 0
        safe_jerk = np.where(inside, jerk, 1.0)
        vertex = np.where(inside, b - M[:-1] ** 2 / (2 * safe_jerk), 0.0)

        k = np.arange(w)
        R = np.zeros((len(h) + 1, w, q.shape[1]))
        R[cols, k] = -6 * d[cols] / hc[cols] - (2 * M[cols] + M[cols + 1])
        R[cols + 1, k] = 6 * d[cols] / hc[cols] - (M[cols] + 2 * M[cols + 1])
        dM = solve_banded((1, 1), tridiagonal(h), R.reshape(len(h) + 1, -1),
                          check_finite=False).reshape(R.shape)
        h3 = h[:, None, None]
        djerk = (dM[1:] - dM[:-1]) / h3
        djerk[cols, k] -= jerk[cols] / hc[cols]
        db = -h3 * (2 * dM[:-1] + dM[1:]) / 6
        db[cols, k] -= d[cols] / hc[cols] + (2 * M[cols] + M[cols + 1]) / 6
        dvertex = np.where(inside[:, None], db - (M[:-1] / safe_jerk)[:, None] * dM[:-1]
                           + (M[:-1] ** 2 / (2 * safe_jerk**2))[:, None] * djerk, 0.0)

        values = [b[1:], M, jerk, vertex]
        grads = [db[1:], dM, djerk, dvertex]
        ratio = [x_ * s for x_, s in zip(values, self.inv)]
        dratio = [np.moveaxis(g * s, 1, 2).reshape(-1, w) for g, s in zip(grads, self.inv)]
        r = np.concatenate([v.ravel() for v in ratio])
        dr = np.concatenate(dratio)
        order = np.concatenate([np.full(v.size, k) for v, k in zip(values, (1, 2, 3, 1))])
        self.order = order
        self.r2 = r**2
        live = self.r2 > TINY_RATIO**2
        safe = np.where(live, r, 1.0)
        self.g = -np.log(np.maximum(self.r2, TINY_RATIO**2)) / (2 * order)
        self.dg = np.where(live[:, None], -dr / (order * safe)[:, None], 0.0)
        self.f = self.k_T * x.sum() + self.k_J * (h[:, None] * jerk**2).sum()
        self.df = self.k_T + self.k_J * (np.einsum("ij,ikj->k", 2 * hc * jerk, djerk)
                                         + (jerk[cols] ** 2).sum(1))
        self.x = x.copy()

    def objective(self, x):
        self._evaluate(x)
        return self.f, self.df

    def constraint(self, x):
        self._evaluate(x)
        return self.g[self.rows]

    def jacobian(self, x):
        self._evaluate(x)
        return self.dg[self.rows]


def _windows(n_intervals, window):
    """Start indices of overlapping windows (half-window stride) covering every interval."""
    if n_intervals <= window:
        return [0]
    stride = max(window // 2, 1)
    starts = list(range(0, n_intervals - window, stride))
    return starts + [n_intervals - window]


def _objective(h, q, k_T, k_J):
    """k_T·Σh + k_J·Σ∫jerk² of the rest-to-rest spline through q with intervals h (s)."""
    return k_T * h.sum() + k_J * jerk_integral(fit(np.concatenate([[0.0], np.cumsum(h)]), q)).sum()


def _solve_window(local, h_start, min_interval, ftol):
    """SLSQP on one window from h_start (s), in the variables y = log(h/h_start), with the
    constraints that the box |y| ≤ STEP_BOX can make active (g ≤ SCREEN at the start; a uniform
    scaling within the box changes g by at most STEP_BOX), adding any that the result violates and
    re-solving; returns (h, iterations), h None when no feasible improvement was found."""
    f0, _ = local.objective(h_start)
    local.rows = local.g <= SCREEN
    slack = np.minimum(local.g, 0.0)  # rows the start already exceeds by a hair may stay so
    allowed = np.maximum(local.r2, (1 + ACCEPT_RTOL) ** 2)

    def objective(y):
        h = np.exp(y) * h_start
        f, df = local.objective(h)
        return f / f0, df * h / f0

    def constraint(y):
        return local.constraint(np.exp(y) * h_start) - slack[local.rows]

    def jacobian(y):
        h = np.exp(y) * h_start
        return local.jacobian(h) * h

    bounds = [(max(lo, -STEP_BOX), STEP_BOX) for lo in np.log(min_interval / h_start)]
    iterations = 0
    for _ in range(3):
        res = minimize(objective, np.zeros(len(h_start)), jac=True, method="SLSQP", bounds=bounds,
                       constraints=[{"type": "ineq", "fun": constraint, "jac": jacobian}],
                       options={"maxiter": 100, "ftol": ftol})
        iterations += res.nit
        h = np.maximum(np.exp(res.x) * h_start, min_interval)
        local.objective(h)
        if ((local.r2 > allowed) & ~local.rows).any():
            local.rows |= local.g <= SCREEN
            continue
        for _ in range(3):  # SLSQP meets active constraints only to its tolerance: stretch the window
            excess = np.max((local.r2 / allowed) ** (1 / (2 * local.order)))
            if excess <= 1:
                break
            h = h * excess * (1 + 1e-12)
            local.objective(h)
        return (h if local.f < f0 and (local.r2 <= allowed).all() else None), iterations
    return None, iterations


def _optimise(h, q, limits, k_T, k_J, min_interval, window, margin, max_sweeps, rtol, ftol=1e-8):
    """Windowed SLSQP sweeps from the feasible intervals h; returns (h, iterations, sweeps).

    A window is solved again in a sweep only if an interval within its reach changed in the last one.
    """
    h = h.copy()
    n_int = len(h)
    zero = np.zeros(q.shape[1])
    dirty = np.ones(n_int, dtype=bool)
    iterations = sweeps = 0
    best = _objective(h, q, k_T, k_J)
    for sweeps in range(1, max_sweeps + 1):
        changed = np.zeros(n_int, dtype=bool)
        for a in _windows(n_int, window):
            b = min(a + window, n_int)
            lo, hi = max(a - margin, 0), min(b + margin, n_int)
            if not dirty[lo:hi].any():
                continue
            v = _knot_velocities(h, q, knot_accelerations(h, q, zero, zero))
            local = _Window(h[lo:hi].copy(), q[lo:hi + 1], v[lo], v[hi], np.arange(a - lo, b - lo),
                            limits, k_T, k_J)
            x, nit = _solve_window(local, h[a:b].copy(), min_interval, ftol)
            iterations += nit
            if x is not None:
                changed[a:b] |= np.abs(x - h[a:b]) > rtol * h[a:b]
                h[a:b] = x
        value = _objective(h, q, k_T, k_J)
        improved = best - value
        best = min(best, value)
        if improved <= rtol * best:
            break
        reach = window + margin
        dirty = np.convolve(changed, np.ones(2 * reach + 1), mode="same") > 0
    return h, iterations, sweeps


def retime(q, limits, h0, k_T=1.0, k_J=0.0, min_interval=None, window=40, margin=10, max_sweeps=10,
           rtol=1e-4):
    """Time-jerk optimal knot times of a rest-to-rest clamped cubic spline through q.

    q: (n, J) rad knots, n ≥ 2; limits: JointLimits; h0: (n − 1,) s > 0 initial intervals (only their
    proportions matter); k_T > 0: weight of the total time; k_J ≥ 0: weight of Σ_j ∫jerk²
    (k_J = 0: pure time-optimal; objective units s); min_interval: s, lower bound of every interval
    (default 1e-3 s);
    window, margin: intervals per optimised window and fixed intervals each side of it; max_sweeps,
    rtol: stop after max_sweeps sweeps or when a sweep improves the objective by less than rtol.
    """
    q = np.ascontiguousarray(q, dtype=np.float64)
    h0 = np.ascontiguousarray(h0, dtype=np.float64)
    if q.ndim != 2 or q.shape[0] < 2 or h0.shape != (q.shape[0] - 1,) or not (h0 > 0).all():
        raise ValueError("retime: q must be (n, J) with n ≥ 2 and h0 (n − 1,) of intervals > 0")
    if q.shape[1] != len(limits.velocity):
        raise ValueError(f"retime: q has {q.shape[1]} joints, limits have {len(limits.velocity)}")
    if not (k_T > 0 and k_J >= 0):
        raise ValueError("retime: weights must be k_T > 0 and k_J ≥ 0 (with k_T = 0 the time grows without bound)")
    min_interval = 1e-3 if min_interval is None else float(min_interval)

    def spline_of(h):
        return fit(np.concatenate([[0.0], np.cumsum(h)]), q)

    lam = scale_factor(peak_ratios(spline_of(h0), limits))
    h_scaled = h0 * max(lam, min_interval / h0.min())
    initial = spline_of(h_scaled)

    h, iterations, sweeps = _optimise(h_scaled, q, limits, k_T, k_J, min_interval, window, margin,
                                      max_sweeps, rtol)
    lam = scale_factor(peak_ratios(spline_of(h), limits))
    if lam > 1:
        h = h * lam
    spline = spline_of(h)
    status = TimingStatus.OPTIMISED
    violations = verify(spline, limits)
    if violations:
        spline, status = initial, TimingStatus.SCALED_FALLBACK
        violations = verify(spline, limits)
    ratios = peak_ratios(spline, limits)
    return TimingResult(t=spline.t, spline=spline, initial_time=initial.duration,
                        optimised_time=spline.duration,
                        initial_objective=_objective(np.diff(initial.t), q, k_T, k_J),
                        objective=_objective(np.diff(spline.t), q, k_T, k_J),
                        iterations=iterations, sweeps=sweeps,
                        velocity_ratio=float(ratios[0]), acceleration_ratio=float(ratios[1]),
                        jerk_ratio=float(ratios[2]), violations=violations, status=status)
