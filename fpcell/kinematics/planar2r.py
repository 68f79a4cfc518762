"""Planar 2R arm in the XY plane of its base, both joints about +Z, link lengths l1, l2 (m).

The flange frame sits at the end of link 2 with x along link 2 and z = base z.
IK branch 0 is elbow-up (q2 ≤ 0: seen from +Z the elbow lies to the left of the line from the
base to the target), branch 1 elbow-down (q2 ≥ 0). Angles in rad, wrapped to (−π, π].
"""

import numpy as np

from fpcell.core import se3
from fpcell.kinematics.branches import wrap

ACOS_SLACK = 1e-12  # cosines within 1 + slack are clipped (targets on the workspace boundary)


def fk(l1: float, l2: float, q) -> np.ndarray:
    """Flange poses T_base_flange (N, 4, 4) for joint values q (N, 2)."""
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != 2:
        raise ValueError(f"q must have shape (N, 2), got {q.shape}")
    q12 = q[:, 0] + q[:, 1]
    p = np.stack([l1 * np.cos(q[:, 0]) + l2 * np.cos(q12), l1 * np.sin(q[:, 0]) + l2 * np.sin(q12),
                  np.zeros(len(q))], axis=-1)
    return se3.make_T(se3.rot_z(q12), p)


def ik(l1: float, l2: float, p) -> np.ndarray:
    """Both branches (N, 2, 2) for target points p (N, 2) or (N, 3) (z ignored); NaN when unreachable."""
    p = np.asarray(p, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"p must have shape (N, 2) or (N, 3), got {p.shape}")
    x, y = p[:, 0], p[:, 1]
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    c2 = np.where(np.abs(c2) <= 1.0 + ACOS_SLACK, np.clip(c2, -1.0, 1.0), np.nan)
    out = np.empty((len(p), 2, 2))
    for branch, sign in enumerate((-1.0, 1.0)):
        q2 = sign * np.arccos(c2)
        q1 = np.arctan2(y, x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
        out[:, branch, 0] = wrap(q1)
        out[:, branch, 1] = q2
    return out
