"""Robot IK with branch continuity and dense joint interpolation (seed 001 §III.B).

A configuration is a robot joint vector q_R (6,) rad with its base IK branch (``Robot.ik``
layout, 0…B−1); the multi-turn joints keep the turn variant nearest to a reference configuration.
"""

import numpy as np

from fpcell.cell.model import Cell, Robot
from fpcell.kinematics.branches import wrap


def branch_of(robot: Robot, q_R: np.ndarray) -> int:
    """Base IK branch (int) of robot joints q_R (6,): the branch whose solution at FK(q_R) equals
    q_R up to whole turns."""
    q_R = np.asarray(q_R, dtype=float)
    sols = robot.ik(robot.fk(q_R[None]))[0]  # (B, 6)
    err = np.abs(wrap(sols - q_R)).max(axis=1)
    return int(np.nanargmin(np.where(np.isnan(err), np.inf, err)))


def tcp_pose(cell: Cell, q: np.ndarray) -> np.ndarray:
    """The TCP in the world T_world_tcp (4, 4) at configuration q (J,) (robot joints first)."""
    n_R = cell.robot.chain.n_joints
    return cell.T_world_robot @ cell.robot.fk(np.asarray(q, dtype=float)[None, :n_R])[0] @ cell.tool.T_flange_tcp


def continue_ik(robot: Robot, T_rbase_flange: np.ndarray, branch: int, q_ref: np.ndarray) -> np.ndarray:
    """Joints (n, 6) rad on ``branch`` for flange poses (n, 4, 4), each joint the turn variant
    nearest to the reference ``q_ref`` (6,) or (n, 6); NaN rows where the branch has no solution
    or its nearest variant is outside the limits (then the other direction's variant is tried)."""
    q = robot.ik(np.asarray(T_rbase_flange, dtype=float))[:, branch]  # (n, 6), wrapped
    ref = np.broadcast_to(np.asarray(q_ref, dtype=float), q.shape)
    near = ref + wrap(q - ref)
    lo, hi = robot.limits.lower, robot.limits.upper
    other = near - 2 * np.pi * np.sign(near - ref)  # the variant a turn the other way
    near = np.where((near < lo) | (near > hi), other, near)
    bad = np.any((near < lo) | (near > hi), axis=1) | np.isnan(near).any(axis=1)
    near[bad] = np.nan
    return near


def interpolate(q_a: np.ndarray, q_b: np.ndarray, step: float) -> np.ndarray:
    """Joint-space straight line from q_a (J,) to q_b (J,) sampled so that no joint moves more
    than ``step`` rad between samples: (k, J), both ends included (k ≥ 2)."""
    q_a, q_b = np.asarray(q_a, dtype=float), np.asarray(q_b, dtype=float)
    n = max(1, int(np.ceil(np.abs(q_b - q_a).max() / step - 1e-12)))
    s = np.linspace(0.0, 1.0, n + 1)[:, None]
    return q_a + s * (q_b - q_a)


def interpolate_path(q: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Dense samples of the joint polyline q (k, J): samples (n, J) and, per sample, the index
    (n,) of the segment it lies on (the last knot belongs to segment k − 2)."""
    parts, seg = [q[:1]], [np.zeros(1, dtype=int)]
    for i in range(len(q) - 1):
        dense = interpolate(q[i], q[i + 1], step)[1:]
        parts.append(dense)
        seg.append(np.full(len(dense), i))
    return np.concatenate(parts), np.concatenate(seg)


def shortcut(world, n_r: int, q: np.ndarray, step: float) -> np.ndarray:
    """Indices of the knots of the joint polyline q (n, J) kept when each knot is joined by a
    straight joint motion to the farthest later one it reaches without collision in ``world``
    (checked every ``step`` rad in every joint, every collision group; n_r robot joints first):
    first and last always."""
    keep, i = [0], 0
    while i < len(q) - 1:
        for j in range(len(q) - 1, i, -1):
            line = interpolate(q[i], q[j], step)
            if j == i + 1 or not world.check(line[:, :n_r], line[:, n_r:], include_head_part=True,
                                             include_positioner=True).collides.any():
                break
        keep.append(j)
        i = j
    return np.array(keep)
