"""Cubic smoothing splines (Reinsch's algorithm): the natural cubic spline g minimising
Σ wᵢ |yᵢ − g(xᵢ)|² + λ ∫ |g''|², for many λ on the same abscissae at the cost of one banded
solve each (scipy's make_smoothing_spline rebuilds its matrices per call, 40× slower here).

With Q the (n, n−2) second-difference matrix and R the (n−2, n−2) tridiagonal Gram matrix of
the natural spline's second derivatives γ at the inner knots (Green & Silverman, 1994, §2.3):
(R + λ Qᵀ W⁻¹ Q) γ = Qᵀ y and g = y − λ W⁻¹ Q γ.
"""

import numpy as np
from scipy.interpolate import PPoly
from scipy.linalg import solve_banded, solveh_banded


class SmoothingSplines:
    """The smoothing splines of data y (n, ...) at strictly increasing x (n,), n ≥ 3, weights
    w (n,) > 0 (default 1), for any λ ≥ 0 (units of y² per unit of ∫ g''², i.e. x³)."""

    def __init__(self, x: np.ndarray, y: np.ndarray, w: np.ndarray | None = None):
        self.x, self.y = np.asarray(x, float), np.asarray(y, float)
        h = np.diff(self.x)
        if len(self.x) < 3 or not (h > 0).all():
            raise ValueError("a smoothing spline needs at least 3 strictly increasing abscissae")
        self.h = h
        d = 1.0 / (np.ones(len(x)) if w is None else np.asarray(w, float))
        self.a, self.c = 1.0 / h[:-1], 1.0 / h[1:]  # Q's column k: rows k, k+1, k+2 = a, b, c
        self.b = -(self.a + self.c)
        a, b, c = self.a, self.b, self.c
        m = len(a)
        self.d = d
        self.qdq = np.zeros((3, m))  # upper banded Qᵀ W⁻¹ Q: rows = 2nd super, 1st super, diagonal
        self.qdq[2] = a**2 * d[:-2] + b**2 * d[1:-1] + c**2 * d[2:]
        self.qdq[1, 1:] = b[:-1] * a[1:] * d[1:-2] + c[:-1] * b[1:] * d[2:-1]
        self.qdq[0, 2:] = c[:-2] * a[2:] * d[2:-2]
        self.r = np.zeros((3, m))
        self.r[2] = (h[:-1] + h[1:]) / 3.0
        self.r[1, 1:] = h[1:-1] / 6.0
        flat = self.y.reshape(len(self.x), -1)
        self.qty = (a[:, None] * flat[:-2] + b[:, None] * flat[1:-1] + c[:, None] * flat[2:])

    def fit(self, lam: float) -> PPoly:
        """The smoothing spline for weight λ as a piecewise cubic over [x₀, xₙ₋₁] (shape of y's
        trailing axes; natural ends: g'' = 0 there)."""
        gamma = _solve_spd_banded(self.r + lam * self.qdq, self.qty)
        flat = self.y.reshape(len(self.x), -1)
        q_gamma = np.zeros_like(flat)
        q_gamma[:-2] += self.a[:, None] * gamma
        q_gamma[1:-1] += self.b[:, None] * gamma
        q_gamma[2:] += self.c[:, None] * gamma
        g = flat - lam * self.d[:, None] * q_gamma
        M = np.zeros_like(flat)
        M[1:-1] = gamma
        h = self.h[:, None]
        coef = np.stack([
            (M[1:] - M[:-1]) / (6.0 * h),
            M[:-1] / 2.0,
            (g[1:] - g[:-1]) / h - h * (2.0 * M[:-1] + M[1:]) / 6.0,
            g[:-1],
        ])
        return PPoly(coef.reshape((4, len(self.h)) + self.y.shape[1:]), self.x)


def _solve_spd_banded(upper: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve the symmetric positive definite pentadiagonal system given by its upper band
    ``upper`` (3, m) (rows: 2nd super, 1st super, diagonal) by Cholesky; where rounding makes
    Cholesky fail (a badly conditioned system: weights spanning many decades), by LU with
    pivoting on the full band."""
    try:
        return solveh_banded(upper, rhs)
    except np.linalg.LinAlgError:
        m = upper.shape[1]
        full = np.zeros((5, m))
        full[:3] = upper
        full[3, :-1] = upper[1, 1:]
        full[4, :-2] = upper[0, 2:]
        return solve_banded((2, 2), full, rhs)


def smoothest_within(x: np.ndarray, y: np.ndarray, tolerance: float, deviation, w: np.ndarray | None = None,
                     log_lam: tuple[float, float] = (-16.0, 4.0), bisections: int = 40) -> PPoly:
    """The smoothing spline of weight λ = 10^log_lam[1] if its ``deviation(g(x), y)`` (n,) stays
    within ``tolerance`` at every point, else the smoothest that does (largest λ, bisected on
    log10 λ down to log_lam[0]); the interpolating spline (λ = 0) if none does."""
    splines = SmoothingSplines(x, y, w)

    def within(lam: float) -> PPoly | None:
        g = splines.fit(lam)
        return g if deviation(g(x), y).max() <= tolerance else None

    lo, hi = log_lam
    best = within(10.0 ** hi)
    if best is not None:
        return best
    best = splines.fit(0.0)
    for _ in range(bisections):
        mid = 0.5 * (lo + hi)
        g = within(10.0 ** mid)
        if g is not None:
            lo, best = mid, g
        else:
            hi = mid
    return best



def locally_smoothest(x: np.ndarray, y: np.ndarray, tolerance: float, deviation, lam: float,
                      w: np.ndarray | None = None, rounds: int = 30) -> PPoly:
    """The smoothing spline of weight λ (bandwidth (λ·Δ/w)^¼ for a mean step Δ) with the weights
    w (n,) raised ×4, round by round, at the points where ``deviation(g(x), y)`` (n,) exceeds
    ``tolerance``: it smooths at λ's bandwidth wherever the data allow and follows them where
    they bend (one λ for the whole curve would be set by its tightest bend). If ``rounds`` do not
    bring every point within tolerance, ``smoothest_within`` on the weights reached (λ bisected)."""
    w = np.ones(len(x)) if w is None else np.asarray(w, float).copy()
    for _ in range(rounds):
        g = SmoothingSplines(x, y, w).fit(lam)
        far = deviation(g(x), y) > tolerance
        if not far.any():
            return g
        w[far] *= 4.0
    return smoothest_within(x, y, tolerance, deviation, w=w, log_lam=(-16.0, float(np.log10(lam))))
