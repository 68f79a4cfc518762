"""The DP's secondary cost (fpcell.plan.margins): less room costs more, in every term."""

import numpy as np

from fpcell.cell.model import load_cell
from fpcell.plan.margins import CLEARANCE_REF, margin_cost


def test_less_arm_clearance_costs_more():
    cell = load_cell("kr210-liner")
    q = cell.robot.limits.sample(np.random.default_rng(3), 50)
    joints = np.array([0, 1, 2, 4])
    costs = [margin_cost(cell, q, joints, np.full(len(q), d * CLEARANCE_REF)) for d in (0.0, 0.3, 0.6, 1.0, 5.0)]
    assert all(np.all(a > b) for a, b in zip(costs[:3], costs[1:4]))
    assert np.array_equal(costs[3], costs[4])  # room beyond the reference costs nothing
    assert np.all((costs[0] >= 0) & (costs[0] <= 1))


def test_nearer_a_joint_limit_costs_more():
    cell = load_cell("kr210-liner")
    lim = cell.robot.limits
    mid = (lim.lower + lim.upper) / 2
    q = np.repeat(mid[None], 3, axis=0)
    q[:, 1] = [mid[1], lim.upper[1] - 0.2, lim.upper[1]]  # joint 2 towards its upper limit
    cost = margin_cost(cell, q, np.array([1]))
    assert cost[0] < cost[1] < cost[2]
