"""Comparison baselines for fp-plan (never used to plan): the master–slave heuristic of many
AFP cells — the positioner turns the contact normal towards the robot, the robot follows by IK.

(The classical shortest-path baseline is ``fpcell.plan.dijkstra``.)"""

import numpy as np

from fpcell.cell.model import Cell
from fpcell.graph.build import part_poses
from fpcell.plan.dp import path_times
from fpcell.plan.layered import LayeredGraph, MotionLimits, PlanResult


def master_slave(cell: Cell, graph: LayeredGraph, limits: MotionLimits, frames: np.ndarray,
                 grid: np.ndarray) -> tuple[PlanResult, int]:
    """Per IK branch and task point, the admissible positioner sample (of the shared ``grid``
    (M, nP)) whose part pose turns the task normal most directly towards the robot's shoulder;
    the fastest branch admissible at every point wins. Returns the result (edge times by the same
    rule as the DP) and the number of segments whose joint steps exceed ``max_step`` (the
    heuristic ignores continuity)."""
    T = part_poses(cell, grid)  # (M, 4, 4) part in the robot base
    shoulder = np.array([0.0, 0.0, getattr(cell.robot.kinematics, "c1", 0.0)])
    p = np.einsum("kab,nb->nka", T[:, :3, :3], frames[:, :3, 3]) + T[None, :, :3, 3]
    z = np.einsum("kab,nb->nka", T[:, :3, :3], frames[:, :3, 2])
    to_robot = shoulder - p
    to_robot /= np.linalg.norm(to_robot, axis=2, keepdims=True)
    facing = np.einsum("nka,nka->nk", z, to_robot)
    layers = np.arange(len(frames))
    best, best_steps = None, 0
    for b in range(graph.q.shape[2]):
        if not graph.ok[:, :, b].any(axis=1).all():
            continue
        node = np.argmax(np.where(graph.ok[:, :, b], facing, -np.inf), axis=1)
        dt = path_times(graph, limits, node, b)
        if best is None or dt.sum() < best.total:
            d = np.diff(graph.q[layers, node, b], axis=0)
            d[:, limits.angular] = np.angle(np.exp(1j * d[:, limits.angular]))
            best_steps = int((np.abs(d) > limits.max_step).any(axis=1).sum())
            best = PlanResult(True, node, b, dt, float(dt.sum()))
    if best is None:
        return PlanResult(False, np.zeros(0, np.int64), -1, np.zeros(0), np.inf, 0, {}), 0
    return best, best_steps
