"""Benchmark of the fp-plan DP kernels on synthetic layered graphs (no cell needed).

Graphs (``synthetic_graph``): a course winding around a part on an endless turntable, lattice
q_P(k) = 2π·k/m − π (wrapping); robot joints smooth functions of the course parameter and of q_P
plus a per-branch offset; per branch an unreachable band of ±35° that turns with the course.
Sizes: (a) the seed's example, n = 100 × 1° (M = 360), 2-axis robot + positioner, one branch —
all-to-all (as the seed) and a ±10-sample window; (b) n = 1000 × 1°, 8 branches, 6-axis robot +
positioner, ±10 samples; (c) the velocity DP against the Dijkstra baseline on (a) and (b); the
exact DP on (a), (b) and a coarse 1000 × 5° × 8-branch graph (±2 samples).

The turntable's 50 rad/s² is high on purpose: the finite-difference test (17) on a 1°–5° lattice
with 10–20 ms segments sees every change of the sample rate as a large acceleration, so with a
realistic 20 rad/s² these courses are infeasible for paper and exact alike (printed as a case).

    .venv/bin/python scripts/bench_plan_dp.py
"""

import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from fpcell.plan import LayeredGraph, MotionLimits, plan, plan_dijkstra
from fpcell.plan.dijkstra import edge_list

SEED_CPP_S = 1.0  # seed 000 §4.2.1: Algorithm 2 with the acceleration test, 100 points × 1°, C++


def synthetic_graph(n, m, B, n_robot, half_window, t_min, turns, seed=0):
    """Layered graph (n, m, B, n_robot + 1) of a course winding ``turns`` times around a part on
    a turntable: robot joint c = a_c·sin(q_P + 2π·turns·s + φ_c) + b_c·cos(2π·s + ψ_c) + branch
    offset, so that turning the table with the course (q_P ≈ −2π·turns·s) holds the robot still."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, n)[:, None, None]
    qp = (2 * np.pi * np.arange(m) / m - np.pi)[None, :, None]
    branch = np.arange(B)[None, None, :]
    amp = rng.uniform(0.4, 1.0, n_robot)
    phase = rng.uniform(-np.pi, np.pi, (2, n_robot))
    drift = rng.uniform(0.2, 0.6, n_robot)
    flips = rng.uniform(-0.5, 0.5, (B, n_robot))
    q = np.empty((n, m, B, n_robot + 1))
    for c in range(n_robot):
        q[..., c] = (amp[c] * (1 + 0.1 * branch) * np.sin(qp + 2 * np.pi * turns * s + phase[0, c])
                     + drift[c] * np.cos(2 * np.pi * s + phase[1, c]) + flips[:, c][None, None, :])
    q[..., n_robot] = qp
    band = np.cos(qp + 2 * np.pi * turns * s - 2 * np.pi * branch / max(B, 1) - 2.0) > np.cos(np.radians(35))
    ok = ~band
    lo = np.full((n, 1), -half_window if half_window is not None else -m)
    hi = np.full((n, 1), half_window if half_window is not None else m)
    return LayeredGraph(q, ok, (m,), lo, hi, np.array([True]), np.full(n, t_min), np.full(n, np.inf))


def limits(n_robot, turntable_acceleration=50.0):
    """Robot 2–6 rad/s, 15–40 rad/s²; endless turntable 1.5 rad/s, 50 rad/s² by default."""
    v = np.array([2.0, 2.0, 2.5, 5.0, 5.0, 6.0])[:n_robot]
    a = np.array([15.0, 15.0, 20.0, 30.0, 30.0, 40.0])[:n_robot]
    return MotionLimits(np.append(v, 1.5), np.append(a, turntable_acceleration), np.full(n_robot + 1, np.inf),
                        np.append(np.zeros(n_robot, bool), True))


def timed(fn, repeat, warm=True):
    """(best wall time s over repeat runs, after one warm-up run if warm, result)."""
    result = fn() if warm else None
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def report(name, g, lim, algorithms, repeat=5):
    """Time each algorithm on g; returns {algorithm: (s, PlanResult)}."""
    n, M, B, J = g.shape
    print(f"\n{name}: n={n} M={M} B={B} J={J} window={int(g.window_hi[1, 0] - g.window_lo[1, 0] + 1)} samples")
    out = {}
    for a in algorithms:
        if a == "dijkstra":
            t, r = timed(lambda: plan_dijkstra(g, lim), 1, warm=False)
        else:
            t, r = timed(lambda: plan(g, lim, a), repeat)
        out[a] = (t, r)
        state = f"total {r.total:.4f} s" if r.feasible else f"infeasible at layer {r.dead_layer} {r.binding}"
        print(f"  {a:9s} {1e3 * t:9.2f} ms   {state}")
    return out


def dijkstra_split(g, lim):
    """(edges, build s, solve s) of the Dijkstra baseline."""
    n, M, B, J = g.shape
    t0 = time.perf_counter()
    tail, head, weight = edge_list(g, lim)
    csgraph = sp.csr_array((weight, (tail, head)), shape=(n * M * B + 2,) * 2)
    t1 = time.perf_counter()
    dijkstra(csgraph, directed=True, indices=n * M * B, return_predecessors=True)
    return len(weight), t1 - t0, time.perf_counter() - t1


def main():
    lim3, lim7 = limits(2), limits(6)
    a_full = synthetic_graph(100, 360, 1, 2, None, 0.02, turns=1)
    a_win = synthetic_graph(100, 360, 1, 2, 10, 0.02, turns=1)
    b = synthetic_graph(1000, 360, 8, 6, 10, 0.01, turns=2, seed=1)
    coarse = synthetic_graph(1000, 72, 8, 6, 2, 0.01, turns=2, seed=1)
    coarse4 = synthetic_graph(1000, 72, 8, 6, 2, 0.01, turns=4, seed=1)
    ra = report("(a) seed size, all-to-all (as the seed)", a_full, lim3, ["velocity", "paper", "exact", "dijkstra"], 3)
    rw = report("(a) seed size, window ±10", a_win, lim3, ["velocity", "paper", "exact", "dijkstra"])
    rb = report("(b) 1000 × 1° × 8 branches, 6-axis robot, window ±10", b, lim7, ["velocity", "paper", "exact", "dijkstra"], 3)
    rc = report("coarse 1000 × 5° × 8 branches, window ±2, 2 turns", coarse, lim7, ["velocity", "paper", "exact"])
    report("coarse, 4 turns", coarse4, lim7, ["paper", "exact"])
    report("coarse, 2 turns, turntable 20 rad/s²", coarse, limits(6, 20.0), ["paper", "exact"])
    print("\nDijkstra baseline split")
    for name, g, lim in (("(a) all-to-all", a_full, lim3), ("(a) ±10", a_win, lim3), ("(b)", b, lim7)):
        edges, build, solve = dijkstra_split(g, lim)
        print(f"  {name:15s} {edges:10d} edges   build {build:7.3f} s   solve {solve:7.3f} s")
    print("\nratios (same run)")
    for name, r in (("(a) all-to-all", ra), ("(a) ±10", rw), ("(b)", rb)):
        print(f"  {name:15s} Dijkstra / velocity DP time = {r['dijkstra'][0] / r['velocity'][0]:7.1f}×")
    for name, r in (("(a) all-to-all", ra), ("(a) ±10", rw)):
        print(f"  {name:15s} seed C++ 1 s / paper time = {SEED_CPP_S / r['paper'][0]:7.1f}×,"
              f" exact / paper time = {r['exact'][0] / r['paper'][0]:5.1f}×")
    for name, r in (("(a) all-to-all", ra), ("(a) ±10", rw), ("coarse", rc)):
        p, e, v = (r[k][1].total for k in ("paper", "exact", "velocity"))
        print(f"  {name:15s} paper / exact total = {p / e:.4f}, exact / velocity total = {e / v:.4f}")


if __name__ == "__main__":
    main()
