"""Lift-off at a course end and approach at a course start: the TCP moves along the tool's −Z,
straight in the part frame (the positioner stands still), the robot stays on its IK branch."""

import numpy as np

from fpcell.cell.model import Cell
from fpcell.core.errors import InfeasibleError
from fpcell.transit.joints import branch_of, continue_ik


def lift_poses(cell: Cell, q_R: np.ndarray, distance: float, step: float) -> np.ndarray:
    """Flange poses T_rbase_flange (k, 4, 4) from FK(q_R) with the TCP moved 0, step, …, distance
    (m) along its own −Z (k = ceil(distance / step) + 1, evenly spaced)."""
    T_rbase_tcp = cell.robot.fk(np.asarray(q_R, dtype=float)[None])[0] @ cell.tool.T_flange_tcp
    k = int(np.ceil(distance / step - 1e-9)) + 1
    offsets = np.linspace(0.0, distance, k)
    T = np.repeat(T_rbase_tcp[None], k, axis=0)
    T[:, :3, 3] -= offsets[:, None] * T_rbase_tcp[:3, 2]
    return T @ np.linalg.inv(cell.tool.T_flange_tcp)


def retract(cell: Cell, q: np.ndarray, distance: float, step: float, label: str = "course end") -> np.ndarray:
    """Joint waypoints (k, J) rad (robot then positioner) lifting the TCP ``distance`` m off the
    part from the configuration q (J,), waypoints every ``step`` m at most, the first equal to q.
    InfeasibleError naming ``label`` when the lift leaves the branch's reach or the joint limits."""
    q = np.asarray(q, dtype=float)
    n_R = cell.robot.chain.n_joints
    q_R, q_P = q[:n_R], q[n_R:]
    T = lift_poses(cell, q_R, distance, step)
    path = continue_ik(cell.robot, T, branch_of(cell.robot, q_R), q_R)
    bad = np.flatnonzero(np.isnan(path).any(axis=1))
    if bad.size:
        raise InfeasibleError(f"{label}: no IK on the course's branch within the joint limits "
                              f"{bad[0] * distance / (len(T) - 1) * 1e3:.0f} mm along the lift-off; "
                              "reduce transit.retract_mm")
    path[0] = q_R
    return np.hstack([path, np.broadcast_to(q_P, (len(path), len(q_P)))])


def approach(cell: Cell, q: np.ndarray, distance: float, step: float, label: str = "course start") -> np.ndarray:
    """Joint waypoints (k, J) from ``distance`` m above the course start configuration q (J,)
    down to q (the last row equals q): the retract of q, reversed."""
    return retract(cell, q, distance, step, label)[::-1].copy()


def lift_clearance(cell: Cell, world, q: np.ndarray, distance: float, step: float) -> list[str | None]:
    """For each configuration of q (m, J) at a course end: why the lift-off from it (and so the
    approach down to it, the same waypoints) cannot be made — the first colliding pair along it
    (every group, head against part included) or "no IK along the lift" — or None when it is free.
    ``world`` a CollisionWorld of ``cell``; distance, step in m as in ``retract``."""
    n_R = cell.robot.chain.n_joints
    lifts, reasons = [], []
    for qk in np.asarray(q, dtype=float):
        try:
            lifts.append(retract(cell, qk, distance, step))
            reasons.append(None)
        except InfeasibleError:
            reasons.append("no IK along the lift")
    if lifts:
        waypoints = np.vstack(lifts)
        owner = np.repeat([k for k, r in enumerate(reasons) if r is None], [len(x) for x in lifts])
        res = world.check(waypoints[:, :n_R], waypoints[:, n_R:], include_head_part=True, include_positioner=True)
        for i in np.flatnonzero(res.collides)[::-1]:  # the first colliding waypoint of each lift wins
            reasons[owner[i]] = res.pair_names[res.pair[i]]
    return reasons
