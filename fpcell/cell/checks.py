"""Self-checks of a loaded cell for ``fp-info --check``: kinematics, IK round trip, part mesh."""

from dataclasses import dataclass

import numpy as np

from fpcell.cam.mesh import load_part_mesh
from fpcell.cell.model import Cell, urdf_deviation
from fpcell.core import se3
from fpcell.core.errors import ConfigError

IK_CHECK_SAMPLES = 2000
IK_TOL = 1e-9


@dataclass(frozen=True)
class CheckResult:
    name: str
    ok: bool
    detail: str


def check_cell(cell: Cell) -> list[CheckResult]:
    """Run every check; each returns a result rather than raising, so all are reported."""
    return [_kinematics(cell), _ik_round_trip(cell), _part_mesh(cell)]


def _kinematics(cell: Cell) -> CheckResult:
    dp, dr, _ = urdf_deviation(cell.robot, 1000)
    ok = max(dp, dr) <= IK_TOL
    return CheckResult("kinematics vs URDF", ok,
                       f"{cell.robot.kinematics_type} model vs {cell.robot.urdf_file.name} chain on 1000 "
                       f"joint vectors: max {dp:.2e} m, {dr:.2e} rad")


def _ik_round_trip(cell: Cell) -> CheckResult:
    """Random joint vectors in the limits → FK → IK: the original must be among the branches."""
    robot = cell.robot
    q = robot.limits.sample(np.random.default_rng(1), IK_CHECK_SAMPLES)
    T = robot.fk(q)
    sols = robot.ik(T)
    diff = np.angle(np.exp(1j * (sols - q[:, None, :])))  # wrapped joint differences
    found = np.nanmin(np.abs(diff).max(axis=2), axis=1) < 1e-6
    n, b, j = sols.shape
    flat = sols.reshape(-1, j)
    valid = ~np.isnan(flat).any(axis=1)
    T_back = robot.fk(flat[valid])
    T_ref = np.repeat(T, b, axis=0)[valid]
    if robot.kinematics_type == "planar2r":
        dp, dr = np.linalg.norm(T_back[:, :3, 3] - T_ref[:, :3, 3], axis=1), np.zeros(len(T_ref))
    else:
        dp, dr = se3.pose_error(T_back, T_ref)
    ok = bool(found.all()) and dp.max() <= IK_TOL and dr.max() <= IK_TOL
    return CheckResult("IK round trip", ok,
                       f"{n} poses, {int(valid.sum())} branch solutions: original found for "
                       f"{int(found.sum())}/{n}; FK(IK) max {dp.max():.2e} m, {dr.max():.2e} rad")


def _part_mesh(cell: Cell) -> CheckResult:
    try:
        part = load_part_mesh(cell.part.mesh_file, cell.part.scale)
    except ConfigError as e:
        return CheckResult("part mesh", False, str(e))
    m = part.mesh
    detail = (f"{cell.part.mesh_file.name}: {len(m.faces)} triangles, extents "
              f"{np.round(m.extents, 4).tolist()} m, {'watertight' if part.watertight else 'open surface'}")
    if part.warnings:
        detail += "; " + "; ".join(part.warnings)
    return CheckResult("part mesh", True, detail)
