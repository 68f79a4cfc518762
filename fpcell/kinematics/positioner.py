"""Forward kinematics of 1- and 2-axis workpiece positioners (base → faceplate flange)."""

from dataclasses import dataclass

import numpy as np

from fpcell.kinematics.chain import Chain


@dataclass(frozen=True, eq=False)
class PositionerKinematics:
    """A positioner as a chain from its base frame to the flange the part is mounted on."""

    chain: Chain

    @property
    def n_axes(self) -> int:
        return self.chain.n_joints

    def fk(self, q_P) -> np.ndarray:
        """Flange poses T_pbase_pflange (N, 4, 4) for axis values q_P (N, nP) in rad (m if prismatic)."""
        return self.chain.fk(q_P)
