"""fp-plan kernels: the layered-graph data model, the DP variants and the Dijkstra baseline."""

from fpcell.plan.dijkstra import plan_dijkstra
from fpcell.plan.dp import plan
from fpcell.plan.layered import BINDING_REASONS, Algorithm, LayeredGraph, MotionLimits, PlanResult

__all__ = ["BINDING_REASONS", "Algorithm", "LayeredGraph", "MotionLimits", "PlanResult", "plan", "plan_dijkstra"]
