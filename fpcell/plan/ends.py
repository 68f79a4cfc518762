"""Where a blocked course end could be freed: the positioner values, over the axes' whole ranges,
at which the end's task frame has an admissible configuration (IK, limits, singularity margins,
collision) whose lift-off — the transit's retract or approach — is free too."""

import dataclasses

import numpy as np

from fpcell.cell.model import Cell
from fpcell.graph.build import evaluate
from fpcell.graph.config import GraphConfig
from fpcell.graph.status import Status
from fpcell.plan.course import node_joints
from fpcell.transit.retract import lift_clearance

SEARCH_STEP = np.radians(5.0)  # positioner step of the search over the whole ranges


def free_end_ranges(cell: Cell, gcfg: GraphConfig, frame: np.ndarray, world, distance: float,
                    step: float) -> list[tuple[str, float, float]] | None:
    """Per positioner axis (name, lowest, highest value in rad) of the samples, every
    ``SEARCH_STEP`` over each axis's limits (one turn on an endless axis), at which the task
    frame (4, 4) has an admissible configuration with a free lift of ``distance`` m in ``step``
    m waypoints; None if there is no such sample."""
    lim = cell.positioner.limits
    axes = [np.arange(-np.pi, np.pi, SEARCH_STEP) if endless else
            np.linspace(lo, hi, int(np.ceil((hi - lo) / SEARCH_STEP - 1e-9)) + 1)
            for lo, hi, endless in zip(lim.lower, lim.upper, lim.endless)]
    search = dataclasses.replace(gcfg, axis_samples=tuple(axes), collision="exact")
    grid = search.grid
    nodes = evaluate(cell, search, frame[None], grid, world)
    k, b = np.nonzero(nodes.status[0] == Status.OK)
    if not k.size:
        return None
    q = np.hstack([node_joints(cell, nodes.q_R[0, k, b]), grid[k]])
    free = np.array([r is None for r in lift_clearance(cell, world, q, distance, step)])
    if not free.any():
        return None
    values = grid[k[free]]
    return [(name, float(values[:, a].min()), float(values[:, a].max())) for a, name in enumerate(lim.names)]
