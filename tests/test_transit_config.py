"""The transit section: defaults load to SI values; bad fields fail as file:transit.key: …"""

import copy

import numpy as np
import pytest

from fpcell.config.loader import load_stage_config
from fpcell.core.errors import ConfigError
from fpcell.transit.config import Sequencing, transit_config


@pytest.fixture()
def section():
    return copy.deepcopy(load_stage_config("transit"))


def test_defaults_in_si(section):
    cfg = transit_config(section, "default.yaml")
    assert cfg.retract == pytest.approx(section["retract_mm"] * 1e-3)
    assert cfg.min_cell == pytest.approx(section["min_cell_mm"] * 1e-3)
    assert cfg.joint_step == pytest.approx(np.radians(section["joint_step_deg"]))
    assert cfg.sequencing is Sequencing(section["sequencing"])


@pytest.mark.parametrize("key, value, message", [
    ("retract_mm", 0, "default.yaml:transit.retract_mm: expected a number >= 1 and <= 1000 mm, got 0"),
    ("sequencing", "random", "default.yaml:transit.sequencing: expected one of given, same, alternate, chosen"),
    ("max_cell_mm", 10.0, "default.yaml:transit.max_cell_mm: expected at least min_cell_mm (50), got 10"),
    ("retract_step_mm", 80.0, "default.yaml:transit.retract_step_mm: expected at most retract_mm (50), got 80"),
    ("orientation_window_deg", 90.0,
     "default.yaml:transit.orientation_window_deg: expected a number >= 0 and < 90 deg, got 90"),
    ("max_replans", 2.5, "default.yaml:transit.max_replans: expected an integer from 0 to 1000, got 2.5"),
    ("exact_max_courses", 20, "default.yaml:transit.exact_max_courses: expected an integer from 1 to 16, got 20"),
    ("speed", 1.0, "default.yaml:transit.speed: unknown key"),
])
def test_bad_fields(section, key, value, message):
    section[key] = value
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        transit_config(section, "default.yaml")


def test_heuristic_weights_checked(section):
    section["heuristic"] = {"k_r": -1.0, "k_d": 1.0}
    with pytest.raises(ConfigError, match=r"default.yaml:transit.heuristic.k_r: expected a number >= 0"):
        transit_config(section, "default.yaml")


def test_override_through_the_loader():
    cfg = transit_config(load_stage_config("transit", overrides=["transit.retract_mm=20"]), "--set")
    assert cfg.retract == pytest.approx(0.02)
