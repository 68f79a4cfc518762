"""Typed config of the transits (the ``transit`` section), SI inside."""

import enum
from dataclasses import dataclass

import numpy as np

from fpcell.core.fields import Fields, SourceMap


class Sequencing(enum.Enum):
    """How the order and direction of the courses of a ply are chosen."""

    GIVEN = "given"          # the path's order and directions
    SAME = "same"            # order chosen, every course in one direction (forward or reverse)
    ALTERNATE = "alternate"  # order chosen, directions alternating along the sequence
    CHOSEN = "chosen"        # order and every direction chosen


@dataclass(frozen=True)
class TransitConfig:
    retract: float             # m
    retract_step: float        # m
    approach_speed: float      # m/s
    min_cell: float            # m
    max_cell: float            # m
    clearance: float           # m
    k_r: float
    k_d: float
    middle_point: float        # rad
    orientation_window: float  # rad
    joint_step: float          # rad
    max_refine: int
    max_replans: int
    joint_search_samples: int
    sequencing: Sequencing
    exact_max_courses: int


def _check_home(f: Fields) -> None:
    """``home``: null, or a list of numbers. Its length and values are checked against the cell,
    and it is read, by ``transit.home.home_configuration``."""
    value = f.raw("home", None)
    if value is not None:
        f.vector("home", len(value) if isinstance(value, list) and value else 1)


def transit_config(section: dict, source: str | SourceMap) -> TransitConfig:
    """Check the effective ``transit`` section; ConfigError ``source:transit.key: …`` otherwise."""
    f = Fields(section, source, "transit")
    h = f.sub("heuristic")
    cfg = TransitConfig(
        retract=f.number("retract_mm", minimum=1, maximum=1000) * 1e-3,
        retract_step=f.number("retract_step_mm", minimum=0.1, maximum=1000) * 1e-3,
        approach_speed=f.number("approach_speed_mm_s", minimum=1, maximum=10_000) * 1e-3,
        min_cell=f.number("min_cell_mm", minimum=10, maximum=10_000) * 1e-3,
        max_cell=f.number("max_cell_mm", minimum=10, maximum=10_000) * 1e-3,
        clearance=f.number("clearance_mm", nonnegative=True, maximum=1000) * 1e-3,
        k_r=h.number("k_r", nonnegative=True, maximum=1000),
        k_d=h.number("k_d", positive=True, maximum=1000),
        middle_point=float(np.radians(f.number("middle_point_deg", positive=True, maximum=360))),
        orientation_window=float(np.radians(f.number("orientation_window_deg", nonnegative=True, below=90))),
        joint_step=float(np.radians(f.number("joint_step_deg", minimum=0.01, maximum=45))),
        max_refine=f.integer("max_refine", minimum=0, maximum=16),
        max_replans=f.integer("max_replans", minimum=0, maximum=1000),
        joint_search_samples=f.integer("joint_search_samples", minimum=0, maximum=100_000),
        sequencing=Sequencing(f.string("sequencing", choices=tuple(s.value for s in Sequencing))),
        exact_max_courses=f.integer("exact_max_courses", minimum=1, maximum=16))  # the DP has 2^n states
    _check_home(f)
    if cfg.max_cell < cfg.min_cell:
        f.fail(f"expected at least min_cell_mm ({cfg.min_cell * 1e3:g}), got {cfg.max_cell * 1e3:g}", "max_cell_mm")
    if cfg.retract_step > cfg.retract:
        f.fail(f"expected at most retract_mm ({cfg.retract * 1e3:g}), got {cfg.retract_step * 1e3:g}",
               "retract_step_mm")
    h.done()
    f.done()
    return cfg

