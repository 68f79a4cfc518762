"""Cell loading: the reference cells load and check out; bad cell files fail on one line that
names the file and the key."""

import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from fpcell.cell.checks import check_cell
from fpcell.cell.model import CELLS_DIR, load_cell, resolve_cell_dir
from fpcell.core.errors import ConfigError

REFERENCE_CELLS = ("kr210-liner", "irb6700-mold", "planar-2r")


@pytest.mark.parametrize("name", REFERENCE_CELLS)
def test_reference_cells_load_and_pass_checks(name):
    cell = load_cell(name)
    assert cell.name == name
    failed = [c for c in check_cell(cell) if not c.ok]
    assert not failed, failed
    lim = cell.robot.limits
    assert np.all(lim.velocity > 0) and np.all(lim.acceleration > 0) and np.all(lim.jerk > 0)
    assert cell.joint_names == lim.names + cell.positioner.limits.names
    assert len(cell.controller.external_axes) == cell.positioner.chain.n_joints
    assert cell.assumptions, "unpublished figures must be marked as assumptions"


def test_kr210_published_limits_in_si():
    lim = load_cell("kr210-liner").robot.limits
    assert np.allclose(np.degrees(lim.lower), [-185, -140, -120, -350, -125, -350])
    assert np.allclose(np.degrees(lim.upper), [185, -5, 168, 350, 125, 350])
    assert np.isclose(lim.velocity[0], 2.0384, atol=1e-4)  # 116.79 °/s, reference §4a
    assert np.isclose(lim.acceleration[0], 1.98271, atol=1e-4)


def test_digest_changes_with_any_file(tmp_path):
    d = tmp_path / "c"
    shutil.copytree(CELLS_DIR / "planar-2r", d)
    before = load_cell(d).digest
    assert load_cell(d).digest == before
    with open(d / "robot.urdf", "a") as f:
        f.write("\n<!-- edited -->\n")
    assert load_cell(d).digest != before


def _mutated(tmp_path, edit):
    d = tmp_path / "c"
    shutil.copytree(CELLS_DIR / "kr210-liner", d)
    data = yaml.safe_load((d / "cell.yaml").read_text())
    edit(data)
    (d / "cell.yaml").write_text(yaml.safe_dump(data))
    return d


def _set(path, value):
    def edit(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return edit


def _delete(path):
    def edit(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        del node[path[-1]]
    return edit


@pytest.mark.parametrize("edit, message", [
    (_set(["schema"], "fpcell.cell/9"), "schema: schema 'fpcell.cell/9' is not supported"),
    (_set(["robot", "kinematics", "a2_m"], 0.115), "robot.kinematics: parameters disagree with robot.urdf"),
    (_set(["robot", "kinematics", "type"], "scara"), "robot.kinematics.type: expected one of opw, planar2r"),
    (_set(["robot", "joints", 0, "lower_deg"], -170), "robot.joints[0]: limits -170..185 deg differ from robot.urdf"),
    (_set(["robot", "joints", 2, "velocity_deg_s"], -3), "robot.joints[2].velocity_deg_s: expected a number > 0"),
    (_set(["robot", "joints", 1, "velocity"], 3), "robot.joints[1].velocity: unknown key"),
    (_delete(["robot", "joints", 5]), "robot.joints: expected one entry per moving joint"),
    (_delete(["tool", "T_flange_tcp"]), "tool.T_flange_tcp: missing (required)"),
    (_set(["tool", "body", 0, "box"], {"size_m": [0.1, 0.2]}), "tool.body[0].box.size_m: expected a list of 3 numbers"),
    (_set(["part", "mesh"], "nope.stl"), "part.mesh: mesh file"),
    (_set(["part", "units"], "inch"), "part.units: expected one of m, mm"),
    (_set(["controller", "external_axes"], ["E7"]), "controller.external_axes: expected 1 distinct names"),
    (_set(["placements", "T_world_robot"], {"xyz": [0, 0, 0]}), "placements.T_world_robot.xyz: unknown key"),
    (_set(["robot", "urdf"], "missing.urdf"), "missing.urdf: URDF file not found"),
    (_set(["robot", "flange_link"], "tool9"), "unknown link 'tool9'"),
])
def test_bad_cell_one_line_error(tmp_path, edit, message):
    d = _mutated(tmp_path, edit)
    with pytest.raises(ConfigError) as e:
        load_cell(d)
    text = str(e.value)
    assert message in text and "\n" not in text, text


def test_unknown_cell_lists_where_it_looked(tmp_path, monkeypatch):
    monkeypatch.delenv("FPCELL_CELLS", raising=False)
    with pytest.raises(ConfigError, match=r"FPCELL_CELLS: not set; reference cells in .*: .*kr210-liner"):
        resolve_cell_dir("no-such-cell")
    monkeypatch.setenv("FPCELL_CELLS", str(tmp_path / "missing"))
    with pytest.raises(ConfigError, match=r"FPCELL_CELLS=.*missing: no such folder; reference cells in"):
        resolve_cell_dir("no-such-cell")


def test_cells_folder_from_the_environment(tmp_path, monkeypatch):
    for name in ("my-2r", "planar-2r"):
        shutil.copytree(CELLS_DIR / "planar-2r", tmp_path / name)
    monkeypatch.setenv("FPCELL_CELLS", str(tmp_path))
    cell = load_cell("my-2r")
    assert cell.directory == tmp_path / "my-2r" and cell.reference == str(tmp_path / "my-2r")
    assert resolve_cell_dir("planar-2r") == tmp_path / "planar-2r"  # searched before the reference cells
    assert resolve_cell_dir("kr210-liner") == CELLS_DIR / "kr210-liner"
    listed = f"FPCELL_CELLS={tmp_path}: my-2r, planar-2r; reference cells in"
    with pytest.raises(ConfigError, match=re.escape(listed)):
        resolve_cell_dir("no-such-cell")


def test_checkout_cells_folder_holds_the_reference_cells():
    cell = load_cell(Path(__file__).resolve().parents[1] / "cells" / "planar-2r")  # a link to fpcell/cells
    assert cell.reference == "planar-2r"


def test_link_shapes_follow_the_chain():
    cell = load_cell("kr210-liner")
    robot = cell.robot
    assert len(robot.link_shapes) == robot.chain.n_joints + 1
    assert sum(len(s) for s in robot.link_shapes[1:]) >= robot.chain.n_joints - 1  # most links have geometry


def test_output_folder_named_like_a_cell_does_not_shadow_it(tmp_path, monkeypatch):
    (tmp_path / "planar-2r").mkdir()  # e.g. build/planar-2r next to the user's shell
    monkeypatch.chdir(tmp_path)
    assert resolve_cell_dir("planar-2r") == CELLS_DIR / "planar-2r"
    (tmp_path / "empty").mkdir()
    with pytest.raises(ConfigError, match="no cell.yaml in this directory"):
        resolve_cell_dir("empty")
