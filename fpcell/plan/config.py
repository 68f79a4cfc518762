"""Typed config of fp-plan (the ``plan`` section), SI inside."""

from dataclasses import dataclass

import numpy as np

from fpcell.core.fields import Fields, SourceMap
from fpcell.plan.layered import Algorithm


@dataclass(frozen=True)
class Refinement:
    """One stage-II pass: positioner step and half band width around the previous solution (rad)."""

    step: float
    band: float


@dataclass(frozen=True)
class PlanConfig:
    algorithm: Algorithm
    max_step_robot: float
    max_step_positioner: float
    lay_down_max: float      # m/s
    lay_down_min: float      # m/s, 0 = none
    refine: tuple[Refinement, ...]
    lazy_max_rounds: int
    course_gap: float        # s
    transits: bool
    clearance_weight: float  # node cost per unit of margin cost, in mean edge times (plan.margins)


def plan_config(section: dict, source: str | SourceMap) -> PlanConfig:
    f = Fields(section, source, "plan")
    algorithm = Algorithm(f.string("algorithm", choices=tuple(a.value for a in Algorithm)))
    steps = f.sub("max_step_deg")
    speed = f.sub("lay_down_speed_mm_s")
    refine = []
    for r in f.items("refine"):
        refine.append(Refinement(np.radians(r.number("step_deg", positive=True, maximum=180)),
                                 np.radians(r.number("band_deg", positive=True, maximum=180))))
        if refine[-1].band < refine[-1].step:
            r.fail("band_deg must be at least step_deg")
        r.done()
    cfg = PlanConfig(
        algorithm=algorithm,
        max_step_robot=np.radians(steps.number("robot", positive=True, maximum=180)),
        max_step_positioner=np.radians(steps.number("positioner", positive=True, maximum=180)),
        lay_down_max=speed.number("max", minimum=1, maximum=10_000) * 1e-3,
        lay_down_min=speed.number("min", nonnegative=True, below=10_000) * 1e-3,
        refine=tuple(refine),
        lazy_max_rounds=f.integer("lazy_max_rounds", minimum=1, maximum=10_000),
        course_gap=f.number("course_gap_s", positive=True, maximum=3600),
        transits=f.boolean("transits"),
        clearance_weight=f.number("clearance_weight", nonnegative=True, maximum=0.1))
    if cfg.lay_down_min >= cfg.lay_down_max:
        speed.fail("expected min < max")
    steps.done()
    speed.done()
    f.done()
    return cfg
