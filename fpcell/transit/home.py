"""The cell's HOME (``transit.home``): where a program starts and ends. fp-plan plans a transit
from HOME to the first course's start and from the last course's end back to HOME with the same
planner and checks as between courses (no lift at HOME)."""

import numpy as np

from fpcell.cell.model import Cell
from fpcell.cell.units import controller_units, from_controller
from fpcell.core.fields import Fields, SourceMap


def home_configuration(cell: Cell, world, section: dict, source: str | SourceMap) -> np.ndarray | None:
    """HOME as model joint values (J,) rad / m from the ``transit`` section's ``home`` (controller
    values, robot joints then positioner axes), or None when it is null. ConfigError naming the
    key when it has the wrong length, is outside a joint's range or collides (``world``: a
    CollisionWorld of ``cell``)."""
    f = Fields(section, source, "transit")
    if f.raw("home", None) is None:
        return None
    names = cell.joint_names
    c = f.vector("home", len(names))
    q = from_controller(cell, c[None])[0]
    lo = np.concatenate([cell.robot.limits.lower, cell.positioner.limits.lower])
    hi = np.concatenate([cell.robot.limits.upper, cell.positioner.limits.upper])
    factor, units = controller_units(cell)
    for j in np.flatnonzero((q < lo - 1e-12) | (q > hi + 1e-12)):
        f.fail(f"{names[j]} = {c[j]:g} {units[j]} is outside its range (in the model's convention "
               f"{lo[j] * factor[j]:.6g}…{hi[j] * factor[j]:.6g} {units[j]}, here {q[j] * factor[j]:.6g}); "
               "HOME must be inside every joint's range", "home")
    n_r = cell.robot.chain.n_joints
    res = world.check(q[None, :n_r], q[None, n_r:], include_head_part=True, include_positioner=True)
    if res.collides[0]:
        f.fail(f"HOME collides ({res.pair_names[res.pair[0]]}); choose a HOME clear of the cell", "home")
    return q
