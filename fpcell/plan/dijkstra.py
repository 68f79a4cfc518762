"""Classical baseline (seed 000 §4.2, refs. [18–20]): Dijkstra's shortest path on the layered
graph plus a virtual source and sink, velocity limits only (no acceleration test).

Node (i, k, b) is vertex (i·M + k)·B + b; the source (vertex n·M·B) has edges to every ok node of
layer 0, every ok node of layer n − 1 an edge of weight 0 to the sink (n·M·B + 1). An edge into a
node weighs its time plus the node's cost (``LayeredGraph.node_cost``), the source's edges the cost.
The edges and their times are those of ``plan`` (same window, step and time rules); building the
sparse graph (vectorised numpy, one layer at a time) is part of the baseline's cost.
"""

import math

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from fpcell.plan.dp import binding_counts, edge_steps, edge_times, path_times, pred_table, window_offsets
from fpcell.plan.layered import LayeredGraph, MotionLimits, PlanResult


def edge_list(graph: LayeredGraph, limits: MotionLimits) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All edges of the graph with the virtual source and sink: tail, head (E,) int64 vertices and
    weight (E,) s."""
    n, M, B, J = graph.shape
    off, noff, win = window_offsets(graph)
    ids = np.arange(n * M * B, dtype=np.int64).reshape(n, M, B)
    first, last = ids[0][graph.ok[0]], ids[n - 1][graph.ok[n - 1]]
    tails, heads, weights = [np.full(len(first), n * M * B)], [first], [graph.node_cost[0][graph.ok[0]]]
    pairs = {}
    for i in range(1, n):
        u = win[i]
        if u not in pairs:
            pred = pred_table(graph, off[u], int(noff[u]))
            k, w = np.nonzero(pred >= 0)
            pairs[u] = k, pred[k, w]
        k, j = pairs[u]
        p, b = np.nonzero(graph.ok[i][k] & graph.ok[i - 1][j])
        k, j = k[p], j[p]
        d = edge_steps(graph, limits, i, k, j, b)
        t = edge_times(graph, limits, i, d)
        keep = (np.abs(d) <= limits.max_step).all(axis=1) & (t <= graph.t_max[i])
        tails.append(ids[i - 1, j[keep], b[keep]])
        heads.append(ids[i, k[keep], b[keep]])
        weights.append(t[keep] + graph.node_cost[i, k[keep], b[keep]])
    tails.append(last)
    heads.append(np.full(len(last), n * M * B + 1))
    weights.append(np.zeros(len(last)))
    return np.concatenate(tails), np.concatenate(heads), np.concatenate(weights)


def plan_dijkstra(graph: LayeredGraph, limits: MotionLimits) -> PlanResult:
    """Velocity-only optimum by scipy's Dijkstra; the same PlanResult as ``plan(…, "velocity")``
    (the path may differ among equal-time ones)."""
    n, M, B, J = graph.shape
    N = n * M * B
    tail, head, weight = edge_list(graph, limits)
    csgraph = sp.csr_array((weight, (tail, head)), shape=(N + 2, N + 2))
    dist, before = dijkstra(csgraph, directed=True, indices=N, return_predecessors=True)
    if not dist[N + 1] < math.inf:
        reached = dist[:N].reshape(n, M, B) < math.inf
        dead = int(np.argmin(reached.any(axis=(1, 2))))
        counts = binding_counts(graph, limits, dead, reached[dead - 1] if dead else None)
        return PlanResult(False, np.zeros(0, np.int64), -1, np.zeros(0), math.inf, dead, counts, math.inf)
    vertex = np.empty(n, np.int64)
    v = before[N + 1]
    for i in range(n - 1, -1, -1):
        vertex[i] = v
        v = before[v]
    node, branch = (vertex // B) % M, int(vertex[0] % B)
    dt = path_times(graph, limits, node, branch)
    return PlanResult(True, node, branch, dt, float(sum(dt.tolist())), cost=float(dist[N + 1]))
