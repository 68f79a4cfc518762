"""fp-cell new: a robot URDF from OPW parameters reproduces the OPW FK exactly, its envelopes pass
the self-collision check of fp-info --check, and the starter cell around it loads."""

import math
from functools import lru_cache

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import fpcell.cell.opw_urdf as opw_urdf
from fpcell.cell.checks import check_cell
from fpcell.cell.model import CELLS_DIR, load_cell
from fpcell.cell.opw_urdf import JERK_PER_S, fk_deviation, joint_origins, read_robot_spec, urdf_text
from fpcell.cell.starter import cell_files
from fpcell.cell.urdf import chain_between, load_urdf
from fpcell.cli.cell import main
from fpcell.config.loader import read_yaml
from fpcell.core import se3
from fpcell.core.errors import ConfigError
from fpcell.core.fields import Fields
from fpcell.kinematics import opw
from fpcell.kinematics.chain import Chain
from fpcell.kinematics.opw import OPWParams

REFERENCE = {"irb6700-mold": "abb", "kr210-liner": "kuka"}  # cell → controller brand
FK_TOL = 1e-12


def reference_spec(cell: str):
    """The OPW robot of a reference cell (its cell.yaml robot section)."""
    path = CELLS_DIR / cell / "cell.yaml"
    return read_robot_spec(Fields(read_yaml(path), str(path)).sub("robot"))


@lru_cache
def generated_chain(cell: str, tmp: str) -> Chain:
    from pathlib import Path

    path = Path(tmp) / f"{cell}.urdf"
    path.write_text(urdf_text(reference_spec(cell)))
    return Chain.from_urdf_joints(chain_between(load_urdf(path), "base_link", "tool0"))


def write_cell(directory, spec, brand):
    directory.mkdir()
    for name, content in cell_files(spec, directory.name, brand).items():
        (directory / name).write_bytes(content)
    return directory


unit = st.floats(0.0, 1.0, allow_nan=False)


@pytest.mark.parametrize("cell", sorted(REFERENCE))
@settings(max_examples=200, deadline=None)
@given(u=st.lists(unit, min_size=6, max_size=6))
def test_urdf_fk_equals_opw_fk_inside_the_ranges(tmp_path_factory, cell, u):
    spec = reference_spec(cell)
    q = np.array([[j.lower + x * (j.upper - j.lower) for j, x in zip(spec.joints, u)]])
    chain = generated_chain(cell, str(tmp_path_factory.getbasetemp()))
    dp, dr = se3.pose_error(chain.fk(q), opw.fk(spec.params, q))
    assert dp.max() < FK_TOL and dr.max() < FK_TOL


@settings(max_examples=100, deadline=None)
@given(geometry=st.tuples(*[st.floats(-0.5, 0.5)] * 3, *[st.floats(0.05, 2.0)] * 4),
       offsets=st.lists(st.floats(-180, 180), min_size=6, max_size=6),
       signs=st.lists(st.sampled_from([-1, 1]), min_size=6, max_size=6),
       q=st.lists(st.floats(-math.pi, math.pi), min_size=6, max_size=6))
def test_joint_origins_reproduce_any_opw_set(geometry, offsets, signs, q):
    """Any geometry, offsets and sign corrections: the joint origins give the OPW FK."""
    params = OPWParams(*geometry, offsets=np.radians(offsets), signs=signs)
    xyz, axes, R_tool = joint_origins(params)
    T = np.eye(4)
    for k in range(6):
        T = T @ se3.make_T(np.eye(3), xyz[k]) @ se3.make_T(se3.rot_axis(axes[k], q[k]), np.zeros(3))
    T = T @ se3.make_T(R_tool, np.zeros(3))
    dp, dr = se3.pose_error(T[None], opw.fk(params, np.array([q])))
    assert dp[0] < 1e-11 and dr[0] < 1e-11


@pytest.mark.parametrize("cell, q_deg, xyz", [  # kinematics.md §3e (an independent oracle: published values)
    ("kr210-liner", [0, 0, 0, 0, 0, 0], [2.915, 0, 0.760]),
    ("kr210-liner", [30, -60, 100, 20, 45, -60], [1.65247, -1.01409, 0.73766]),
    ("irb6700-mold", [0, 0, 0, 0, 90, 0], [1.4625, 0, 1.905]),
    ("irb6700-mold", [30, 20, -10, 20, 45, -60], [1.69127, 1.03231, 1.68029]),
])
def test_urdf_matches_published_tool0_positions(tmp_path_factory, cell, q_deg, xyz):
    T = generated_chain(cell, str(tmp_path_factory.getbasetemp())).fk(np.radians([q_deg]))
    assert np.allclose(T[0, :3, 3], xyz, atol=1e-5)


@pytest.mark.parametrize("cell", sorted(REFERENCE))
def test_starter_cell_passes_every_check(tmp_path, cell):
    """The generated envelopes of the reference robots pass fp-info --check's self-collision rule
    (links one or two joints apart never meet in sweeps, range corners and 20,000 random poses)."""
    loaded = load_cell(write_cell(tmp_path / "new", reference_spec(cell), REFERENCE[cell]))
    results = {r.name: r for r in check_cell(loaded)}
    assert all(r.ok for r in results.values()), [r.detail for r in results.values() if not r.ok]
    assert "no link meets its neighbours" in results["self-collision"].detail


ABB = {"offsets_deg": [0, 0, -90, 0, 0, 0]}
OTHER_ROBOTS = {  # §2b geometry, §4f ranges and speeds (accelerations not published: 1 × v per second)
    "IRB 4600-60/2.05": ((0.175, -0.175, 0, 0.495, 0.9, 0.96, 0.135), (-180, -90, -180, -400, -125, -400),
                         (180, 150, 75, 400, 120, 400), (175, 175, 175, 250, 250, 360)),
    "IRB 7600-150/3.50": ((0.41, -0.165, 0, 0.78, 1.075, 2.012, 0.25), (-180, -60, -180, -300, -100, -360),
                          (180, 85, 60, 300, 100, 360), (100, 60, 60, 100, 100, 190)),
}


@pytest.mark.parametrize("model", sorted(OTHER_ROBOTS))
def test_other_published_robots_pass_the_self_collision_check(tmp_path, model):
    """IRB 4600: axis 2 to +150° brings the upper arm down beside the pedestal (a narrower one is
    taken); IRB 7600: a forearm almost twice the upper arm."""
    geometry, lower, upper, velocity = OTHER_ROBOTS[model]
    data = {"model": model, "kinematics": {"type": "opw", **ABB, **dict(zip(
        ("a1_m", "a2_m", "b_m", "c1_m", "c2_m", "c3_m", "c4_m"), geometry))},
        "joints": [{"lower_deg": lo, "upper_deg": hi, "velocity_deg_s": v, "acceleration_deg_s2": v}
                   for lo, hi, v in zip(lower, upper, velocity)]}
    cell = load_cell(write_cell(tmp_path / "other", read_robot_spec(Fields(data, "robot.yaml")), "abb"))
    result = {r.name: r for r in check_cell(cell)}["self-collision"]
    assert result.ok, result.detail


def test_self_collision_check_sees_envelopes_without_clearance(tmp_path, monkeypatch):
    """The check above can fail: envelopes sized 5 cm into each other meet inside the ranges."""
    monkeypatch.setattr(opw_urdf, "CLEAR", -0.05)
    loaded = load_cell(write_cell(tmp_path / "tight", reference_spec("kr210-liner"), "kuka"))
    result = {r.name: r for r in check_cell(loaded)}["self-collision"]
    assert not result.ok and "collide at" in result.detail


def test_jerk_defaults_to_ten_times_acceleration(tmp_path):
    spec = reference_spec("kr210-liner")
    data = read_yaml(CELLS_DIR / "kr210-liner" / "cell.yaml")["robot"]
    for j in data["joints"]:
        del j["jerk_deg_s3"], j["assumption"]
    spec = read_robot_spec(Fields(data, "robot.yaml"))
    assert JERK_PER_S == 10.0
    assert np.allclose([j.jerk for j in spec.joints], [10 * j.acceleration for j in spec.joints])
    cell = load_cell(write_cell(tmp_path / "jerk", spec, "kuka"))
    assert np.allclose(cell.robot.limits.jerk, 10 * cell.robot.limits.acceleration, rtol=1e-9)
    assert any("jerk not published: 10 × acceleration" in a for a in cell.assumptions)


def test_urdf_comment_never_holds_a_double_dash(tmp_path):
    """XML forbids '--' in comments: a model name with one is written without it, and parses."""
    data = read_yaml(CELLS_DIR / "irb6700-mold" / "cell.yaml")["robot"]
    data["model"] = "ABB IRB 6700 -- test---unit-"
    text = urdf_text(read_robot_spec(Fields(data, "robot.yaml")))
    comments = [c.split("-->")[0] for c in text.split("<!--")[1:]]
    assert comments and not any("--" in c for c in comments)
    (tmp_path / "r.urdf").write_text(text)
    load_urdf(tmp_path / "r.urdf")


def test_joint_2_range_without_room_for_a_pedestal_is_refused():
    """IRB 2600-12/1.65 (§2b, §4f) with axis 2 at −155°: the upper arm swings down through axis 1."""
    data = {"model": "IRB 2600", "kinematics": {
        "type": "opw", "a1_m": 0.15, "a2_m": -0.115, "b_m": 0, "c1_m": 0.445, "c2_m": 0.7, "c3_m": 0.795,
        "c4_m": 0.085, "offsets_deg": [0, 0, -90, 0, 0, 0]},
        "joints": [{"lower_deg": lo, "upper_deg": hi, "velocity_deg_s": 175, "acceleration_deg_s2": 175}
                   for lo, hi in ((-180, 180), (-155, 95), (-155, 75), (-400, 400), (-120, 120), (-400, 400))]}
    spec = read_robot_spec(Fields(data, "robot.yaml"))
    with pytest.raises(ConfigError, match=r"inside the range of joint_2 the upper arm .* narrow the range of joint_2"):
        urdf_text(spec)


def run(*args):
    return CliRunner().invoke(main, ["new", *args])


KR210_OPTIONS = ["--robot", "opw", "--brand", "kuka", "--model", "KUKA KR 210 R2700-2",
                 "--opw", "a1=0.33,a2=-0.115,b=0,c1=0.645,c2=1.15,c3=1.22,c4=0.215",
                 "--offsets-deg", "0,-90,0,0,0,0", "--sign-corrections", "-1,1,1,-1,1,-1",
                 *sum((["--joint", j] for j in ("-185:185:116.79:113.6", "-140:-5:111.45:72.36",
                                                "-120:168:112:146.97", "-350:350:179:403.28",
                                                "-125:125:172:101.07", "endless:220:107.3:1073")), [])]


def test_cli_writes_a_cell_that_loads(tmp_path):
    r = run(str(tmp_path / "kr"), *KR210_OPTIONS)
    assert r.exit_code == 0, r.output
    assert "wrote cell.yaml, robot.urdf, positioner.urdf, part.stl" in r.output
    cell = load_cell(tmp_path / "kr")
    assert cell.controller.brand == "kuka" and cell.robot.limits.endless.tolist() == [False] * 5 + [True]
    assert np.isclose(np.degrees(cell.robot.limits.jerk[5]), 1073)
    spec = reference_spec("kr210-liner")
    assert max(fk_deviation(spec, tmp_path / "kr" / "robot.urdf")) < FK_TOL


def test_cli_spec_from_a_cell_yaml_and_urdf_only(tmp_path):
    r = run(str(tmp_path / "u"), "--robot", "opw", "--spec", str(CELLS_DIR / "irb6700-mold" / "cell.yaml"),
            "--urdf-only")
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in (tmp_path / "u").iterdir()) == ["robot.urdf"]


@pytest.mark.parametrize("args, code, message", [
    (["--opw", "a1=0.33,a2=-0.115,b=0,c1=0.645,c2=1.15,c3=1.22"], 2, "--opw: missing c4"),
    (["--opw", "a1=0.3,a9=1"], 2, "--opw: unknown key 'a9'"),
    (KR210_OPTIONS[6:8] + ["--joint", "1:2:3:4"], 2, "--joint: expected 6 (one per joint, base to flange), got 1"),
    (KR210_OPTIONS[:-2] + ["--joint", "10:-10:1:1"], 2, "command line: joints[5]: expected lower_deg < upper_deg"),
    (KR210_OPTIONS[:-2] + ["--joint", "1:2:x:1"], 2, "--joint 1:2:x:1: 'x' is not a number"),
    (KR210_OPTIONS[:10] + ["--sign-corrections", "1,1,2,1,1,1"] + KR210_OPTIONS[12:], 2,
     "kinematics.sign_corrections: expected +1 or -1 per joint"),
])
def test_cli_option_errors_are_one_line(tmp_path, args, code, message):
    r = run(str(tmp_path / "x"), "--robot", "opw", *args)
    assert r.exit_code == code, r.output
    assert message in r.output and len(r.output.strip().splitlines()) == 1


def test_cli_refuses_to_overwrite_and_names_a_bad_spec(tmp_path):
    assert run(str(tmp_path / "kr"), *KR210_OPTIONS).exit_code == 0
    r = run(str(tmp_path / "kr"), *KR210_OPTIONS)
    assert r.exit_code == 2 and "cell.yaml: exists; pass --force to overwrite it" in r.output
    assert run(str(tmp_path / "kr"), *KR210_OPTIONS, "--force").exit_code == 0
    bad = tmp_path / "bad.yaml"
    bad.write_text("model: x\nkinematics: {type: opw, a1_m: 0.3}\njoints: []\n")
    r = run(str(tmp_path / "y"), "--robot", "opw", "--spec", str(bad))
    assert r.exit_code == 3 and f"{bad}:kinematics.a2_m: missing (required)" in r.output


def test_the_two_sign_offset_sets_worked_example(tmp_path):
    """docs/cell-format.md: the KR 210 at KUKA HOME, described with the KUKA zero (reference cell:
    OPW signs/offsets, controller identity) and with the OPW zero (OPW identity, controller
    sign/offset): the same flange pose (§3e) and the same controller values."""
    home = np.radians([[0, -90, 90, 0, 0, 0]])
    kuka = reference_spec("kr210-liner")
    sign, offset = np.array([-1, 1, 1, -1, 1, -1]), np.radians([0, -90, 0, 0, 0, 0])
    data = read_yaml(CELLS_DIR / "kr210-liner" / "cell.yaml")["robot"]
    data["kinematics"].update(offsets_deg=[0] * 6, sign_corrections=[1] * 6)
    for j, s, o in zip(data["joints"], sign, np.degrees(offset)):  # model range = sign·(controller − offset)
        j["lower_deg"], j["upper_deg"] = sorted(s * (np.array([j["lower_deg"], j["upper_deg"]]) - o))
    zero = read_robot_spec(Fields(data, "robot.yaml"))
    q = sign * (home - offset)
    assert np.allclose(np.degrees(q), [[0, 0, 90, 0, 0, 0]])
    assert np.degrees(zero.joints[1].lower) == pytest.approx(-50) and np.degrees(zero.joints[1].upper) == 85
    (tmp_path / "zero.urdf").write_text(urdf_text(zero))
    T_zero = Chain.from_urdf_joints(chain_between(load_urdf(tmp_path / "zero.urdf"), "base_link", "tool0")).fk(q)
    assert np.allclose(T_zero, opw.fk(kuka.params, home), atol=1e-12)
    assert np.allclose(T_zero[0, :3, 3], [1.765, 0, 1.910])
    assert np.allclose(sign * q + offset, home)
