"""Data model of the planning kernels: a generic layered graph, the motion limits and the result.

Layer i is task point i (n layers); its nodes are the positioner lattice samples k (dims (m1,) or
(m1, m2), M = m1·m2 flattened in C order) times the IK branches b (B). An edge joins node (j, b)
of layer i − 1 to node (k, b) of layer i (the same branch: a branch switch leaves the path) when
both nodes are admissible, the lattice offset k_a − j_a of every positioner axis a lies in the
layer's window [lo[i, a], hi[i, a]] (modulo m_a on a wrapping axis), every joint step
|Δq_j| ≤ max_step_j, and the edge time (seed 000 eq. (15) with the process bound)
Δt = max(max_j |Δq_j| / velocity_j, t_min[i]) is ≤ t_max[i].
"""

import enum
from dataclasses import dataclass, field

import numpy as np


class Algorithm(enum.StrEnum):
    """DP variant: ``velocity`` (no acceleration test), ``paper`` (seed 000 Algorithm 2: the
    acceleration test (17) against the stored best predecessor), ``exact`` (test (17) on every
    consecutive triple: DP over pairs of consecutive nodes)."""

    VELOCITY = "velocity"
    PAPER = "paper"
    EXACT = "exact"


@dataclass(frozen=True)
class LayeredGraph:
    """Nodes and edge rules of one course.

    q: (n, M, B, J) float64 rad — joints of every node (robot, then positioner); any value
        (NaN included) where not ok.
    ok: (n, M, B) bool — admissible nodes.
    dims: lattice dims (m1,) or (m1, m2), m1·m2 = M; nP = len(dims) positioner axes.
    window_lo, window_hi: (n, nP) int — lattice offset window of the edges into layer i (row 0
        unused); an empty window (lo > hi) leaves no edge.
    wrap: (nP,) bool — the axis's lattice is a full turn (offsets taken modulo m_a).
    t_min: (n,) s — minimum edge time into layer i (segment length / max lay-down speed); > 0
        for the acceleration test (a zero-time edge fails every test it takes part in).
    t_max: (n,) s — maximum edge time into layer i (segment length / min lay-down speed, or inf).
    node_cost: (n, M, B) s ≥ 0 — added to the cost of every path through the node (None: 0): the
        DP minimises time + node costs, a secondary cost that decides among (nearly) equal times.
    Arrays are stored as contiguous float64 / bool / int64 (a copy only where needed).
    """

    q: np.ndarray
    ok: np.ndarray
    dims: tuple[int, ...]
    window_lo: np.ndarray
    window_hi: np.ndarray
    wrap: np.ndarray
    t_min: np.ndarray
    t_max: np.ndarray
    node_cost: np.ndarray | None = None

    def __post_init__(self):
        put = object.__setattr__
        put(self, "q", np.ascontiguousarray(self.q, dtype=np.float64))
        put(self, "ok", np.ascontiguousarray(self.ok, dtype=np.bool_))
        put(self, "dims", tuple(int(m) for m in self.dims))
        for name in ("window_lo", "window_hi"):
            put(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.int64))
        put(self, "wrap", np.ascontiguousarray(self.wrap, dtype=np.bool_))
        for name in ("t_min", "t_max"):
            put(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.float64))
        if self.node_cost is None:
            put(self, "node_cost", np.zeros(self.ok.shape))
        put(self, "node_cost", np.ascontiguousarray(self.node_cost, dtype=np.float64))
        if self.q.ndim != 4:
            raise ValueError(f"LayeredGraph: q must be (n, M, B, J), got shape {self.q.shape}")
        n, M, B, _ = self.q.shape
        nP = len(self.dims)
        if nP not in (1, 2) or int(np.prod(self.dims)) != M or min(self.dims) < 1:
            raise ValueError(f"LayeredGraph: dims {self.dims} do not flatten to M = {M}")
        expected = {"ok": (n, M, B), "node_cost": (n, M, B), "window_lo": (n, nP), "window_hi": (n, nP), "wrap": (nP,),
                    "t_min": (n,), "t_max": (n,)}
        for name, shape in expected.items():
            if getattr(self, name).shape != shape:
                raise ValueError(f"LayeredGraph: {name} must have shape {shape}, "
                                 f"got {getattr(self, name).shape}")
        if n < 1:
            raise ValueError("LayeredGraph: needs at least one layer")
        if not (self.node_cost >= 0).all() or not np.isfinite(self.node_cost).all():
            raise ValueError("LayeredGraph: node_cost must be finite and >= 0")

    @property
    def shape(self) -> tuple[int, int, int, int]:
        """(n, M, B, J)."""
        return self.q.shape


@dataclass(frozen=True)
class MotionLimits:
    """Joint limits, one entry per joint (robot, then positioner), J joints.

    velocity: (J,) rad/s > 0; acceleration: (J,) rad/s² > 0 (inf: untested);
    max_step: (J,) rad — an edge needs |Δq_j| ≤ max_step_j (inf: no limit);
    angular: (J,) bool — Δq of the joint is the shortest angular difference, wrapped to (−π, π]
        (endless positioner axes, multi-turn robot joints; the planner unwraps afterwards).
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    max_step: np.ndarray
    angular: np.ndarray

    def __post_init__(self):
        put = object.__setattr__
        for name in ("velocity", "acceleration", "max_step"):
            put(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.float64))
        put(self, "angular", np.ascontiguousarray(self.angular, dtype=np.bool_))
        J = self.velocity.shape
        if len(J) != 1 or any(getattr(self, f).shape != J
                              for f in ("acceleration", "max_step", "angular")):
            raise ValueError("MotionLimits: velocity, acceleration, max_step and angular must be "
                             "(J,) arrays of one length")
        if not (self.velocity > 0).all() or not (self.acceleration > 0).all():
            raise ValueError("MotionLimits: velocity and acceleration limits must be > 0")


BINDING_REASONS = ("inadmissible", "window", "step", "time", "acceleration")


@dataclass(frozen=True)
class PlanResult:
    """Optimal node sequence of one course, or where it fails.

    feasible: a path through all n layers exists (for the algorithm's acceleration rule).
    node: (n,) int lattice index per layer (flat, C order); branch: int, one for the course;
    dt: (n − 1,) s edge times; total: s, their sum (inf when infeasible; node, dt empty, branch −1).
    cost: s, what the DP minimised — total plus the node costs of the path (inf when infeasible,
        None: not a DP result).
    dead_layer: first layer with no reachable node (None when feasible).
    binding: at the dead layer, counts of candidate edges by the first rule that rejects them, over
        every (reached node of layer dead − 1, node of layer dead, same branch) — keys
        ``BINDING_REASONS``: inadmissible (target not ok), window, step (|Δq| > max_step),
        time (> t_max), acceleration (test (17)). At dead layer 0 the candidates are the nodes
        (all inadmissible). Empty when feasible.
    """

    feasible: bool
    node: np.ndarray
    branch: int
    dt: np.ndarray
    total: float
    dead_layer: int | None = None
    binding: dict[str, int] = field(default_factory=dict)
    cost: float | None = None
