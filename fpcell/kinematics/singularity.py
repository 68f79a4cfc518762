"""Per-configuration distances from singularities.

OPW robots (``opw_measures``), each (N,), zero exactly at the singularity:

* wrist = |sin θ5| (dimensionless): axes 4 and 6 aligned;
* elbow = |sin(θ3 + atan2(a2, c3))| (dimensionless): sine of the interior elbow angle between the
  upper arm and the line elbow → wrist centre, zero with the arm stretched or folded;
* shoulder (m): horizontal distance of the wrist centre from axis 1 (for b ≠ 0 its distance
  from the b-offset plane through axis 1, √(ρ² − b²)), zero when axis 1 passes through it.

Planar 2R: ``planar2r_measure`` = |sin q2|. Any chain: ``min_singular_value`` of the Jacobian.
"""

from dataclasses import dataclass

import numpy as np

from fpcell.kinematics.opw import OPWParams, internal_angles, wrist_centre


@dataclass(frozen=True, eq=False)
class OPWSingularity:
    """Singularity measures (N,) each; see the module docstring for units."""

    wrist: np.ndarray
    elbow: np.ndarray
    shoulder: np.ndarray


def opw_measures(params: OPWParams, q) -> OPWSingularity:
    """Wrist, elbow and shoulder measures for joint values q (N, 6)."""
    th = internal_angles(params, q)
    c = wrist_centre(params, th)
    return OPWSingularity(
        wrist=np.abs(np.sin(th[:, 4])),
        elbow=np.abs(np.sin(th[:, 2] + np.arctan2(params.a2, params.c3))),
        shoulder=np.sqrt(np.maximum(c[:, 0] ** 2 + c[:, 1] ** 2 - params.b ** 2, 0.0)),
    )


def planar2r_measure(q) -> np.ndarray:
    """|sin q2| (N,) for planar 2R joint values q (N, 2); zero stretched or folded."""
    return np.abs(np.sin(np.asarray(q, dtype=float)[:, 1]))


def min_singular_value(chain, q) -> np.ndarray:
    """Smallest singular value (N,) of the geometric Jacobian of ``chain`` at q (N, J).

    The Jacobian mixes m/rad (linear rows) and rad/rad (angular rows), so the value depends on
    the length unit; it is zero at any singular configuration.
    """
    return np.linalg.svd(chain.jacobian(q), compute_uv=False)[:, -1]
