"""Dynamic-programming kernels over a layered graph (seed 000 §4.2.1, eqs. (15)–(19), Algorithm 2).

D(k, i) = min_j D(j, i − 1) + Δt(j → k)  (19), edge time (15) with the process bounds, over the
window offsets of each layer; free start node in layer 0, free end node in layer n − 1, one branch
per course. Each node's cost c(k, i) (``LayeredGraph.node_cost``, s) is added after the min,
D(k, i) = (min_j D(j, i − 1) + Δt) + c(k, i), D(k, 0) = c(k, 0), in every kernel in that order, so
the kernels still agree bit for bit; c does not change which predecessor a node takes, only
which paths win downstream. Three variants (``Algorithm``):

- ``velocity``: no acceleration test. Memory: the predecessors, n·M·B int32.
- ``paper``: Algorithm 2 as the seed gives it — from layer 2 on (the text's third column) a
  candidate j → k must pass the acceleration test (17) on (P(j, i − 1), j, k), P being the
  STORED best predecessor of j and Δt into j its stored edge time (greedy: a predecessor that
  loses at j is never reconsidered, so a feasible or cheaper path can be missed).
- ``exact``: test (17) on every consecutive triple. The DP state is the pair (j, k) of
  consecutive nodes, windowed like the edges; a state takes the cheapest predecessor pair (h, j)
  that passes (17) — tested first, and only if it fails are the others scanned. Dense kernel:
  memory ∝ n·M·W·B, time ∝ n·M·W·B·J, up to ·W where the cheapest pair fails, W = window size;
  the sparse kernel holds only the existing pairs (memory ∝ their number).

Acceleration test (17), for every joint c, edge times t1 (into the middle node) and t2 (out):
|2 / (t1 + t2) · (Δq2_c / t2 − Δq1_c / t1)| ≤ acceleration_c.

Ties: among equal-cost predecessors the smallest lattice move wins — window order: Σ_a |d_a|,
then axis by axis |d_a|, then d_a (negative first), d_a = k_a − j_a the offset of least |d_a|
inside the window (on a wrapping axis); the final node is the lowest branch, then the lowest
lattice index (for ``exact`` then the first predecessor in window order).

Kernels: serial numba (cache=True), chosen by ``SPARSE_BELOW``. Dense kernels (``paper``, and
``exact`` on graphs with half of their nodes admissible or more): per
layer, the previous layer is copied into arrays padded by the largest window offset (wrapped
copies on a wrapping axis, unreachable cost elsewhere) so that every window offset reads a
contiguous row and the joint loops vectorise. Sparse kernels (``velocity`` always; ``exact`` on
real cells: 10–25 % admissible) visit admissible nodes and reached predecessors only; the sparse velocity kernel takes the
positioner's share of the edge times from a table per window and, where the positioner values
lie on the lattice (checked as nodes are visited, else every joint is computed), bounds the scan
of a node by it and skips the groups of predecessors that this lower bound rules out; the sparse
exact kernel also drops, before any test (17), the edges that no pair into their first node can
pass (a per-node hull of the velocities, ``_velocity_hull``). Both kinds give the same results,
ties included. Edge times multiply by 1/velocity and wrap angles as ``wrap_diff`` does, so
``path_times`` repeats them bit for bit (the sparse velocity kernel returns the path's times
itself, computed the same way). Python glue is kept small: each window's offset list is cached
(``_window``), and window predecessor tables are built offset by offset.
"""

import functools
import itertools
import math

import numpy as np
from numba import njit

from fpcell.plan.layered import BINDING_REASONS, Algorithm, LayeredGraph, MotionLimits, PlanResult

PI = math.pi
TWO_PI = 2.0 * math.pi
INV_TWO_PI = 1.0 / TWO_PI


def wrap_diff(d: np.ndarray) -> np.ndarray:
    """Angle differences wrapped to (−π, π] (to one rounding step at the ends), as the kernels do."""
    return d - TWO_PI * np.ceil((d - PI) * INV_TWO_PI)


def _axis_offsets(lo: int, hi: int, m: int, wraps: bool) -> list[int]:
    """Distinct lattice offsets of one axis inside [lo, hi] in window order (|d|, then d); on a
    wrapping axis one per residue modulo m, the one of least |d|."""
    if not wraps:
        return sorted(range(max(lo, 1 - m), min(hi, m - 1) + 1), key=lambda x: (abs(x), x))
    ranges = (range(lo, min(hi, lo + m - 1) + 1), range(max(lo, hi - m + 1), hi + 1),
              range(max(lo, -m), min(hi, m) + 1))
    seen, out = set(), []
    for d in sorted(set(itertools.chain(*ranges)), key=lambda x: (abs(x), x)):
        if d % m not in seen:
            seen.add(d % m)
            out.append(d)
    return out


def _lattice(graph: LayeredGraph) -> tuple[np.ndarray, np.ndarray]:
    """The lattice as two axes (a 1-axis lattice is (1, m1)): dims (2,) int64, wrap (2,) bool."""
    if len(graph.dims) == 1:
        return np.array([1, graph.dims[0]], np.int64), np.array([False, graph.wrap[0]])
    return np.array(graph.dims, np.int64), graph.wrap.copy()


@functools.lru_cache(maxsize=1024)
def _window(key: tuple[int, int, int, int], dims: tuple[int, int], wraps: tuple[bool, bool]) -> np.ndarray:
    """(W, 2) int64, read-only: the offsets of the window key = (lo1, lo2, hi1, hi2) over the
    two-axis lattice in window order."""
    axes = [_axis_offsets(key[a], key[2 + a], dims[a], wraps[a]) for a in range(2)]
    rank = {a: {d: r for r, d in enumerate(axes[a])} for a in range(2)}
    out = np.array(sorted(itertools.product(*axes), key=lambda o: (abs(o[0]) + abs(o[1]), rank[0][o[0]], rank[1][o[1]])),
                   dtype=np.int64).reshape(-1, 2)
    out.flags.writeable = False
    return out


def window_offsets(graph: LayeredGraph) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The distinct windows of the graph as offset lists over the two-axis lattice (``_lattice``).

    Returns off (U, W, 2) int64 offsets (k1 − j1, k2 − j2) of window u in window order (rows
    ≥ noff[u] unused), noff (U,) int64 and win (n,) int64, the window of the edges into layer i
    (win[0] unused).
    """
    n, nP = graph.q.shape[0], len(graph.dims)
    dims, wraps = _lattice(graph)
    keys = np.zeros((n - 1, 4), np.int64)  # (lo1, lo2, hi1, hi2) of the layers 1 … n − 1
    keys[:, 2 - nP:2], keys[:, 4 - nP:] = graph.window_lo[1:], graph.window_hi[1:]
    win = np.zeros(n, np.int64)
    if (keys == keys[:1]).all():  # one window for the whole course (also n = 1: no window)
        uniq = keys[:1]
    else:
        uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
        win[1:] = np.ravel(inverse)
    lattice = (int(dims[0]), int(dims[1])), (bool(wraps[0]), bool(wraps[1]))
    lists = [_window(tuple(int(x) for x in key), *lattice) for key in uniq]
    W = max([len(x) for x in lists] + [1])
    off = np.zeros((max(len(lists), 1), W, 2), dtype=np.int64)
    for u, x in enumerate(lists):
        off[u, :len(x)] = x
    noff = np.array([len(x) for x in lists] or [0], dtype=np.int64)
    return off, noff, win


@njit(cache=True)
def _transpose(q, i, out):
    """Layer i of q (n, M, B, J) as out (B, J, M)."""
    for b in range(q.shape[2]):
        for c in range(q.shape[3]):
            for k in range(q.shape[1]):
                out[b, c, k] = q[i, k, b, c]


@njit(cache=True)
def _pad(src, dims, wrap, p1, p2, fill, out):
    """Lattice values src (K, M) padded by p1, p2 lattice steps into out (K, m1 + 2·p1, m2 + 2·p2):
    wrapped copies along a wrapping axis, fill off the lattice."""
    m1, m2 = dims[0], dims[1]
    for x1 in range(m1 + 2 * p1):
        j1 = x1 - p1
        if wrap[0]:
            j1 %= m1
        for kk in range(src.shape[0]):
            dst = out[kk, x1]
            if not 0 <= j1 < m1:
                dst[:] = fill
                continue
            row = src[kk, j1 * m2:(j1 + 1) * m2]
            dst[p2:p2 + m2] = row
            for x2 in range(p2):
                dst[x2] = row[(x2 - p2) % m2] if wrap[1] else fill
                dst[p2 + m2 + x2] = row[x2 % m2] if wrap[1] else fill


@njit(cache=True)
def _row_times(Qc, b, base, m2, Pq, x1, s, t_min, inv_v, max_step, angular, out):
    """Edge times (15) with t_min into the nodes base … base + m2 − 1 of the layer Qc (B, J, M)
    from the predecessors Pq[b, :, x1, s … s + m2 − 1] of the padded layer Pq (B, J, ·, ·):
    out (m2,) s, inf where a joint step exceeds max_step."""
    for c in range(Qc.shape[1]):
        iv, ms, first = inv_v[c], max_step[c], c == 0
        qc = Qc[b, c, base:base + m2]
        qv = Pq[b, c, x1, s:s + m2]
        if angular[c]:
            for k2 in range(m2):
                x = qc[k2] - qv[k2]
                a = abs(x - TWO_PI * math.ceil((x - PI) * INV_TWO_PI))
                t = a * iv
                o = t_min if first else out[k2]
                o = t if t > o else o
                out[k2] = o if a <= ms else np.inf
        else:
            for k2 in range(m2):
                a = abs(qc[k2] - qv[k2])
                t = a * iv
                o = t_min if first else out[k2]
                o = t if t > o else o
                out[k2] = o if a <= ms else np.inf


@njit(cache=True)
def _on_axis(j, m, wraps):
    """Axis index j on an axis of m samples, wrapped if it ``wraps``; −1 off a non-wrapping one."""
    if 0 <= j < m:
        return j
    return j % m if wraps else -1


@njit(cache=True)
def _pred(k1, k2, d1, d2, dims, wrap):
    """Predecessor lattice index of node (k1, k2) through offset (d1, d2), wrapped on the axes
    that wrap; −1 where it leaves the lattice on an axis that does not."""
    j1, j2 = _on_axis(k1 - d1, dims[0], wrap[0]), _on_axis(k2 - d2, dims[1], wrap[1])
    return -1 if j1 < 0 or j2 < 0 else j1 * dims[1] + j2


@njit(cache=True)
def _velocity(q, i, j, k, b, inv_v, angular, t_min, v):
    """Time (15) with t_min of edge (j, i − 1) → (k, i), returned, and its joint velocities
    Δq / Δt (J,) rad/s into v."""
    t = t_min
    for c in range(q.shape[3]):
        x = q[i, k, b, c] - q[i - 1, j, b, c]
        if angular[c]:
            x -= TWO_PI * math.ceil((x - PI) * INV_TWO_PI)
        v[c] = x
        a = abs(x) * inv_v[c]
        t = a if a > t else t
    for c in range(q.shape[3]):
        v[c] /= t
    return t


@njit(cache=True)
def _accel_ok(v2, t2, v1, t1, acc):
    """Acceleration test (17) of the joint velocities v1 (J,) over t1 then v2 over t2."""
    s = 2.0 / (t1 + t2)
    for c in range(v2.shape[0]):
        if not abs(s * (v2[c] - v1[c])) <= acc[c]:
            return False
    return True


@njit(cache=True)
def _pads(off, noff):
    """Largest |offset| per axis over all windows."""
    p1, p2 = 0, 0
    for u in range(off.shape[0]):
        for w in range(noff[u]):
            p1 = max(p1, abs(off[u, w, 0]))
            p2 = max(p2, abs(off[u, w, 1]))
    return p1, p2


@njit(cache=True)
def _start(ok, node_cost, D0):
    """Cost node_cost[0, k, b] (the node cost) at every admissible node of layer 0 (D0 (B, M), inf
    elsewhere); False if there is none."""
    reached = False
    for k in range(ok.shape[1]):
        for b in range(ok.shape[2]):
            if ok[0, k, b]:
                D0[b, k] = node_cost[0, k, b]
                reached = True
    return reached


@njit(cache=True)
def _live(ok_row, d_row):
    """True when a branch of a layer has an admissible node and its previous layer a reached one."""
    any_ok = False
    for x in ok_row:
        if x:
            any_ok = True
            break
    if not any_ok:
        return False
    for d in d_row:
        if d < np.inf:
            return True
    return False


@njit(cache=True)
def _node_dp(q, ok, node_cost, t_min, t_max, inv_v, max_step, acc, angular, dims, wrap, off, noff, win, test_from):
    """Node DP (19); from layer test_from on, test (17) against the stored predecessor.

    Returns P (n, M, B) int32 best predecessor (−1 in layer 0 or unreached), the costs (B, M) s
    of the last layer reached (inf: unreached) and the dead layer (−1 if none).
    """
    n, M, B, J = q.shape
    m1, m2 = dims[0], dims[1]
    W = off.shape[1]
    p1, p2 = _pads(off, noff)
    P = np.full((n, M, B), -1, np.int32)
    D = np.full((2, B, M), np.inf)
    T = np.zeros((2, B, M))
    V = np.zeros((2, B, M, J))
    Q = np.empty((2, B, J, M))  # the layers i − 1 and i as (B, J, M)
    _transpose(q, 0, Q[0])
    Pq = np.empty((B, J, m1 + 2 * p1, m2 + 2 * p2))
    Pd = np.empty((B, m1 + 2 * p1, m2 + 2 * p2))
    keep_all = test_from < n  # keep every candidate cost for the acceleration test
    R = np.empty((B, W, M)) if keep_all else np.empty((0, 0, 0))
    best = np.empty((B, M))
    bw = np.empty((B, M), np.int64)
    row = np.empty(m2)
    v = np.empty(J)
    if not _start(ok, node_cost, D[0]):
        return P, D[0], 0
    for i in range(1, n):
        Dp, Dc = D[(i - 1) % 2], D[i % 2]
        Tp, Tc = T[(i - 1) % 2], T[i % 2]
        Vp, Vc = V[(i - 1) % 2], V[i % 2]
        u = win[i]
        nw = noff[u]
        test = i >= test_from
        Qp, Qc = Q[(i - 1) % 2], Q[i % 2]
        _transpose(q, i, Qc)
        _pad(Qp.reshape(B * J, M), dims, wrap, p1, p2, 0.0, Pq.reshape(B * J, Pq.shape[2], Pq.shape[3]))
        _pad(Dp, dims, wrap, p1, p2, np.inf, Pd)
        best[:] = np.inf
        bw[:] = -1
        for b in range(B):
            if not _live(ok[i, :, b], Dp[b]):
                continue  # no admissible node here or none reached before: nothing to relax
            for w in range(nw):
                d1, d2 = off[u, w, 0], off[u, w, 1]
                for k1 in range(m1):
                    base, x1, s = k1 * m2, k1 - d1 + p1, p2 - d2
                    _row_times(Qc, b, base, m2, Pq, x1, s, t_min[i], inv_v, max_step, angular, row)
                    pd, tmax = Pd[b, x1, s:s + m2], t_max[i]
                    bb, bi = best[b, base:base + m2], bw[b, base:base + m2]
                    for k2 in range(m2):
                        t = row[k2]
                        r = t + pd[k2] if t <= tmax else np.inf
                        row[k2] = r
                        if r < bb[k2]:
                            bb[k2] = r
                            bi[k2] = w
                    if keep_all:
                        R[b, w, base:base + m2] = row
        reached = False
        for b in range(B):
            for k1 in range(m1):
                for k2 in range(m2):
                    k = k1 * m2 + k2
                    Dc[b, k] = np.inf
                    w = bw[b, k]
                    if not ok[i, k, b] or w < 0:
                        continue
                    j = _pred(k1, k2, off[u, w, 0], off[u, w, 1], dims, wrap)
                    r = best[b, k]
                    if keep_all:
                        t = _velocity(q, i, j, k, b, inv_v, angular, t_min[i], v)
                        if test and not _accel_ok(v, t, Vp[b, j], Tp[b, j], acc):
                            # the best candidate fails (17): the cheapest that passes, the first in
                            # window order among equals (a test only where a candidate improves)
                            w, r = -1, np.inf
                            for x in range(nw):
                                if R[b, x, k] < r and x != bw[b, k]:
                                    j = _pred(k1, k2, off[u, x, 0], off[u, x, 1], dims, wrap)
                                    t = _velocity(q, i, j, k, b, inv_v, angular, t_min[i], v)
                                    if _accel_ok(v, t, Vp[b, j], Tp[b, j], acc):
                                        w, r = x, R[b, x, k]
                            if w < 0:
                                continue
                            j = _pred(k1, k2, off[u, w, 0], off[u, w, 1], dims, wrap)
                            t = _velocity(q, i, j, k, b, inv_v, angular, t_min[i], v)
                        Tc[b, k] = t
                        Vc[b, k] = v
                    Dc[b, k] = r + node_cost[i, k, b]
                    P[i, k, b] = j
                    reached = True
        if not reached:
            return P, Dp, i
    return P, D[(n - 1) % 2], -1


@njit(cache=True)
def _window_preds(off, nw, dims, wrap, pj, npj):
    """Predecessors of every lattice node k through the nw offsets off (W, 2) of a window, in
    window order, off-lattice ones left out: pj[k, :npj[k]] (M, ≥ W) uint32, 0 after them;
    npj (M,) int64. (Offset by offset, as ``_pred`` but with the first axis hoisted.)"""
    m1, m2 = dims[0], dims[1]
    pj[:] = 0
    npj[:] = 0
    for w in range(nw):
        d1, d2 = off[w, 0], off[w, 1]
        for k1 in range(m1):
            j1 = _on_axis(k1 - d1, m1, wrap[0])
            if j1 < 0:
                continue
            for k2 in range(m2):
                j2 = _on_axis(k2 - d2, m2, wrap[1])
                if j2 < 0:
                    continue
                k = k1 * m2 + k2
                pj[k, npj[k]] = j1 * m2 + j2
                npj[k] += 1


@njit(cache=True)
def _lattice_values(q, ok, L):
    """(M, L) the last L joints of each lattice node at its first admissible (layer, branch) —
    the positioner values if they lie on the lattice; NaN where never admissible."""
    n, M, B, J = q.shape
    lat = np.full((M, L), np.nan)
    some = np.zeros(M * B, np.uint8)  # admissible in some layer (a pass that vectorises)
    for i in range(n):
        row = ok[i].reshape(M * B)
        for x in range(M * B):
            some[x] |= row[x]
    todo = np.empty(M, np.int64)  # the nodes not found yet: todo[:left]
    left = 0
    for k in range(M):
        if some[k * B:(k + 1) * B].any():
            todo[left] = k
            left += 1
    for i in range(n):  # layer by layer (the memory order of ok)
        kept = 0
        for x in range(left):
            k = todo[x]
            for b in range(B):
                if ok[i, k, b]:
                    for c in range(L):
                        lat[k, c] = q[i, k, b, J - L + c]
                    break
            else:
                todo[kept] = k
                kept += 1
        left = kept
        if left == 0:
            break
    return lat


@njit(cache=True)
def _lattice_times(lat, c0, inv_v, max_step, angular, pj, npj, T, S):
    """Times (M, ≥ W) s of the joints c0 … c0 + L − 1 over the edges pj[k, w] → k between nodes
    that hold the lattice values lat (M, L), computed as the kernels do (inf past max_step or for
    a NaN value — a node never admissible; inf from npj[k] on): T[k, w] that edge's, S[k, w] the
    least over pj[k, w:npj[k]]."""
    for k in range(npj.shape[0]):
        T[k, npj[k]:] = np.inf
        S[k, npj[k]:] = np.inf
        s = np.inf
        for w in range(npj[k] - 1, -1, -1):
            j = pj[k, w]
            t = 0.0
            for c in range(lat.shape[1]):
                x = lat[k, c] - lat[j, c]
                if angular[c0 + c]:
                    x -= TWO_PI * np.ceil((x - PI) * INV_TWO_PI)
                a = abs(x)
                if not a <= max_step[c0 + c]:
                    t = np.inf
                    break
                a *= inv_v[c0 + c]
                t = a if a > t else t
            T[k, w] = t
            s = t if t < s else s
            S[k, w] = s


@njit(cache=True)
def _on_lattice(q, i, k, b, lat):
    """True when node (k, i) of branch b holds the lattice values lat[k] in its last joints."""
    c0 = q.shape[3] - lat.shape[1]
    for c in range(lat.shape[1]):
        if not q[i, k, b, c0 + c] == lat[k, c]:
            return False
    return True


SCAN = 4  # predecessors whose lattice bounds the sparse velocity kernel checks together


@njit(cache=True)
def _sparse_velocity_dp(q, ok, node_cost, t_min, t_max, inv_v, max_step, angular, dims, wrap, off, noff, win, lat):
    """The velocity DP of ``_node_dp`` (same costs, same ties: the first window offset wins)
    visiting only admissible nodes and reached predecessors — faster on graphs where most nodes
    are inadmissible (real cells: 10–20 % admissible). Predecessors come from a table per window
    (``_window_preds``). Where node k and every reached node of layer i − 1 hold the lattice
    values lat (M, L) in their last L joints (the positioner; checked as nodes are visited), the
    times of those joints come from a table (``_lattice_times``): k scans its predecessors SCAN
    at a time, skips a group where none has cost + that time (a lower bound) under its best, and
    stops once the min cost of layer i − 1 + max(t_min, least such time of the remaining
    offsets) cannot beat it; elsewhere every joint is computed, positioner first (where far
    offsets lose), and the bound is t_min alone. The robot joints of a candidate stop at the
    first that makes it lose (its time only grows).

    Returns node (n,) int64 and branch of the optimum (ties: lowest branch, then node), its cost
    s (inf if none), the dead layer (−1 if none), reached (M, B) bool, the nodes of layer
    dead − 1 that a path reaches (for dead ≥ 1), and dt (n − 1,) s, the edge times of the path
    as ``path_times`` gives them (zeros if none).
    """
    n, M, B, J = q.shape
    L = lat.shape[1]
    W = -(-off.shape[1] // SCAN) * SCAN  # the tables padded to whole groups (pj 0, times inf)
    P = np.empty((n, M, B), np.int32)  # best predecessor (undefined where unreached)
    D = np.full((2, B, M), np.inf)
    dmin = np.full((2, B), np.inf)  # the least cost of each branch in layers i − 1, i
    pj = np.empty((M, W), np.uint32)  # unsigned: no negative-index wrap on Dp[b, j]
    npj = np.empty(M, np.int64)
    T, S = np.empty((M, W)), np.empty((M, W))
    table = -1  # the window whose predecessors pj (and times T, S) hold
    on = np.ones((2, B), np.bool_)  # every reached node of the layer holds the lattice values
    node = np.zeros(n, np.int64)
    dt = np.zeros(max(n - 1, 0))
    for k in range(M):
        for b in range(B):
            if ok[0, k, b]:
                D[0, b, k] = node_cost[0, k, b]
                dmin[0, b] = min(dmin[0, b], node_cost[0, k, b])
                if not _on_lattice(q, 0, k, b, lat):
                    on[0, b] = False
    if not (dmin[0] < np.inf).any():
        return node, -1, np.inf, 0, ok[0], dt
    for i in range(1, n):
        Dp, Dc = D[(i - 1) % 2], D[i % 2]
        dp, dc = dmin[(i - 1) % 2], dmin[i % 2]
        onp, onc = on[(i - 1) % 2], on[i % 2]
        if win[i] != table:
            table = win[i]
            _window_preds(off[table], noff[table], dims, wrap, pj, npj)
            _lattice_times(lat, J - L, inv_v, max_step, angular, pj, npj, T, S)
        Dc[:] = np.inf
        dc[:] = np.inf
        onc[:] = True
        tmin, tmax = t_min[i], t_max[i]
        for k in range(M):
            for b in range(B):
                if not ok[i, k, b] or dp[b] == np.inf:  # inadmissible, or no path into layer i − 1
                    continue
                kon = _on_lattice(q, i, k, b, lat)
                best, arg = np.inf, -1
                if kon and onp[b]:
                    for w0 in range(0, W, SCAN):
                        if w0 > 0:  # (the first group: best is inf)
                            s = S[k, w0] if S[k, w0] > tmin else tmin
                            if not dp[b] + s < best:
                                break  # no remaining candidate is cheaper
                            hit = False
                            for w in range(w0, w0 + SCAN):
                                t = T[k, w] if T[k, w] > tmin else tmin
                                hit |= t + Dp[b, pj[k, w]] < best
                            if not hit:
                                continue
                        for w in range(w0, w0 + SCAN):
                            j = pj[k, w]
                            t = T[k, w] if T[k, w] > tmin else tmin
                            dj = Dp[b, j]
                            if not t + dj < best:  # cannot improve (also skips unreached j)
                                continue
                            step_ok = True
                            for c in range(J - L):  # the robot joints
                                x = q[i, k, b, c] - q[i - 1, j, b, c]
                                if angular[c]:
                                    x -= TWO_PI * np.ceil((x - PI) * INV_TWO_PI)
                                a = abs(x)
                                step_ok &= a <= max_step[c]
                                a *= inv_v[c]
                                t = a if a > t else t
                                if not t + dj < best:
                                    break
                            if step_ok and t <= tmax and t + dj < best:
                                best, arg = t + dj, j
                else:
                    for w in range(npj[k]):
                        j = pj[k, w]
                        dj = Dp[b, j]
                        if not dj + tmin < best:  # cannot improve (also skips unreached j)
                            continue
                        t = tmin
                        for c in range(J - 1, -1, -1):
                            x = q[i, k, b, c] - q[i - 1, j, b, c]
                            if angular[c]:
                                x -= TWO_PI * np.ceil((x - PI) * INV_TWO_PI)
                            a = abs(x)
                            if not a <= max_step[c]:
                                t = np.inf
                                break
                            a *= inv_v[c]
                            if a > t:
                                t = a
                                if not t + dj < best:
                                    break  # t only grows: this candidate cannot improve
                        if t <= tmax and t + dj < best:
                            best, arg = t + dj, j
                            if best <= dp[b] + tmin:
                                break  # no later candidate is cheaper
                if arg >= 0:
                    Dc[b, k] = best + node_cost[i, k, b]
                    P[i, k, b] = arg
                    dc[b] = Dc[b, k] if Dc[b, k] < dc[b] else dc[b]
                    if not kon:
                        onc[b] = False
        if not (dc < np.inf).any():
            return node, -1, np.inf, i, (Dp < np.inf).T.copy(), dt
    Dl = D[(n - 1) % 2]
    bb, cost = -1, np.inf
    for b in range(B):
        for k in range(M):
            if Dl[b, k] < cost:
                bb, cost, node[n - 1] = b, Dl[b, k], k
    for i in range(n - 1, 0, -1):
        node[i - 1] = P[i, node[i], bb]
        t = t_min[i]  # the edge time as path_times computes it
        for c in range(J):
            x = q[i, node[i], bb, c] - q[i - 1, node[i - 1], bb, c]
            if angular[c]:
                x -= TWO_PI * np.ceil((x - PI) * INV_TWO_PI)
            a = abs(x) * inv_v[c]
            t = a if a > t else t
        dt[i - 1] = t
    return node, bb, cost, -1, ok[0], dt


@njit(cache=True)
def _pair_dp(q, ok, node_cost, t_min, t_max, inv_v, max_step, acc, angular, dims, wrap, off, noff, win):
    """Pair DP: state (b, w, k) of layer i is the edge (pred(k, w), i − 1) → (k, i); n ≥ 2.

    Returns ptr (n, B, W, M) int32, the window offset of the state's predecessor pair (−1 in
    layer 1 or unreached), the state costs (B, W, M) s of the last layer reached (all inf when
    the dead layer is 0 or 1) and the dead layer (−1 if none).
    """
    n, M, B, J = q.shape
    m1, m2 = dims[0], dims[1]
    W = off.shape[1]
    p1, p2 = _pads(off, noff)
    ptr = np.full((n, B, W, M), -1, np.int32)
    E = np.full((2, B, W, M), np.inf)
    T = np.zeros((2, B, W, M))
    V = np.zeros((2, B, W, M, J))
    TT = np.empty((B, W, M))
    Q = np.empty((2, B, J, M))  # the layers i − 1 and i as (B, J, M)
    _transpose(q, 0, Q[0])
    Pq = np.empty((B, J, m1 + 2 * p1, m2 + 2 * p2))
    Pd = np.empty((B, m1 + 2 * p1, m2 + 2 * p2))
    keep = np.empty((B, M))
    hbest = np.empty((B, M), np.int64)
    row = np.empty(m2)
    v = np.empty(J)
    if not ok[0].any():
        return ptr, E[0], 0
    for i in range(1, n):
        Ep, Ec = E[(i - 1) % 2], E[i % 2]
        Tp, Tc = T[(i - 1) % 2], T[i % 2]
        Vp, Vc = V[(i - 1) % 2], V[i % 2]
        u = win[i]
        nw = noff[u]
        if i == 1:
            for b in range(B):
                for j in range(M):
                    keep[b, j] = 0.0 if ok[0, j, b] else np.inf
        else:  # the cheapest pair into each node j, the first in window order among equals
            nwp = noff[win[i - 1]]
            for b in range(B):
                for j in range(M):
                    hbest[b, j], e = -1, np.inf
                    for h in range(nwp):
                        if Ep[b, h, j] < e:
                            hbest[b, j], e = h, Ep[b, h, j]
                    keep[b, j] = 0.0 if e < np.inf else np.inf
        Qp, Qc = Q[(i - 1) % 2], Q[i % 2]
        _transpose(q, i, Qc)
        _pad(Qp.reshape(B * J, M), dims, wrap, p1, p2, 0.0, Pq.reshape(B * J, Pq.shape[2], Pq.shape[3]))
        _pad(keep, dims, wrap, p1, p2, np.inf, Pd)
        for b in range(B):
            for w in range(nw):
                d1, d2 = off[u, w, 0], off[u, w, 1]
                for k1 in range(m1):
                    base, x1, s = k1 * m2, k1 - d1 + p1, p2 - d2
                    _row_times(Qc, b, base, m2, Pq, x1, s, t_min[i], inv_v, max_step, angular, row)
                    pd = Pd[b, x1, s:s + m2]
                    for k2 in range(m2):
                        t = row[k2]
                        TT[b, w, base + k2] = t + pd[k2] if t <= t_max[i] else np.inf
        Ec[:] = np.inf
        reached = False
        for b in range(B):
            for w in range(nw):
                for k1, k2 in np.ndindex(m1, m2):
                    k = k1 * m2 + k2
                    if not ok[i, k, b] or TT[b, w, k] == np.inf:
                        continue
                    j = _pred(k1, k2, off[u, w, 0], off[u, w, 1], dims, wrap)
                    t = _velocity(q, i, j, k, b, inv_v, angular, t_min[i], v)
                    if i == 1:
                        Ec[b, w, k] = (node_cost[0, j, b] + t) + node_cost[1, k, b]
                    else:
                        h = hbest[b, j]
                        if not _accel_ok(v, t, Vp[b, h, j], Tp[b, h, j], acc):
                            # the cheapest pair fails (17): the cheapest that passes, the first in
                            # window order among equals (a test only where a pair improves)
                            h, e = -1, np.inf
                            for x in range(nwp):
                                if Ep[b, x, j] < e and x != hbest[b, j] and \
                                        _accel_ok(v, t, Vp[b, x, j], Tp[b, x, j], acc):
                                    h, e = x, Ep[b, x, j]
                            if h < 0:
                                continue
                        Ec[b, w, k] = (Ep[b, h, j] + t) + node_cost[i, k, b]
                        ptr[i, b, w, k] = h
                    reached = True
                    Tc[b, w, k] = t
                    Vc[b, w, k] = v
        if not reached:
            return ptr, Ep, i
    return ptr, E[(n - 1) % 2], -1


@njit(cache=True)
def _window_ids(off, noff, dims, wrap):
    """(U, 2·m1 − 1, 2·m2 − 1) int64: the window offset w of window u that joins lattice nodes
    j → k with raw index differences (k1 − j1, k2 − j2) (shifted by m − 1), −1 if none."""
    m1, m2 = dims[0], dims[1]
    wid = np.full((off.shape[0], 2 * m1 - 1, 2 * m2 - 1), -1, np.int64)
    for u in range(off.shape[0]):
        for w in range(noff[u]):
            d1, d2 = off[u, w, 0], off[u, w, 1]
            for e1 in range(1 - m1, m1):
                if e1 == d1 or (wrap[0] and (e1 - d1) % m1 == 0):
                    for e2 in range(1 - m2, m2):
                        if e2 == d2 or (wrap[1] and (e2 - d2) % m2 == 0):
                            wid[u, e1 + m1 - 1, e2 + m2 - 1] = w
    return wid


@njit(cache=True)
def _edge(q, i, j, k, b, inv_v, max_step, angular, t_min, t_max, v):
    """``_velocity`` with the edge rules: the time of edge (j, i − 1) → (k, i), inf where a
    joint step exceeds max_step or the time exceeds t_max (v then undefined)."""
    t = t_min
    for c in range(q.shape[3]):
        x = q[i, k, b, c] - q[i - 1, j, b, c]
        if angular[c]:
            x -= TWO_PI * math.ceil((x - PI) * INV_TWO_PI)
        v[c] = x
        if not abs(x) <= max_step[c]:
            return np.inf
        a = abs(x) * inv_v[c]
        t = a if a > t else t
    if not t <= t_max:
        return np.inf
    for c in range(q.shape[3]):
        v[c] /= t
    return t


@njit(cache=True)
def _velocity_hull_of(sV, sT, lo, hi, acc, lo_v, hi_v):
    """Bounds min / max over the states y in [lo, hi) of sV[c, y] ∓ acc_c·sT[y]/2 into lo_v,
    hi_v (J,) (``_velocity_hull`` of one block, joint-major states)."""
    for c in range(sV.shape[0]):
        lo_v[c], hi_v[c] = np.inf, -np.inf
        for y in range(lo, hi):
            h = 0.5 * acc[c] * sT[y]
            lo_v[c] = min(lo_v[c], sV[c, y] - h)
            hi_v[c] = max(hi_v[c], sV[c, y] + h)


@njit(cache=True)
def _velocity_hull(V, T, start, count, acc, lo_v, hi_v):
    """Per node (b, k) and joint c, the bounds min / max over the states into it of
    V_c ∓ acc_c·T/2 into lo_v, hi_v (B, M, J): an edge out of the node with velocities v over t
    can pass (17) after one of them only if lo_v − acc·t/2 ≤ v ≤ hi_v + acc·t/2 (``_may_pass``)."""
    for b in range(start.shape[0]):
        for k in range(start.shape[1]):
            lo_v[b, k] = np.inf
            hi_v[b, k] = -np.inf
            for y in range(start[b, k], start[b, k] + count[b, k]):
                for c in range(V.shape[1]):
                    h = 0.5 * acc[c] * T[y]
                    lo_v[b, k, c] = min(lo_v[b, k, c], V[y, c] - h)
                    hi_v[b, k, c] = max(hi_v[b, k, c], V[y, c] + h)


@njit(cache=True)
def _may_pass(v, t, lo, hi, acc):
    """The necessary condition of ``_velocity_hull`` for (17), with a margin far above rounding
    (the exact test follows)."""
    for c in range(v.shape[0]):
        h = 0.5 * acc[c] * t
        slack = 1e-9 * (abs(v[c]) + abs(lo[c]) + abs(hi[c]) + h)
        if v[c] - (hi[c] + h) > slack or (lo[c] - h) - v[c] > slack:
            return False
    return True


@njit(cache=True)
def _prefilter(qk, Ql, Ll, Hl, nl, inv_v, max_step, angular, t_min, t_max, acc, hull, d, t, drop):
    """Edges from nl nodes of layer i − 1 (joints Ql (J, ·), hull bounds Ll, Hl (J, ·) of
    ``_velocity_hull``) into the node of joints qk (J,): drop[x] = 1 where the edge breaks the
    step or time rule or, if hull, the hull condition (as ``_may_pass``, multiplied by t) —
    in loops that vectorise; d (J, ·), t (·,) scratch."""
    t[:nl] = t_min
    drop[:nl] = 0
    for c in range(qk.shape[0]):
        qc, iv, ms, dc, qlc = qk[c], inv_v[c], max_step[c], d[c], Ql[c]
        if angular[c]:
            for x in range(nl):
                y = qc - qlc[x]
                dc[x] = y - TWO_PI * math.ceil((y - PI) * INV_TWO_PI)
        else:
            for x in range(nl):
                dc[x] = qc - qlc[x]
        for x in range(nl):
            a = abs(dc[x])
            drop[x] |= a > ms
            t[x] = max(t[x], a * iv)
    for x in range(nl):
        drop[x] |= t[x] > t_max
    if hull:
        for c in range(qk.shape[0]):
            ac, dc, lc, hc = 0.5 * acc[c], d[c], Ll[c], Hl[c]
            for x in range(nl):
                tx = t[x]
                h = ac * tx
                slack = 1e-9 * (abs(dc[x]) + tx * (abs(lc[x]) + abs(hc[x]) + h))
                drop[x] |= (dc[x] - tx * (hc[x] + h) > slack) | (tx * (lc[x] - h) - dc[x] > slack)


CHUNK = 16  # states tested (17) together by _first_pass


@njit(cache=True)
def _first_pass(v, t, sV, sT, cL, cH, lo, hi, acc, s2):
    """The first y in [lo, hi) whose state (velocities sV[:, y], time sT[y]) then the edge (v, t)
    pass (17), −1 if none: ``_accel_ok`` on CHUNK states at a time in loops that vectorise,
    skipping a chunk (starting at y0) whose hull cL[y0], cH[y0] (J,) fails ``_may_pass``."""
    J = v.shape[0]
    for y0 in range(lo, hi, CHUNK):
        if not _may_pass(v, t, cL[y0], cH[y0], acc):
            continue
        nc = min(CHUNK, hi - y0)
        for x in range(nc):
            s2[x] = 2.0 / (sT[y0 + x] + t)
        for x in range(nc):
            ok = True
            for c in range(J):
                ok &= abs(s2[x] * (v[c] - sV[c, y0 + x])) <= acc[c]
            if ok:
                return y0 + x
    return -1


@njit(cache=True)
def _sort_block(order, E, W_, lo, hi):
    """Sort order[lo:hi] (state indices) by (E, W_) ascending: by E, then runs of equal E by W_."""
    block = order[lo:hi]
    block[:] = block[np.argsort(E[block])]
    x = lo
    while x < hi:
        y = x + 1
        while y < hi and E[order[y]] == E[order[x]]:
            y += 1
        for z in range(x + 1, y):  # insertion sort of the run [x, y) by W_
            s = order[z]
            r = z - 1
            while r >= x and W_[order[r]] > W_[s]:
                order[r + 1] = order[r]
                r -= 1
            order[r + 1] = s
        x = y


@njit(cache=True)
def _sparse_pair_dp(q, ok, node_cost, t_min, t_max, inv_v, max_step, acc, angular, dims, wrap, off, noff, win, wid):
    """The pair DP of ``_pair_dp`` (same costs, same ties) over the existing states only: the
    edges j → k between reached and admissible nodes. A state's predecessors (h, j) are taken in
    (cost, window order): the cheapest first, and only if it fails (17) are the others sorted
    and scanned until one passes. Into each node k the candidates j come from the window
    offsets or, where fewer, from the reached nodes of layer i − 1 (``_window_ids``). n ≥ 2.

    Returns node (n,) int64 and branch of the optimum (ties: lowest branch, node, window offset
    of the last pair), its cost s (inf if none), the dead layer (−1 if none) and reached (M, B)
    bool, the nodes of layer dead − 1 that a pair reaches (layer 0: its admissible nodes).
    """
    n, M, B, J = q.shape
    m1, m2 = dims[0], dims[1]
    node = np.zeros(n, np.int64)
    if not ok[0].any():
        return node, -1, np.inf, 0, ok[0].copy()
    start = np.zeros((B, M), np.int64)  # states into (b, k) of layer i − 1: [start, start + count)
    count = np.zeros((B, M), np.int64)
    for b in range(B):
        for k in range(M):
            count[b, k] = 1 if ok[0, k, b] else 0
    live = np.empty(M, np.int64)
    lo_v, hi_v = np.empty((B, M, J)), np.empty((B, M, J))
    Ql, Ll, Hl, dl = np.empty((J, M)), np.empty((J, M)), np.empty((J, M)), np.empty((J, M))
    tl, drop = np.empty(M), np.empty(M, np.uint8)
    # per state of layer i − 1 (prefix p) and i (prefix c): cost, edge time, velocities, window
    # offset, sorted order within its block; per state of every layer: predecessor node and state
    pE, pT, pV, pW, porder = np.zeros(0), np.zeros(0), np.zeros((0, J)), np.zeros(0, np.int64), np.zeros(0, np.int64)
    psorted = np.zeros(0, np.bool_)
    # the sorted blocks' states, joint-major, and the hulls of their chunks (_first_pass)
    sT, sV, cL, cH = np.zeros(0), np.zeros((J, 0)), np.zeros((0, J)), np.zeros((0, J))
    flags = np.empty(CHUNK)
    hist_j = np.empty(1024, np.int32)
    hist_p = np.empty(1024, np.int32)
    layer_start = np.zeros(n + 1, np.int64)
    total = 0
    v = np.empty(J)
    for i in range(1, n):
        u = win[i]
        nw = noff[u]
        cap = 0
        for b in range(B):
            nlive = 0
            for j in range(M):
                nlive += count[b, j] > 0
            nok = 0
            for k in range(M):
                nok += ok[i, k, b]
            cap += nok * min(nw, nlive)
        cE, cT, cV = np.empty(cap), np.empty(cap), np.empty((cap, J))
        cW, cJ, cP = np.empty(cap, np.int64), np.empty(cap, np.int32), np.empty(cap, np.int32)
        cstart, ccount = np.zeros((B, M), np.int64), np.zeros((B, M), np.int64)
        s = 0
        for b in range(B):
            nlive = 0
            for j in range(M):
                if count[b, j] > 0:
                    live[nlive] = j
                    nlive += 1
            by_offset = nw <= nlive
            if not by_offset:  # the reached nodes of layer i − 1, joint-major for _prefilter
                for x in range(nlive):
                    for c in range(J):
                        Ql[c, x] = q[i - 1, live[x], b, c]
                        Ll[c, x] = lo_v[b, live[x], c]
                        Hl[c, x] = hi_v[b, live[x], c]
            for k in range(M):
                cstart[b, k] = s
                if not ok[i, k, b]:
                    continue
                k1, k2 = k // m2, k % m2
                if not by_offset:
                    _prefilter(q[i, k, b], Ql, Ll, Hl, nlive, inv_v, max_step, angular, t_min[i], t_max[i],
                               acc, i > 1, dl, tl, drop)
                for x in range(nw if by_offset else nlive):
                    if not by_offset and drop[x]:
                        continue
                    if by_offset:
                        w = x
                        j = _pred(k1, k2, off[u, w, 0], off[u, w, 1], dims, wrap)
                        if j < 0 or count[b, j] == 0:
                            continue
                    else:
                        j = live[x]
                        w = wid[u, k1 - j // m2 + m1 - 1, k2 - j % m2 + m2 - 1]
                        if w < 0:
                            continue
                    t = _edge(q, i, j, k, b, inv_v, max_step, angular, t_min[i], t_max[i], v)
                    if t == np.inf:
                        continue
                    if i == 1:
                        e, h = (node_cost[0, j, b] + t) + node_cost[1, k, b], -1
                    elif not _may_pass(v, t, lo_v[b, j], hi_v[b, j], acc):
                        continue
                    else:  # the cheapest predecessor pair that passes (17)
                        h, e = -1, np.inf
                        lo, hi = start[b, j], start[b, j] + count[b, j]
                        first = porder[lo]
                        if _accel_ok(v, t, pV[first], pT[first], acc):
                            h = first
                        else:
                            if not psorted[lo]:
                                _sort_block(porder, pE, pW, lo, hi)
                                for y in range(lo, hi):
                                    sT[y] = pT[porder[y]]
                                    sV[:, y] = pV[porder[y]]
                                for y in range(lo + 1, hi, CHUNK):
                                    _velocity_hull_of(sV, sT, y, min(y + CHUNK, hi), acc, cL[y], cH[y])
                                psorted[lo] = True
                            y = _first_pass(v, t, sV, sT, cL, cH, lo + 1, hi, acc, flags)
                            if y >= 0:
                                h = porder[y]
                        if h < 0:
                            continue
                        e = (pE[h] + t) + node_cost[i, k, b]
                    cE[s], cT[s], cW[s], cJ[s], cP[s] = e, t, w, j, h
                    cV[s, :] = v
                    s += 1
                ccount[b, k] = s - cstart[b, k]
        if s == 0:
            reached = np.zeros((M, B), np.bool_)
            for b in range(B):
                for j in range(M):
                    reached[j, b] = count[b, j] > 0
            return node, -1, np.inf, i, reached
        while total + s > hist_j.shape[0]:
            hist_j = np.concatenate((hist_j, np.empty(hist_j.shape[0], np.int32)))
            hist_p = np.concatenate((hist_p, np.empty(hist_p.shape[0], np.int32)))
        hist_j[total:total + s] = cJ[:s]
        hist_p[total:total + s] = cP[:s]
        layer_start[i] = total
        total += s
        # the order of each block with its cheapest state (first in window order) at the front
        porder = np.arange(s)
        psorted = np.zeros(s, np.bool_)
        sT, sV, cL, cH = np.empty(s), np.empty((J, s)), np.empty((s, J)), np.empty((s, J))
        for b in range(B):
            for k in range(M):
                lo, hi = cstart[b, k], cstart[b, k] + ccount[b, k]
                if hi - lo > 1:
                    best = lo
                    for y in range(lo + 1, hi):
                        if cE[y] < cE[best] or (cE[y] == cE[best] and cW[y] < cW[best]):
                            best = y
                    porder[lo], porder[best] = best, lo
        pE, pT, pV, pW = cE[:s], cT[:s], cV[:s], cW[:s]
        start, count = cstart, ccount
        _velocity_hull(pV, pT, start, count, acc, lo_v, hi_v)
    best, bb = -1, -1  # the last pair: lowest cost, branch, node, window offset
    for b in range(B):
        for k in range(M):
            for y in range(start[b, k], start[b, k] + count[b, k]):
                if best < 0 or pE[y] < pE[best] or (pE[y] == pE[best] and (b, k, pW[y]) < (bb, node[n - 1], pW[best])):
                    best, bb, node[n - 1] = y, b, k
    cost = pE[best]
    for i in range(n - 1, 0, -1):
        g = layer_start[i] + best
        node[i - 1] = hist_j[g]
        best = hist_p[g]
    return node, bb, cost, -1, ok[0].copy()


@njit(cache=True)
def _backtrack(P, b, node):
    """node (n,): the path of branch b into node[−1] through the predecessors P (n, M, B)."""
    for i in range(P.shape[0] - 1, 0, -1):
        node[i - 1] = P[i, node[i], b]


def pred_table(graph: LayeredGraph, off: np.ndarray, nw: int) -> np.ndarray:
    """(M, nw) int64: predecessor lattice index of node k through offset w of off (W, 2), −1 off
    the lattice."""
    (m1, m2), (w1, w2) = _lattice(graph)
    k1, k2 = np.divmod(np.arange(m1 * m2), m2)
    j1, j2 = k1[:, None] - off[None, :nw, 0], k2[:, None] - off[None, :nw, 1]
    j1, j2 = (j1 % m1 if w1 else j1), (j2 % m2 if w2 else j2)
    inside = (j1 >= 0) & (j1 < m1) & (j2 >= 0) & (j2 < m2)
    return np.where(inside, j1 * m2 + j2, -1)


def edge_times(graph: LayeredGraph, limits: MotionLimits, layer, d: np.ndarray) -> np.ndarray:
    """Edge times (…,) s of steps d (…, J) into layer (15), with t_min."""
    t = np.max(np.abs(d) * (1.0 / limits.velocity), axis=-1, initial=0.0)
    return np.maximum(t, graph.t_min[layer])


def edge_steps(graph: LayeredGraph, limits: MotionLimits, layer, k, j, b) -> np.ndarray:
    """Δq (…, J) rad of edges (j, layer − 1) → (k, layer) on branches b, angular joints wrapped."""
    d = graph.q[layer, k, b] - graph.q[np.asarray(layer) - 1, j, b]
    d[..., limits.angular] = wrap_diff(d[..., limits.angular])
    return d


def path_times(graph: LayeredGraph, limits: MotionLimits, node: np.ndarray, branch: int) -> np.ndarray:
    """Edge times (n − 1,) s of a node sequence (15), with t_min (no feasibility check)."""
    layer = np.arange(1, len(node))
    return edge_times(graph, limits, layer, edge_steps(graph, limits, layer, node[1:], node[:-1], branch))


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
    pred = pred_table(graph, off[win[layer]], int(noff[win[layer]]))
    k, w = np.nonzero(pred >= 0)  # the in-window pairs j → k
    j = pred[k, w]
    p, b = np.nonzero(ok[k])  # … times the branches where k is ok
    live = reached[j[p], b]
    k, j, b = k[p][live], j[p][live], b[live]
    counts["window"] = int((nreach * ok.sum(axis=0)).sum()) - len(k)
    d = edge_steps(graph, limits, layer, k, j, b)
    step = ~(np.abs(d) <= limits.max_step).all(axis=1)
    slow = ~step & (edge_times(graph, limits, layer, d) > graph.t_max[layer])
    counts["step"] = int(step.sum())
    counts["time"] = int(slow.sum())
    counts["acceleration"] = len(k) - counts["step"] - counts["time"]
    return counts


# admissible fraction under which a DP visits admissible nodes only: the velocity DP always (its
# bounded scan is 2–8× faster than the dense kernel even at 80 % admissible), exact below half
SPARSE_BELOW = {Algorithm.VELOCITY: 1.01, Algorithm.EXACT: 0.5}


def plan(graph: LayeredGraph, limits: MotionLimits, algorithm: Algorithm | str) -> PlanResult:
    """Time-optimal node sequence of one course (one branch throughout) under ``algorithm``.

    Infeasibility is a result (feasible False, dead_layer, binding), not an exception; ValueError
    only for mismatched inputs.
    """
    algorithm = Algorithm(algorithm)
    n, M, B, J = graph.shape
    if limits.velocity.shape != (J,):
        raise ValueError(f"plan: limits are for {limits.velocity.shape[0]} joints, the graph has {J}")
    off, noff, win = window_offsets(graph)
    dims, wraps = _lattice(graph)
    args = (graph.q, graph.ok, graph.node_cost, graph.t_min, graph.t_max, 1.0 / limits.velocity, limits.max_step,
            limits.acceleration, limits.angular, dims, wraps, off, noff, win)
    sparse = np.count_nonzero(graph.ok) < SPARSE_BELOW.get(algorithm, 0.0) * graph.ok.size
    if sparse and (algorithm is Algorithm.VELOCITY or (algorithm is Algorithm.EXACT and n >= 2)):
        if algorithm is Algorithm.EXACT:
            node, b, cost, dead, reached = _sparse_pair_dp(*args, _window_ids(off, noff, dims, wraps))
        else:
            lat = _lattice_values(graph.q, graph.ok, min(len(graph.dims), J))
            node, b, cost, dead, reached, dt = _sparse_velocity_dp(*args[:7], *args[8:], lat)
        if dead >= 0:
            return PlanResult(False, np.zeros(0, np.int64), -1, np.zeros(0), math.inf, dead,
                              binding_counts(graph, limits, dead, reached), math.inf)
        if algorithm is Algorithm.EXACT:
            dt = path_times(graph, limits, node, int(b))
        return _feasible(node, int(b), dt, cost)
    if algorithm is Algorithm.EXACT and n >= 2:
        ptr, cost, dead = _pair_dp(*args)
        reached = graph.ok[0] if dead == 1 else (cost < np.inf).any(axis=1).T
    else:
        P, cost, dead = _node_dp(*args, 2 if algorithm is Algorithm.PAPER else n)
        reached = (cost < np.inf).T
    if dead >= 0:
        return PlanResult(False, np.zeros(0, np.int64), -1, np.zeros(0), math.inf, dead,
                          binding_counts(graph, limits, dead, reached), math.inf)
    node = np.empty(n, np.int64)
    if cost.ndim == 2:
        b, node[-1] = np.unravel_index(np.argmin(cost), (B, M))
        _backtrack(P, b, node)
    else:
        b, node[-1], w = np.unravel_index(np.argmin(cost.transpose(0, 2, 1)), (B, M, cost.shape[1]))
        tables = {}
        for i in range(n - 1, 0, -1):
            u = win[i]
            if u not in tables:
                tables[u] = pred_table(graph, off[u], int(noff[u]))
            node[i - 1] = tables[u][node[i], w]
            w = ptr[i, b, w, node[i]]
    return _feasible(node, int(b), path_times(graph, limits, node, int(b)), cost.min())


def _feasible(node: np.ndarray, branch: int, dt: np.ndarray, cost: float) -> PlanResult:
    """The result of a path: its time summed in path order (as the kernels add, so that it is
    their cost bit for bit where every node cost is 0) and the kernel's cost."""
    return PlanResult(True, node, branch, dt, float(sum(dt.tolist())), cost=float(cost))
