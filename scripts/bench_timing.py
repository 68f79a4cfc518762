"""Benchmark of fpcell.motion.retime on a synthetic 7-joint course (no cell needed).

Course: n knots of a robot (6 joints) + turntable (1 joint) following a curve; each joint is a sum of
three sinusoids of the course parameter s with seeded random amplitudes and phases (swings of 1–2
rad); s = (1 − cos πu)/2 with u uniform, so the path leaves and reaches rest smoothly (a rest-to-rest
spline through a path that starts at full slope would brake within its first interval). Initial
intervals h0 equal (u is the time-like parameter). Limits are
those of a mid-size industrial robot and a turntable. Reported: the feasible scaled time (seed 001
§III.H), the optimised time, compute time, SLSQP iterations and dense-sample (1 ms) violations, for
(a) the 1,000-knot course, time-optimal (k_J = 0) and time-jerk (k_J > 0); (b) the window length
chosen against a single window over the whole course (the full problem with its dense Jacobian) on
a 200-knot course.

    .venv/bin/python scripts/bench_timing.py
"""

import time

import numpy as np

from fpcell.motion import JointLimits, retime

LIMITS = JointLimits(velocity=np.array([2.3, 2.3, 2.3, 5.2, 5.2, 7.0, 1.6]),
                     acceleration=np.array([9.0, 9.0, 9.0, 20.0, 20.0, 30.0, 3.0]),
                     jerk=np.array([60.0, 60.0, 60.0, 150.0, 150.0, 250.0, 15.0]))


def course(n, seed=0):
    """Knots q (n, 7) rad and initial intervals h0 (n − 1,) s of a smooth synthetic course."""
    rng = np.random.default_rng(seed)
    s = (0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, n)))[:, None]  # at rest at both ends
    freq = np.array([1.0, 2.5, 5.0])
    amp = rng.uniform(0.1, 0.8, (3, 7)) / freq[:, None]
    phase = rng.uniform(0, 2 * np.pi, (3, 7))
    q = sum(amp[k] * np.sin(2 * np.pi * freq[k] * s + phase[k]) for k in range(3))
    return q, np.ones(n - 1)


def run(label, q, h0, **kwargs):
    start = time.perf_counter()
    res = retime(q, LIMITS, h0, **kwargs)
    elapsed = time.perf_counter() - start
    print(f"{label:<38} initial {res.initial_time:8.4f} s  optimised {res.optimised_time:8.4f} s "
          f"({100 * (1 - res.optimised_time / res.initial_time):5.1f} % less)  compute {elapsed:6.2f} s  "
          f"iters {res.iterations:5d}  sweeps {res.sweeps:2d}  ratios v/a/j "
          f"{res.velocity_ratio:.4f}/{res.acceleration_ratio:.4f}/{res.jerk_ratio:.4f}  "
          f"violations {res.violations}  {res.status.value}")
    return res


def main():
    q, h0 = course(1000)
    print(f"(a) 1,000 knots × 7 joints, swings {np.ptp(q, axis=0).round(2)} rad")
    run("time-optimal k_T=1, k_J=0", q, h0, k_T=1.0, k_J=0.0)
    run("time-jerk k_T=1, k_J=1e-4", q, h0, k_T=1.0, k_J=1e-4)
    q, h0 = course(200, seed=1)
    print("(b) 200 knots × 7 joints, k_J = 0: window length")
    for window in (20, 40, 199):
        run(f"window {window}" + (" (full problem)" if window == 199 else ""), q, h0, window=window)


if __name__ == "__main__":
    main()
