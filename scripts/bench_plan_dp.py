"""Benchmark of the fp-plan DP kernels on synthetic layered graphs (no cell needed).

Graphs: a full-turn positioner lattice q_P(k) = 2π·k/m − π (wrapping), robot joints smooth
functions of the course parameter s = i/(n − 1) and of q_P plus a per-branch offset, an
unreachable band of ±35° that sweeps around the turntable along the course (per branch) and 2 %
random holes. Sizes: (a) the seed's example, n = 100 × 1° (M = 360), 2-axis robot + positioner,
one branch (all-to-all, as the seed, and a ±10-sample window); (b) n = 1000 × 1°, 8 branches,
6-axis robot + positioner, ±10 samples; (c) the velocity DP against the Dijkstra baseline; the
exact DP on (a) and on a coarse 1000 × 5° × 8-branch graph (±2 samples).

    .venv/bin/python scripts/bench_plan_dp.py
"""

import time

import numpy as np

from fpcell.plan import LayeredGraph, MotionLimits, plan, plan_dijkstra

SEED_CPP_S = 1.0  # seed 000 §4.2.1: Algorithm 2 with the acceleration test, 100 points × 1°, C++


def synthetic_graph(n, m, B, n_robot, half_window, t_min, seed=0):
    """Layered graph (n, m, B, n_robot + 1) of a robot + turntable course; see the module text."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, n)[:, None, None]
    qp = (2 * np.pi * np.arange(m) / m - np.pi)[None, :, None]
    branch = np.arange(B)[None, None, :]
    amp = rng.uniform(0.2, 0.6, n_robot)
    phase = rng.uniform(-np.pi, np.pi, n_robot)
    freq = rng.uniform(0.5, 1.5, n_robot)
    drift = rng.uniform(0.3, 1.0, n_robot)
    flips = rng.uniform(-0.5, 0.5, (B, n_robot))
    q = np.empty((n, m, B, n_robot + 1))
    for c in range(n_robot):
        q[..., c] = (amp[c] * (1 + 0.1 * branch) * np.sin(qp + phase[c] + 2 * np.pi * freq[c] * s)
                     + drift[c] * np.cos(2 * np.pi * freq[c] * s + phase[c]) + flips[:, c][None, None, :])
    q[..., n_robot] = qp
    band = np.cos(qp - 2 * np.pi * (0.4 * s + branch / max(B, 1))) > np.cos(np.radians(35))
    ok = ~band & (rng.random((n, m, B)) > 0.02)
    lo = np.full((n, 1), -half_window if half_window is not None else -m)
    hi = np.full((n, 1), half_window if half_window is not None else m)
    return LayeredGraph(q, ok, (m,), lo, hi, np.array([True]), np.full(n, t_min), np.full(n, np.inf))


def limits(n_robot):
    """Robot 2–6 rad/s, 15–40 rad/s²; turntable 1.5 rad/s, 8 rad/s² (endless)."""
    v = np.array([2.0, 2.0, 2.5, 5.0, 5.0, 6.0])[:n_robot]
    a = np.array([15.0, 15.0, 20.0, 30.0, 30.0, 40.0])[:n_robot]
    return MotionLimits(np.append(v, 1.5), np.append(a, 8.0), np.full(n_robot + 1, np.inf),
                        np.append(np.zeros(n_robot, bool), True))


def timed(fn, repeat):
    """(best wall time s over repeat runs after one warm-up run, result)."""
    result = fn()
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def report(name, g, lim, algorithms, repeat=5):
    n, M, B, J = g.shape
    print(f"\n{name}: n={n} M={M} B={B} J={J} window={int(g.window_hi[1, 0] - g.window_lo[1, 0] + 1)}")
    out = {}
    for a in algorithms:
        t, r = timed(lambda: plan_dijkstra(g, lim) if a == "dijkstra" else plan(g, lim, a), repeat)
        out[a] = (t, r)
        state = f"total {r.total:.4f} s" if r.feasible else f"infeasible at layer {r.dead_layer} {r.binding}"
        print(f"  {a:9s} {1e3 * t:9.2f} ms   {state}")
    return out


def main():
    a_full = synthetic_graph(100, 360, 1, 2, None, 0.02)
    a_win = synthetic_graph(100, 360, 1, 2, 10, 0.02)
    lim3, lim7 = limits(2), limits(6)
    ra = report("(a) seed size, all-to-all", a_full, lim3, ["velocity", "paper", "exact", "dijkstra"], repeat=3)
    rw = report("(a) seed size, window ±10", a_win, lim3, ["velocity", "paper", "exact", "dijkstra"])
    b = synthetic_graph(1000, 360, 8, 6, 10, 0.01, seed=1)
    rb = report("(b) 1000 × 1° × 8 branches, window ±10", b, lim7, ["velocity", "paper", "dijkstra"], repeat=3)
    coarse = synthetic_graph(1000, 72, 8, 6, 2, 0.01, seed=1)
    rc = report("exact on coarse 1000 × 5° × 8 branches, window ±2", coarse, lim7, ["velocity", "paper", "exact"])
    print("\nratios (same run)")
    for name, r in (("(a) all-to-all", ra), ("(a) ±10", rw), ("(b)", rb)):
        print(f"  {name:15s} Dijkstra / velocity DP = {r['dijkstra'][0] / r['velocity'][0]:7.1f}×")
    for name, r in (("(a) all-to-all", ra), ("(a) ±10", rw)):
        print(f"  {name:15s} seed C++ 1 s / paper = {SEED_CPP_S / r['paper'][0]:7.1f}×,"
              f" exact / paper time = {r['exact'][0] / r['paper'][0]:5.1f}×")
    for name, r in (("(a) all-to-all", ra), ("(a) ±10", rw), ("coarse", rc)):
        p, e, v = (r[k][1].total for k in ("paper", "exact", "velocity"))
        print(f"  {name:15s} paper / exact total = {p / e:.4f}, exact / velocity total = {e / v:.4f}")


if __name__ == "__main__":
    main()
