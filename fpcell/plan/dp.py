"""Dynamic-programming kernels over a layered graph (seed 000 §4.2.1, eqs. (15)–(19), Algorithm 2).

D(k, i) = min_j D(j, i − 1) + Δt(j → k)  (19), with edge time (15) and the process bounds, over
the window offsets of each layer. Three variants (``Algorithm``):

- ``velocity``: no acceleration test; free start node in layer 0 and free end node in layer n − 1.
- ``paper``: Algorithm 2 as the seed gives it — from layer 2 on (the text's third column) a
  candidate j → k must pass the acceleration test (17) on (P(j, i − 1), j, k), P being the
  STORED best predecessor of j and Δt into j its stored edge time (greedy: a predecessor that
  loses at j is never reconsidered, so a feasible or cheaper path can be missed).
- ``exact``: test (17) on every consecutive triple. The DP state is the pair (j, k) of
  consecutive nodes, windowed like the edges; a state's predecessors (h, j) are scanned in
  ascending cost, the first that passes (17) is the optimum. Time and memory ∝ n·M·W·B
  (·log W for the sort, ·W at worst for the scan), W = window size.

Acceleration test (17), for every joint c, edge times t1 (into the middle node) and t2 (out):
|2 / (t1 + t2) · (Δq2_c / t2 − Δq1_c / t1)| ≤ acceleration_c.

Ties: a predecessor of lower lattice index j wins (paper, velocity); the final node is the
lowest branch, then the lowest lattice index (all); for ``exact`` equal-cost predecessor pairs
are taken in window order. Kernels are serial numba functions (cache=True); edge times multiply
by 1/velocity (bit-identical to ``path_times``).
"""

import itertools
import math

import numpy as np
from numba import njit

from fpcell.kinematics.branches import wrap as wrap_angle
from fpcell.plan.layered import BINDING_REASONS, Algorithm, LayeredGraph, MotionLimits, PlanResult

PI = math.pi
TWO_PI = 2.0 * math.pi


def _axis_offsets(lo: int, hi: int, m: int, wraps: bool) -> list[int]:
    """Distinct lattice offsets of one axis inside [lo, hi], nearest first."""
    if wraps:
        d = range(lo, hi + 1) if hi - lo + 1 < m else [r if r <= m // 2 else r - m for r in range(m)]
    else:
        d = range(max(lo, 1 - m), min(hi, m - 1) + 1)
    return sorted(d, key=lambda x: (abs(x), x))


def window_offsets(graph: LayeredGraph) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The distinct windows of the graph as offset lists.

    Returns off (U, W, nP) int64 lattice offsets k_a − j_a of window u (rows ≥ noff[u] unused;
    each wrapping axis's offsets distinct modulo m_a, ordered by Σ|offset|), noff (U,) int64 and
    win (n,) int64, the window of the edges into layer i (win[0] unused).
    """
    n = graph.q.shape[0]
    nP = len(graph.dims)
    keys = np.concatenate([graph.window_lo, graph.window_hi], axis=1)[1:]
    uniq, inverse = np.unique(keys, axis=0, return_inverse=True) if n > 1 else (keys, np.zeros(0, int))
    lists = []
    for key in uniq:
        axes = [_axis_offsets(int(key[a]), int(key[nP + a]), graph.dims[a], bool(graph.wrap[a]))
                for a in range(nP)]
        lists.append(sorted(itertools.product(*axes), key=lambda o: sum(abs(x) for x in o)))
    W = max([len(x) for x in lists] + [1])
    off = np.zeros((max(len(lists), 1), W, nP), dtype=np.int64)
    for u, x in enumerate(lists):
        off[u, :len(x)] = np.array(x, dtype=np.int64).reshape(len(x), nP)
    noff = np.array([len(x) for x in lists] or [0], dtype=np.int64)
    win = np.concatenate([[0], np.ravel(inverse)]).astype(np.int64)
    return off, noff, win


@njit(cache=True)
def fill_pred(off, nw, dims, wrap, pred):
    """pred (M, ≥ nw) int64: the predecessor j of node k through offset w of off (W, nP), −1 off
    the lattice (a wrapping axis wraps)."""
    M = pred.shape[0]
    nP = dims.shape[0]
    ka = np.empty(nP, np.int64)
    for k in range(M):
        rem = k
        for a in range(nP - 1, -1, -1):
            ka[a] = rem % dims[a]
            rem //= dims[a]
        for w in range(nw):
            j = 0
            for a in range(nP):
                ja = ka[a] - off[w, a]
                if wrap[a]:
                    ja %= dims[a]
                elif ja < 0 or ja >= dims[a]:
                    j = -1
                    break
                j = j * dims[a] + ja
            pred[k, w] = j


@njit(cache=True)
def _edge(q, i, j, k, b, inv_v, max_step, angular, t_min, t_max, d):
    """Edge time (15) of (j, i − 1) → (k, i) on branch b with the process bounds, −1 if the edge
    is out of max_step or t_max; writes Δq (J,) rad into d."""
    t = t_min
    for c in range(q.shape[3]):
        x = q[i, k, b, c] - q[i - 1, j, b, c]
        if angular[c] and (x > PI or x <= -PI):
            x -= TWO_PI * math.ceil((x - PI) / TWO_PI)
        a = abs(x)
        if not a <= max_step[c]:
            return -1.0
        a *= inv_v[c]
        if a > t:
            t = a
        d[c] = x
    if t > t_max:
        return -1.0
    return t


@njit(cache=True)
def _accel_ok(d2, t2, v1, t1, acc):
    """Acceleration test (17): Δq2 (J,) over t2 after the velocity v1 = Δq1 / t1 (J,)."""
    s = 2.0 / (t1 + t2)
    for c in range(d2.shape[0]):
        if not abs(s * (d2[c] / t2 - v1[c])) <= acc[c]:
            return False
    return True


@njit(cache=True)
def _node_dp(q, ok, t_min, t_max, inv_v, max_step, acc, angular, dims, wrap, off, noff, win, test_from):
    """Node DP (19), acceleration test from layer test_from on against the stored predecessor.

    Returns P (n, M, B) int32 best predecessor (−1 in layer 0 or unreached), the costs (M, B) s
    of the last layer reached (inf: unreached) and the dead layer (−1 if none).
    """
    n, M, B, J = q.shape
    P = np.full((n, M, B), -1, np.int32)
    D = np.full((2, M, B), np.inf)
    T = np.zeros((2, M, B))
    V = np.zeros((2, M, B, J))
    pred = np.empty((M, off.shape[1]), np.int64)
    best = np.empty(B)
    bestj = np.empty(B, np.int64)
    bestt = np.empty(B)
    bestd = np.empty((B, J))
    d = np.empty(J)
    reached = False
    for k in range(M):
        for b in range(B):
            if ok[0, k, b]:
                D[0, k, b] = 0.0
                reached = True
    if not reached:
        return P, D[0], 0
    last = -1
    for i in range(1, n):
        u = win[i]
        nw = noff[u]
        if u != last:
            fill_pred(off[u], nw, dims, wrap, pred)
            last = u
        Dp, Dc = D[(i - 1) % 2], D[i % 2]
        Tp, Tc = T[(i - 1) % 2], T[i % 2]
        Vp, Vc = V[(i - 1) % 2], V[i % 2]
        tmin, tmax = t_min[i], t_max[i]
        test = i >= test_from
        reached = False
        for k in range(M):
            for b in range(B):
                best[b] = np.inf
                bestj[b] = M
            for w in range(nw):
                j = pred[k, w]
                if j < 0:
                    continue
                for b in range(B):
                    dj = Dp[j, b]
                    if not ok[i, k, b] or dj == np.inf:
                        continue
                    lb = dj + tmin
                    if lb > best[b] or (lb == best[b] and j > bestj[b]):
                        continue
                    t = _edge(q, i, j, k, b, inv_v, max_step, angular, tmin, tmax, d)
                    if t < 0.0:
                        continue
                    r = dj + t
                    if r > best[b] or (r == best[b] and j > bestj[b]):
                        continue
                    if test and not _accel_ok(d, t, Vp[j, b], Tp[j, b], acc):
                        continue
                    best[b] = r
                    bestj[b] = j
                    bestt[b] = t
                    bestd[b] = d
            for b in range(B):
                Dc[k, b] = best[b]
                if best[b] < np.inf:
                    reached = True
                    P[i, k, b] = bestj[b]
                    Tc[k, b] = bestt[b]
                    for c in range(J):
                        Vc[k, b, c] = bestd[b, c] / bestt[b]
        if not reached:
            return P, Dp, i
    return P, D[(n - 1) % 2], -1


@njit(cache=True)
def _pair_dp(q, ok, t_min, t_max, inv_v, max_step, acc, angular, dims, wrap, off, noff, win):
    """Pair DP: state (k, b, w) of layer i = edge (pred_i(k, w), i − 1) → (k, i), n ≥ 2.

    Returns ptr (n, M, B, W) int32, the window offset of the state's predecessor pair (−1 in
    layer 1 or unreached), the state costs (M, B, W) s of the last layer reached (all inf when
    the dead layer is 0 or 1) and the dead layer (−1 if none).
    """
    n, M, B, J = q.shape
    W = off.shape[1]
    ptr = np.full((n, M, B, W), -1, np.int32)
    E = np.full((2, M, B, W), np.inf)
    T = np.zeros((2, M, B, W))
    V = np.zeros((2, M, B, W, J))
    order = np.empty((M, B, W), np.int64)
    nfin = np.zeros((M, B), np.int64)
    pred = np.empty((M, W), np.int64)
    d = np.empty(J)
    if not ok[0].any():
        return ptr, E[0], 0
    last = -1
    for i in range(1, n):
        u = win[i]
        nw = noff[u]
        if u != last:
            fill_pred(off[u], nw, dims, wrap, pred)
            last = u
        Ep, Ec = E[(i - 1) % 2], E[i % 2]
        Tp, Tc = T[(i - 1) % 2], T[i % 2]
        Vp, Vc = V[(i - 1) % 2], V[i % 2]
        Ec[:] = np.inf
        if i >= 2:
            nwp = noff[win[i - 1]]
            for j in range(M):
                for b in range(B):
                    o = np.argsort(Ep[j, b, :nwp], kind="mergesort")
                    cnt = 0
                    while cnt < nwp and Ep[j, b, o[cnt]] < np.inf:
                        order[j, b, cnt] = o[cnt]
                        cnt += 1
                    nfin[j, b] = cnt
        tmin, tmax = t_min[i], t_max[i]
        reached = False
        for k in range(M):
            for w in range(nw):
                j = pred[k, w]
                if j < 0:
                    continue
                for b in range(B):
                    if not ok[i, k, b] or (i == 1 and not ok[0, j, b]) or (i >= 2 and nfin[j, b] == 0):
                        continue
                    t = _edge(q, i, j, k, b, inv_v, max_step, angular, tmin, tmax, d)
                    if t < 0.0:
                        continue
                    if i == 1:
                        Ec[k, b, w] = t
                    else:
                        found = -1
                        for s in range(nfin[j, b]):
                            h = order[j, b, s]
                            if _accel_ok(d, t, Vp[j, b, h], Tp[j, b, h], acc):
                                found = h
                                break
                        if found < 0:
                            continue
                        Ec[k, b, w] = Ep[j, b, found] + t
                        ptr[i, k, b, w] = found
                    reached = True
                    Tc[k, b, w] = t
                    for c in range(J):
                        Vc[k, b, w, c] = d[c] / t
        if not reached:
            return ptr, Ep, i
    return ptr, E[(n - 1) % 2], -1


def pred_table(graph: LayeredGraph, off: np.ndarray, nw: int) -> np.ndarray:
    """(M, nw) int64: predecessor lattice index of node k through offset w, −1 off the lattice."""
    pred = np.empty((graph.q.shape[1], nw), np.int64)
    fill_pred(off, nw, np.array(graph.dims, np.int64), graph.wrap, pred)
    return pred


def path_times(graph: LayeredGraph, limits: MotionLimits, node: np.ndarray, branch: int) -> np.ndarray:
    """Edge times (n − 1,) s of a node sequence (15), with t_min (no feasibility check)."""
    qp = graph.q[np.arange(len(node)), node, branch]
    d = np.diff(qp, axis=0)
    d[:, limits.angular] = wrap_angle(d[:, limits.angular])
    t = np.max(np.abs(d) * (1.0 / limits.velocity), axis=1, initial=0.0)
    return np.maximum(t, graph.t_min[1:])


def binding_counts(graph: LayeredGraph, limits: MotionLimits, layer: int, reached) -> dict[str, int]:
    """Rejection counts at the dead layer (see PlanResult.binding); reached (M, B) bool: the nodes
    of layer − 1 that a path reaches (None for layer 0)."""
    n, M, B, J = graph.shape
    counts = dict.fromkeys(BINDING_REASONS, 0)
    if layer == 0:
        counts["inadmissible"] = M * B
        return counts
    ok = graph.ok[layer]
    nreach = reached.sum(axis=0)
    counts["inadmissible"] = int((nreach * (M - ok.sum(axis=0))).sum())
    off, noff, win = window_offsets(graph)
    u = win[layer]
    pred = pred_table(graph, off[u], int(noff[u]))
    k, w = np.nonzero(pred >= 0)  # the in-window pairs j → k
    j = pred[k, w]
    p, bb = np.nonzero(ok[k])  # … times the branches where k is ok
    live = reached[j[p], bb]
    kk, jj, bb = k[p][live], j[p][live], bb[live]
    counts["window"] = int((nreach * ok.sum(axis=0)).sum()) - len(kk)
    d = graph.q[layer, kk, bb] - graph.q[layer - 1, jj, bb]
    d[:, limits.angular] = wrap_angle(d[:, limits.angular])
    step = ~(np.abs(d) <= limits.max_step).all(axis=1)
    t = np.maximum(np.max(np.abs(d) * (1.0 / limits.velocity), axis=1, initial=0.0), graph.t_min[layer])
    slow = ~step & (t > graph.t_max[layer])
    counts["step"] = int(step.sum())
    counts["time"] = int(slow.sum())
    counts["acceleration"] = len(kk) - counts["step"] - counts["time"]
    return counts


def plan(graph: LayeredGraph, limits: MotionLimits, algorithm: Algorithm | str) -> PlanResult:
    """Time-optimal node sequence of one course (one branch throughout) under ``algorithm``.

    Infeasibility is a result (feasible False, dead_layer, binding), not an exception; a ValueError
    only for mismatched inputs.
    """
    algorithm = Algorithm(algorithm)
    n, M, B, J = graph.shape
    if limits.velocity.shape != (J,):
        raise ValueError(f"plan: limits are for {limits.velocity.shape[0]} joints, the graph has {J}")
    off, noff, win = window_offsets(graph)
    args = (graph.q, graph.ok, graph.t_min, graph.t_max, 1.0 / limits.velocity, limits.max_step,
            limits.acceleration, limits.angular, np.array(graph.dims, np.int64), graph.wrap, off, noff, win)
    if algorithm is Algorithm.EXACT and n >= 2:
        ptr, cost, dead = _pair_dp(*args)
        reached = graph.ok[0] if dead == 1 else (cost < np.inf).any(axis=2)
    else:
        P, cost, dead = _node_dp(*args, 2 if algorithm is Algorithm.PAPER else n)
        reached = cost < np.inf
    if dead >= 0:
        return PlanResult(False, np.zeros(0, np.int64), -1, np.zeros(0), math.inf, dead,
                          binding_counts(graph, limits, dead, reached))
    node = np.empty(n, np.int64)
    if cost.ndim == 2:
        b, node[-1] = np.unravel_index(np.argmin(cost.T), (B, M))
        for i in range(n - 1, 0, -1):
            node[i - 1] = P[i, node[i], b]
    else:
        b, node[-1], w = np.unravel_index(np.argmin(cost.transpose(1, 0, 2)), (B, M, cost.shape[2]))
        tables = {}
        for i in range(n - 1, 0, -1):
            u = win[i]
            if u not in tables:
                tables[u] = pred_table(graph, off[u], int(noff[u]))
            node[i - 1] = tables[u][node[i], w]
            w = ptr[i, node[i], b, w]
    total = float(cost.min())
    return PlanResult(True, node, int(b), path_times(graph, limits, node, int(b)), total)
