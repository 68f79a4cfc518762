"""DP kernels (fpcell.plan) against plain-Python references written from the definitions.

References: every edge is judged pair by pair from the LayeredGraph rules; ``velocity`` and
``exact`` are checked by enumerating every path; ``paper`` by a loop-by-loop transcription of
seed 000 Algorithm 2 (ties: the predecessor of the smallest lattice move wins, the final node is
the lowest branch, then the lowest index). Random graphs use dyadic joint values and power-of-two
velocities so that both sides compute the same floating-point edge times.
"""

import dataclasses
import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fpcell.plan import BINDING_REASONS, LayeredGraph, MotionLimits, PlanResult, plan, plan_dijkstra

INF = math.inf
SETTINGS = settings(max_examples=100, derandomize=True, deadline=None)


# ---------------------------------------------------------------- references (plain Python)

def ref_angle(d):
    """Shortest angular difference in (−π, π]."""
    r = d % (2 * math.pi)
    return r - 2 * math.pi if r > math.pi else r


def ref_move(g, i, j, k):
    """The lattice move j → k if it is inside layer i's window, else None: per axis the offset
    d ≡ k_a − j_a (mod m_a on a wrapping axis) in [lo, hi] of least |d| (then negative first)."""
    jm, km = np.unravel_index(j, g.dims), np.unravel_index(k, g.dims)
    move = []
    for a, m in enumerate(g.dims):
        delta = int(km[a]) - int(jm[a])
        reps = [delta + s * m for s in (range(-3, 4) if g.wrap[a] else (0,))]
        reps = [d for d in reps if g.window_lo[i, a] <= d <= g.window_hi[i, a]]
        if not reps:
            return None
        move.append(min(reps, key=lambda d: (abs(d), d)))
    return move


def ref_rank(g, i, j, k):
    """Tie order of predecessor j of k: smallest move first (Σ|d|, then axis by axis |d|, d)."""
    move = ref_move(g, i, j, k)
    return (sum(abs(d) for d in move),) + tuple((abs(d), d) for d in move)


def ref_edges(g, lim):
    """Per layer i ≥ 1: time[i][j][k][b] (inf: no edge), dq[i][j][k][b] (J,) and the first failed
    rule reason[i][j][k][b] (None: an edge, or j not ok)."""
    n, M, B, J = g.shape
    time, dq, reason = [None], [None], [None]
    for i in range(1, n):
        ti = np.full((M, M, B), INF)
        di = np.zeros((M, M, B, J))
        ri = np.full((M, M, B), None, dtype=object)
        for j, k, b in itertools.product(range(M), range(M), range(B)):
            d = g.q[i, k, b] - g.q[i - 1, j, b]
            d = np.array([ref_angle(x) if lim.angular[c] else x for c, x in enumerate(d)])
            t = max(max(abs(x) / lim.velocity[c] for c, x in enumerate(d)), g.t_min[i])
            if not g.ok[i, k, b]:
                ri[j, k, b] = "inadmissible"
            elif ref_move(g, i, j, k) is None:
                ri[j, k, b] = "window"
            elif any(abs(x) > lim.max_step[c] for c, x in enumerate(d)):
                ri[j, k, b] = "step"
            elif t > g.t_max[i]:
                ri[j, k, b] = "time"
            elif g.ok[i - 1, j, b]:
                ti[j, k, b], di[j, k, b] = t, d
        time.append(ti)
        dq.append(di)
        reason.append(ri)
    return time, dq, reason


def ref_accel(d1, t1, d2, t2, acc):
    """Seed eq. (17) for every joint."""
    return all(abs(2 / (t1 + t2) * (d2[c] / t2 - d1[c] / t1)) <= acc[c] for c in range(len(acc)))


def ref_binding(g, reason, layer, reached):
    """Counts per reason over (reached j of layer − 1, every k, same branch)."""
    counts = dict.fromkeys(BINDING_REASONS, 0)
    M, B = g.shape[1], g.shape[2]
    for j, k, b in itertools.product(range(M), range(M), range(B)):
        if reached[j, b]:
            counts[reason[layer][j, k, b] or "acceleration"] += 1
    return counts


def brute(g, lim, edges, accel):
    """Enumerate every path of every branch: (best cost — time plus node costs —, dead layer or
    None, reached (M, B) bool at dead − 1: the nodes that some feasible path prefix ends at)."""
    time, dq, _ = edges
    n, M, B, J = g.shape
    seq = np.indices((M,) * n).reshape(n, -1).T
    triple_ok = [None, None]
    for i in range(2, n):
        table = np.zeros((M, M, M, B), bool)
        for h, j, k, b in itertools.product(range(M), range(M), range(M), range(B)):
            if time[i - 1][h, j, b] < INF and time[i][j, k, b] < INF:
                table[h, j, k, b] = ref_accel(dq[i - 1][h, j, b], time[i - 1][h, j, b], dq[i][j, k, b],
                                              time[i][j, k, b], lim.acceleration)
        triple_ok.append(table)
    best = INF
    alive = np.empty((B, len(seq), n), bool)
    for b in range(B):
        alive[b, :, 0] = g.ok[0, seq[:, 0], b]
        cost = g.node_cost[0, seq[:, 0], b].copy()
        for i in range(1, n):
            t = time[i][seq[:, i - 1], seq[:, i], b]
            good = alive[b, :, i - 1] & (t < INF)
            if accel and i >= 2:
                good &= triple_ok[i][seq[:, i - 2], seq[:, i - 1], seq[:, i], b]
            alive[b, :, i] = good
            cost += np.where(good, t + g.node_cost[i, seq[:, i], b], 0.0)
        if alive[b, :, -1].any():
            best = min(best, cost[alive[b, :, -1]].min())
    layer_alive = alive.any(axis=(0, 1))
    if layer_alive.all():
        return best, None, None
    dead = int(np.argmin(layer_alive))
    reached = np.zeros((M, B), bool)
    for b in range(B):
        if dead:
            reached[np.unique(seq[alive[b, :, dead - 1], dead - 1]), b] = True
    return best, dead, reached


def ref_paper(g, lim, edges):
    """Seed 000 Algorithm 2 loop by loop, per branch: D(k, i) = min_j D(j, i−1) + dist, the
    acceleration test from the third layer on with L(P(j, i−1), i−2); argmin ties to the smallest
    lattice move; node costs added after the min. Returns (D_min, path k0, branch, dead layer, reached (M, B) at dead − 1)."""
    time, dq, _ = edges
    n, M, B, J = g.shape
    tables = []
    for b in range(B):
        D = [[g.node_cost[0, k, b] if g.ok[0, k, b] else INF for k in range(M)]]
        P = [[None] * M]
        for i in range(1, n):
            Di, Pi = [], []
            for k in range(M):
                r = []
                for j in range(M):
                    t = time[i][j, k, b]
                    if t < INF and D[i - 1][j] < INF:
                        if i >= 2:
                            h = P[i - 1][j]
                            passed = ref_accel(dq[i - 1][h, j, b], time[i - 1][h, j, b], dq[i][j, k, b], t,
                                               lim.acceleration)
                        else:
                            passed = True
                        r.append(D[i - 1][j] + t if passed else INF)
                    else:
                        r.append(INF)
                m = min(r)
                Di.append(m + g.node_cost[i, k, b])
                Pi.append(min((j for j in range(M) if r[j] == m), key=lambda j: ref_rank(g, i, j, k))
                          if m < INF else None)
            D.append(Di)
            P.append(Pi)
        tables.append((D, P))
    for i in range(n):
        if all(D[i][k] == INF for D, _ in tables for k in range(M)):
            reached = np.array([[tables[b][0][i - 1][j] < INF for b in range(B)] for j in range(M)]) if i else None
            return INF, None, -1, i, reached
    best, kb = INF, None
    for b in range(B):
        for k in range(M):
            if tables[b][0][n - 1][k] < best:
                best, kb = tables[b][0][n - 1][k], (k, b)
    k, b = kb
    path = [k]
    for i in range(n - 1, 0, -1):
        k = tables[b][1][i][k]
        path.append(k)
    return best, path[::-1], b, None, None


# ---------------------------------------------------------------- random graphs

@st.composite
def cases(draw):
    """A random (LayeredGraph, MotionLimits): 3–6 layers, M = 2–6 over a 1- or 2-axis lattice
    (each axis wrapping or not), 1–3 branches and joints, random windows, ok masks and bounds;
    node costs 0 or dyadic (exact sums, ties stay ties)."""
    two_axis = draw(st.booleans())
    dims = draw(st.sampled_from([(2, 2), (2, 3), (3, 2)])) if two_axis else (draw(st.integers(2, 6)),)
    M = int(np.prod(dims))
    n = draw(st.integers(3, 6))
    B, J = draw(st.integers(1, 3)), draw(st.integers(1, 3))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    nP = len(dims)
    lo = rng.integers(-max(dims), 1, (n, nP))
    hi = lo + rng.integers(0, 2 * max(dims) + 1, (n, nP))
    q = rng.integers(-40, 41, (n, M, B, J)) / 8.0
    ok = rng.random((n, M, B)) < draw(st.sampled_from([0.6, 0.85, 1.0]))
    t_min = rng.choice([0.125, 0.25, 0.5, 1.0], n)
    t_max = np.where(rng.random(n) < 0.7, INF, rng.choice([1.0, 2.0, 4.0], n))
    node_cost = rng.integers(0, 17, (n, M, B)) / 64.0 if draw(st.booleans()) else None
    g = LayeredGraph(q, ok, dims, lo, hi, rng.random(nP) < 0.5, t_min, t_max, node_cost)
    lim = MotionLimits(rng.choice([0.5, 1.0, 2.0, 4.0], J), rng.choice([0.5, 1.0, 2.0, 4.0, 16.0], J),
                       np.where(rng.random(J) < 0.5, INF, rng.choice([2.0, 3.0, 5.0], J)), rng.random(J) < 0.5)
    return g, lim


def check_path(g, lim, r: PlanResult, edges):
    """A feasible result is a path of edges whose times are dt, whose sum is total, and whose
    cost is total plus the node costs along it."""
    time = edges[0]
    n = g.shape[0]
    assert r.node.shape == (n,) and r.dt.shape == (n - 1,)
    for i in range(1, n):
        assert time[i][r.node[i - 1], r.node[i], r.branch] == pytest.approx(r.dt[i - 1], rel=1e-12)
    assert r.total == pytest.approx(r.dt.sum(), rel=1e-12)
    assert r.cost == pytest.approx(r.total + g.node_cost[np.arange(n), r.node, r.branch].sum(), rel=1e-12)


def check_infeasible(g, r: PlanResult, edges, dead, reached):
    assert not r.feasible and r.total == INF and r.dead_layer == dead
    if dead == 0:
        assert r.binding["inadmissible"] == g.shape[1] * g.shape[2]
    else:
        assert r.binding == ref_binding(g, edges[2], dead, reached)


@SETTINGS
@given(cases())
def test_velocity_equals_enumeration_and_dijkstra(case):
    g, lim = case
    edges = ref_edges(g, lim)
    best, dead, reached = brute(g, lim, edges, accel=False)
    r, rd = plan(g, lim, "velocity"), plan_dijkstra(g, lim)
    if best < INF:
        assert r.feasible and rd.feasible
        assert r.cost == pytest.approx(best, rel=1e-12) and rd.cost == pytest.approx(best, rel=1e-12)
        check_path(g, lim, r, edges)
        check_path(g, lim, rd, edges)
    else:
        check_infeasible(g, r, edges, dead, reached)
        check_infeasible(g, rd, edges, dead, reached)


@SETTINGS
@given(cases())
def test_exact_equals_enumeration(case):
    g, lim = case
    edges = ref_edges(g, lim)
    best, dead, reached = brute(g, lim, edges, accel=True)
    r = plan(g, lim, "exact")
    if best < INF:
        assert r.feasible and r.cost == pytest.approx(best, rel=1e-12)
        check_path(g, lim, r, edges)
        time, dq, _ = edges
        for i in range(2, g.shape[0]):
            h, j, k = r.node[i - 2:i + 1]
            assert ref_accel(dq[i - 1][h, j, r.branch], time[i - 1][h, j, r.branch], dq[i][j, k, r.branch],
                             time[i][j, k, r.branch], lim.acceleration)
        assert plan(g, lim, "velocity").cost <= r.cost
    else:
        check_infeasible(g, r, edges, dead, reached)


@SETTINGS
@given(cases())
def test_paper_equals_algorithm_2(case):
    g, lim = case
    edges = ref_edges(g, lim)
    best, path, branch, dead, reached = ref_paper(g, lim, edges)
    r = plan(g, lim, "paper")
    if best < INF:
        assert r.feasible and r.branch == branch and r.node.tolist() == path
        assert r.cost == pytest.approx(best, rel=1e-12)
        check_path(g, lim, r, edges)
        assert plan(g, lim, "exact").cost <= r.cost  # the greedy path passes every triple test
    else:
        check_infeasible(g, r, edges, dead, reached)


@SETTINGS
@given(cases(), st.integers(0, 2), st.sampled_from([0.5, 0.25]))
def test_tighter_limits_never_faster(case, joint, factor):
    g, lim = case
    c = joint % len(lim.velocity)
    slower = MotionLimits(lim.velocity * np.where(np.arange(len(lim.velocity)) == c, factor, 1.0),
                          lim.acceleration, lim.max_step, lim.angular)
    weaker = MotionLimits(lim.velocity, lim.acceleration * np.where(np.arange(len(lim.velocity)) == c, factor, 1.0),
                          lim.max_step, lim.angular)
    v = plan(g, lim, "velocity").cost
    assert plan(g, slower, "velocity").cost >= v
    assert plan(g, weaker, "velocity").cost == v
    assert plan(g, weaker, "exact").cost >= plan(g, lim, "exact").cost


# ---------------------------------------------------------------- hand-made graphs

def line_graph(q, ok=None, t_min=1.0, t_max=INF, lo=-100, hi=100):
    """One joint, one branch, a 1-axis lattice: q (n, M) rad."""
    q = np.asarray(q, float)
    n, M = q.shape
    ok = np.ones((n, M), bool) if ok is None else np.asarray(ok, bool)
    return LayeredGraph(q[:, :, None, None], ok[:, :, None], (M,), np.full((n, 1), lo), np.full((n, 1), hi),
                        np.array([False]), np.full(n, t_min), np.full(n, t_max))


def one_joint(velocity=1.0, acceleration=1.0, max_step=INF):
    return MotionLimits(np.array([velocity]), np.array([acceleration]), np.array([max_step]), np.array([False]))


def test_paper_greedy_weakness():
    """Layer 0: A = −0.5, B = 2; layer 1: X = 0; layer 2: Y = −1, Y2 = 2.5 (t_min 1 s, 1 rad/s,
    1 rad/s²). A → X is the cheaper way into X (1 s against 2 s), so the greedy stores A; then
    X → Y fails (17) after A (|2/2 · (−1 − 0.5)| = 1.5) though it passes after B (0). Paper takes
    A → X → Y2 (3.5 s); exact finds B → X → Y (3 s). Without Y2 the paper misses the only path."""
    q = [[-0.5, 2.0], [0.0, 0.0], [-1.0, 2.5]]
    ok = [[True, True], [True, False], [True, True]]
    g, lim = line_graph(q, ok), one_joint()
    exact, paper = plan(g, lim, "exact"), plan(g, lim, "paper")
    assert exact.node.tolist() == [1, 0, 0] and exact.total == 3.0
    assert paper.node.tolist() == [0, 0, 1] and paper.total == 3.5
    assert plan(g, lim, "velocity").total == 2.0
    no_y2 = line_graph(q, [[True, True], [True, False], [True, False]])
    assert plan(no_y2, lim, "exact").total == 3.0
    missed = plan(no_y2, lim, "paper")
    assert not missed.feasible and missed.dead_layer == 2
    assert missed.binding == {"inadmissible": 1, "window": 0, "step": 0, "time": 0, "acceleration": 1}


@pytest.mark.parametrize("algorithm", ["velocity", "paper", "exact"])
def test_node_cost_decides_among_equal_times(algorithm):
    """Three parallel lines at t_min: without node costs the lowest index wins the tie; a cost on
    lines 0 and 2 leaves line 1, at the same time; a cost larger than what another line's time
    adds is paid by the time instead (the DP minimises the sum)."""
    n = 4
    q = np.tile([0.0, 1.0, 2.0], (n, 1))
    lim = one_joint()
    plain = line_graph(q, lo=0, hi=0)
    assert plan(plain, lim, algorithm).node.tolist() == [0] * n
    cost = np.zeros((n, 3, 1))
    cost[:, [0, 2]] = 0.125
    r = plan(dataclasses.replace(plain, node_cost=cost), lim, algorithm)
    assert r.node.tolist() == [1] * n and r.total == 3.0 and r.cost == 3.0
    q[1:, 1] = [2.0, 3.0, 4.0]  # line 1 now moves 1 rad per edge at 0.5 rad/s: 2 s an edge
    r = plan(dataclasses.replace(line_graph(q, lo=0, hi=0), node_cost=cost), one_joint(velocity=0.5), algorithm)
    assert r.node.tolist() == [0] * n and r.total == 3.0 and r.cost == 3.5


def test_exact_tighter_velocity_can_be_faster():
    """A model property, not a bug: edge times are the fastest (15), so a path can fail (17) at
    1 rad/s... and pass when a lower velocity limit slows its edges. Path P: 0 → 2 → 2 (t_min 0.5 s,
    1 rad/s²) fails at 2 rad/s (|2/1.5 · (0 − 2)| = 2.67) and passes at 1 rad/s (0.8) in 2.5 s;
    path Q: 10 → 13 → 16 takes 3 s at 2 rad/s. Exact: 3 s at 2 rad/s, 2.5 s at 1 rad/s."""
    g = line_graph([[0.0, 10.0], [2.0, 13.0], [2.0, 16.0]], t_min=0.5)
    fast, slow = one_joint(2.0, 1.0, max_step=4.0), one_joint(1.0, 1.0, max_step=4.0)
    assert plan(g, fast, "exact").total == 3.0 and plan(g, fast, "exact").node.tolist() == [1, 1, 1]
    assert plan(g, slow, "exact").total == 2.5 and plan(g, slow, "exact").node.tolist() == [0, 0, 0]
    assert plan(g, fast, "velocity").total == 1.5 and plan(g, slow, "velocity").total == 2.5


@pytest.mark.parametrize("algorithm", ["velocity", "paper", "exact"])
def test_planted_optimum(algorithm):
    """A straight path at t_min per edge in a random graph of slow edges is found exactly."""
    rng = np.random.default_rng(7)
    n, dims, B, J = 40, (6, 5), 3, 7
    M = 30
    q = rng.uniform(-3, 3, (n, M, B, J))
    k0, b0 = 17, 2
    q[:, k0, b0] = 0.3 + 0.004 * np.arange(n)[:, None] * np.arange(1, J + 1)
    ok = rng.random((n, M, B)) < 0.9
    ok[:, k0, b0] = True
    g = LayeredGraph(q, ok, dims, np.full((n, 2), -2), np.full((n, 2), 2), np.array([False, True]),
                     np.full(n, 0.05), np.full(n, INF))
    lim = MotionLimits(np.full(J, 1.5), np.full(J, 4.0), np.full(J, INF), np.zeros(J, bool))
    r = plan(g, lim, algorithm)
    assert r.feasible and r.branch == b0 and (r.node == k0).all()
    assert r.total == pytest.approx(0.05 * (n - 1), rel=1e-12)


def test_dp_equals_dijkstra_larger():
    rng = np.random.default_rng(3)
    n, dims, B, J = 30, (8, 4), 2, 4
    M = 32
    q = np.cumsum(rng.normal(0, 0.05, (n, M, B, J)), axis=0) + np.linspace(0, 1, M)[None, :, None, None]
    ok = rng.random((n, M, B)) < 0.85
    g = LayeredGraph(q, ok, dims, np.full((n, 2), -2), np.full((n, 2), 1), np.array([True, False]),
                     np.full(n, 0.02), np.full(n, 0.5))
    lim = MotionLimits(np.array([1.0, 0.7, 2.0, 1.3]), np.full(J, 10.0), np.full(J, 0.3), np.array([1, 0, 0, 1], bool))
    r, rd = plan(g, lim, "velocity"), plan_dijkstra(g, lim)
    assert r.feasible and r.total == pytest.approx(rd.total, rel=1e-12)
    assert r.total <= plan(g, lim, "exact").total <= plan(g, lim, "paper").total


@pytest.mark.parametrize("algorithm", ["velocity", "paper", "exact"])
def test_infeasible_reports_dead_layer(algorithm):
    q = [[0.0, 1.0, 2.0]] * 5
    cases = [  # (graph, limits, dead layer, binding reason that takes every candidate)
        (line_graph(q, lo=2, hi=1), one_joint(), 1, "window"),
        (line_graph([[0.0, 0.0, 0.0]] * 3 + [[5.0, 6.0, 7.0]] * 2), one_joint(max_step=2.0), 3, "step"),
        (line_graph([[0.0, 0.0, 0.0]] * 2 + [[3.0, 3.0, 3.0]] * 3, t_max=2.0), one_joint(), 2, "time"),
        (line_graph(q, ok=[[True] * 3] * 3 + [[False] * 3] * 2), one_joint(), 3, "inadmissible"),
    ]
    for g, lim, dead, reason in cases:
        r = plan(g, lim, algorithm)
        assert not r.feasible and r.dead_layer == dead and r.node.size == 0 and r.branch == -1
        assert r.binding[reason] == sum(r.binding.values()) > 0
    none = plan(line_graph(q, ok=np.zeros((5, 3), bool)), one_joint(), algorithm)
    assert none.dead_layer == 0 and none.binding["inadmissible"] == 3


def test_single_layer_and_bad_input():
    g = line_graph([[3.0, 1.0, 2.0]], ok=[[False, True, True]])
    for algorithm in ("velocity", "paper", "exact"):
        r = plan(g, one_joint(), algorithm)
        assert r.feasible and r.node.tolist() == [1] and r.total == 0.0 and r.dt.size == 0
    with pytest.raises(ValueError):
        plan(g, MotionLimits(np.ones(2), np.ones(2), np.ones(2), np.zeros(2, bool)), "exact")
    with pytest.raises(ValueError):
        plan(g, one_joint(), "astar")
    with pytest.raises(ValueError):
        LayeredGraph(np.zeros((2, 3, 1, 1)), np.ones((2, 3, 1)), (2,), np.zeros((2, 1)), np.zeros((2, 1)),
                     np.zeros(1, bool), np.ones(2), np.ones(2))


def _kernel_pair(g, lim, algorithm):
    """(sparse, dense) results of ``algorithm`` with the kernel choice forced."""
    import fpcell.plan.dp as dp
    saved = dp.SPARSE_BELOW
    try:
        dp.SPARSE_BELOW = dict.fromkeys(saved, 2.0)  # always the sparse kernel
        sparse = plan(g, lim, algorithm)
        dp.SPARSE_BELOW = dict.fromkeys(saved, 0.0)  # always the dense one
        dense = plan(g, lim, algorithm)
    finally:
        dp.SPARSE_BELOW = saved
    return sparse, dense


def assert_same(a: PlanResult, b: PlanResult):
    """Equal results, bit for bit (the sparse velocity kernel's edge times included)."""
    assert a.feasible == b.feasible and a.branch == b.branch and a.dead_layer == b.dead_layer
    assert np.array_equal(a.node, b.node) and a.total == b.total and a.binding == b.binding
    assert a.cost == b.cost or (a.cost is None and b.cost is None)
    assert np.array_equal(a.dt, b.dt)


def test_sparse_velocity_kernel_on_a_single_layer():
    for ok in ([[False, True, True]], [[False, False, False]]):
        assert_same(*_kernel_pair(line_graph([[3.0, 1.0, 2.0]], ok=ok), one_joint(), "velocity"))


@SETTINGS
@given(cases())
def test_sparse_velocity_kernel_equals_the_dense_one(case):
    assert_same(*_kernel_pair(*case, "velocity"))


@SETTINGS
@given(cases())
def test_sparse_exact_kernel_equals_the_dense_one(case):
    assert_same(*_kernel_pair(*case, "exact"))


@pytest.mark.parametrize("seed", range(4))
def test_sparse_exact_kernel_on_larger_blocks(seed):
    """Blocks of more states than a chunk of ``_first_pass`` (an all-to-all 2-axis band and a
    narrow wrapping window), dyadic values for ties, limits where (17) binds often."""
    rng = np.random.default_rng(seed)
    n, dims, B, J = 7, (6, 7), 2, 3
    M = 42
    q = np.cumsum(rng.integers(-4, 5, (n, M, B, J)) / 16.0, axis=0)
    ok = rng.random((n, M, B)) < 0.8
    wide = seed % 2 == 0
    lo, hi = (np.full((n, 2), -7), np.full((n, 2), 7)) if wide else (np.full((n, 2), -1), np.full((n, 2), 2))
    g = LayeredGraph(q, ok, dims, lo, hi, np.array([False, not wide]), np.full(n, 0.25), np.full(n, INF))
    lim = MotionLimits(np.array([1.0, 2.0, 0.5]), np.array([1.5, 3.0, 0.75]), np.full(J, 1.0),
                       np.array([False, True, False]))
    sparse, dense = _kernel_pair(g, lim, "exact")
    assert_same(sparse, dense)
    assert sparse.feasible and sparse.total > plan(g, lim, "velocity").total  # (17) binds


@st.composite
def lattice_cases(draw):
    """``cases`` with the last joints (one per lattice axis, the positioner) on the lattice: index
    · step on each axis, the same in every layer and branch; then a share of the nodes moved off
    it (to another lattice node's values), where the sparse kernel must not use its lattice
    bounds and tables."""
    g, lim = draw(cases())
    n, M, B, J = g.shape
    L = min(len(g.dims), J)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    index = np.stack(np.unravel_index(np.arange(M), g.dims), axis=1)[:, -L:]
    values = index * rng.choice([0.25, 0.5, 1.0], L)  # (M, L)
    q = g.q.copy()
    q[..., J - L:] = values[None, :, None, :]
    moved = rng.random((n, M, B)) < draw(st.sampled_from([0.0, 0.05, 0.3]))
    q[moved, J - L:] = values[rng.integers(0, M, moved.sum())]
    return dataclasses.replace(g, q=q), lim


@SETTINGS
@given(lattice_cases())
def test_sparse_velocity_kernel_on_lattice_positioners(case):
    """The lattice bounds and tables of the sparse kernel change nothing (ties included), also
    where some nodes are off the lattice."""
    g, lim = case
    sparse, dense = _kernel_pair(g, lim, "velocity")
    assert_same(sparse, dense)
    best, _, _ = brute(g, lim, ref_edges(g, lim), accel=False)
    assert sparse.cost == pytest.approx(best, rel=1e-12) if best < INF else not sparse.feasible


@SETTINGS
@given(cases())
def test_window_offsets_cache_is_not_shared(case):
    """The offset lists come from a cache: changing what window_offsets returns changes no later
    result."""
    import fpcell.plan.dp as dp
    g, _ = case
    first = dp.window_offsets(g)
    copies = [a.copy() for a in first]
    for a in first:
        a[...] = 99
    assert all(np.array_equal(a, b) for a, b in zip(dp.window_offsets(g), copies))
