"""Typed config of fp-smooth (the ``smooth`` section), SI inside."""

from dataclasses import dataclass

import numpy as np

from fpcell.core.fields import Fields, SourceMap

PROFILE_METHODS = ("spline", "poly5", "none")
MAX_SAMPLE_PERIOD = 0.004  # s: the dense verification samples at least every 4 ms (not only at the knots)


@dataclass(frozen=True)
class SmoothConfig:
    profile_method: str        # spline | poly5 | none
    profile_tolerance: float   # rad
    time_weight: float         # k_T
    jerk_weight: float         # k_J, on jerk normalised by its limit
    min_interval: float        # s
    basis_spacing: tuple[int, ...]  # knots per coefficient of log h, one optimiser pass each
    sample_period: float       # s
    path_tolerance: float      # m
    angle_tolerance: float     # rad
    collision: bool


def smooth_config(section: dict, source: str | SourceMap) -> SmoothConfig:
    f = Fields(section, source, "smooth")
    profile, timing, verify = f.sub("positioner_profile"), f.sub("timing"), f.sub("verify")
    cfg = SmoothConfig(
        profile_method=profile.string("method", choices=PROFILE_METHODS),
        profile_tolerance=np.radians(profile.number("tolerance_deg", positive=True)),
        time_weight=timing.number("time_weight", positive=True),
        jerk_weight=timing.number("jerk_weight", nonnegative=True),
        min_interval=timing.number("min_interval_s", positive=True),
        basis_spacing=_spacing(timing),
        sample_period=verify.number("sample_period_s"),
        path_tolerance=verify.number("path_tolerance_mm", positive=True) * 1e-3,
        angle_tolerance=np.radians(verify.number("angle_tolerance_deg", positive=True)),
        collision=verify.boolean("collision"))
    if not 0 < cfg.sample_period <= MAX_SAMPLE_PERIOD:
        verify.fail(f"expected a period > 0 and <= {MAX_SAMPLE_PERIOD:g} s (the dense samples between the knots), "
                    f"got {cfg.sample_period:g}", "sample_period_s")
    for sub in (profile, timing, verify, f):
        sub.done()
    return cfg


def _spacing(f: Fields) -> tuple[int, ...]:
    value = f.raw("basis_spacing")
    if (not isinstance(value, list) or not value
            or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in value)):
        f.fail(f"expected a non-empty list of integers >= 1, e.g. [30, 10, 5], got {value!r}", "basis_spacing")
    return tuple(value)
