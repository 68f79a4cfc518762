"""The DP's secondary cost: how close a robot configuration is to its joint limits and its
singularities, so that among (nearly) equal-time paths the planner keeps room to move.

Each term is a margin m in [0, 1] (1: as far as it can be, 0: at the limit or singularity); the
cost of a configuration is the mean of (1 − m)² over the terms, in [0, 1]:

* each robot joint whose range is under 1.5 turns (winding wrists are left out: their value is
  only known after unwrapping): the distance to the nearer limit over half the range;
* OPW robots: the wrist |sin θ5|, the elbow measure, and the shoulder measure over c2 (the
  wrist centre inside a cylinder of the upper arm's length about axis 1 counts as close), all
  from ``fpcell.kinematics.singularity``;
* planar 2R: |sin q2|;
* with the arm's clearance given (``CollisionWorld.arm_clearance``: a lower bound of the
  distance from the robot's moving links to the part, the positioner, the fixtures and the
  environment), that distance over ``CLEARANCE_REF``.

The positioner is left out: where it holds the part is the process's choice, not a clearance.
"""

import numpy as np

from fpcell.cell.model import Cell
from fpcell.kinematics.singularity import opw_measures, planar2r_measure

CLEARANCE_REF = 0.1  # m: arm-to-part clearance beyond which more room costs nothing (only near contact counts)


def margin_cost(cell: Cell, q_R: np.ndarray, joints: np.ndarray, clearance: np.ndarray | None = None) -> np.ndarray:
    """(N,) in [0, 1]: the cost of robot configurations q_R (N, J_R) rad, with the limit terms
    of the robot joints ``joints`` (indices) and, if given, the arm's clearance (N,) m."""
    lim = cell.robot.limits
    q = q_R[:, joints]
    lo, hi = lim.lower[joints], lim.upper[joints]
    margins = [np.clip(np.minimum(q - lo, hi - q) / (0.5 * (hi - lo)), 0.0, 1.0)]
    if cell.robot.kinematics_type == "opw":
        s = opw_measures(cell.robot.kinematics, q_R)
        shoulder = np.minimum(s.shoulder / cell.robot.kinematics.c2, 1.0)
        margins.append(np.stack([s.wrist, s.elbow, shoulder], axis=1))
    else:
        margins.append(planar2r_measure(q_R)[:, None])
    if clearance is not None:
        margins.append(np.clip(clearance / CLEARANCE_REF, 0.0, 1.0)[:, None])
    m = np.concatenate(margins, axis=1)
    return np.mean((1.0 - m) ** 2, axis=1)
