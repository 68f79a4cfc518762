"""fp-plan end to end on the planar-2r cell (the seed's benchmark size): every algorithm plans
the contour; the motion respects its limits and hits every task frame; cycle times are ordered
velocity ≤ exact ≤ paper; infeasibility and lazy collision checking."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from fpcell.cam.artefact import read_path
from fpcell.cell.collision import CollisionWorld
from fpcell.cell.model import load_cell
from fpcell.cli.graph import main as fp_graph
from fpcell.cli.path import main as fp_path
from fpcell.cli.plan import main as fp_plan
from fpcell.graph.build import flange_targets
from fpcell.io import read_trajectory


def invoke(cmd, *args):
    r = CliRunner().invoke(cmd, [str(a) for a in args])
    return r


@pytest.fixture(scope="module")
def planar(tmp_path_factory):
    d = tmp_path_factory.mktemp("planar")
    assert invoke(fp_path, "--cell", "planar-2r", "-o", d / "path.npz").exit_code == 0
    r = invoke(fp_graph, d / "path.npz", "--cell", "planar-2r", "-o", d / "graph.npz")
    assert r.exit_code == 0, r.output
    r = invoke(fp_graph, d / "path.npz", "--cell", "planar-2r", "-o", d / "lazy.npz", "--set", "graph.collision=lazy")
    assert r.exit_code == 0, r.output
    return d


def plan(d, name, *sets, graph="graph.npz"):
    out = d / f"{name}.mcap"
    args = [d / graph, "-o", out, "--json"]
    for s in sets:
        args += ["--set", s]
    r = invoke(fp_plan, *args)
    return r, out


@pytest.mark.parametrize("algorithm", ["velocity", "paper", "exact"])
def test_motion_within_limits_and_on_the_path(planar, algorithm):
    r, out = plan(planar, algorithm, f"plan.algorithm={algorithm}")
    assert r.exit_code == 0, r.output
    cell = load_cell("planar-2r")
    art = read_trajectory(out, "plan", 1)
    t, q = art.knots.t, art.knots.q
    vmax = np.concatenate([cell.robot.limits.velocity, cell.positioner.limits.velocity])
    speed = np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None]
    assert (speed <= vmax * (1 + 1e-9)).all()
    frames = read_path(planar / "path.npz").frames[art.task_index]
    np.testing.assert_array_equal(art.point_data["T_part_task"], frames)  # the plan carries its task frames
    target = flange_targets(cell, frames, q[:, None, 2:])[:, 0]
    dp = np.linalg.norm(cell.robot.fk(q[:, :2])[:, :3, 3] - target[:, :3, 3], axis=1)
    assert dp.max() < 1e-9  # every knot puts the TCP on its task point (planar: position only)
    L = np.linalg.norm(np.diff(frames[:, :3, 3], axis=0), axis=1)
    assert (L / np.diff(t) <= 0.5 * (1 + 1e-9)).all()  # lay-down speed ≤ 500 mm/s


def test_cycle_times_are_ordered(planar):
    times = {}
    for a in ("velocity", "paper", "exact"):
        r, _ = plan(planar, f"order-{a}", f"plan.algorithm={a}")
        assert r.exit_code == 0, r.output
        times[a] = json.loads(r.output)["total_time_s"]
    assert times["velocity"] <= times["exact"] + 1e-9 <= times["paper"] + 2e-9, times


def test_infeasible_course_exit_5(planar):
    r, out = plan(planar, "tight", "plan.max_step_deg.positioner=0.01", "plan.refine=[]")
    assert r.exit_code == 5 and not out.exists()
    # the positioner cannot move: the path lives while the robot alone follows the contour
    assert "contour/000: every path dies at task point" in r.output and "(window)" in r.output


def test_lazy_graph_gives_a_collision_free_plan(planar):
    r, out = plan(planar, "lazy", graph="lazy.npz")
    assert r.exit_code == 0, r.output
    report = json.loads(r.output)
    assert report["courses"][0]["lazy_rounds"] >= 1
    cell = load_cell("planar-2r")
    q = read_trajectory(out, "plan", 1).knots.q
    world = CollisionWorld(cell)
    mids = 0.5 * (q[1:] + q[:-1])
    for sample in (q, mids):
        assert not world.check_exact(sample[:, :2], sample[:, 2:]).collides.any()


def test_plan_bytes_deterministic(planar):
    _, a = plan(planar, "det-a", "plan.algorithm=paper")
    _, b = plan(planar, "det-b", "plan.algorithm=paper")
    assert a.read_bytes() == b.read_bytes()


def test_stage_two_stays_inside_the_sampled_range(tmp_path):
    """A tilt sampled over [0, 60]° with its optimum at 0°: stage II's band around it stays inside
    the range (it went to −5°, inside the mechanical limits but outside what the user allowed)."""
    d = tmp_path
    r = invoke(fp_path, "--cell", "irb6700-mold", "-o", d / "path.npz", "--set",
               "path.plies=[{name: ply_0, method: plane, angle_deg: 0}]")
    assert r.exit_code == 0, r.output
    r = invoke(fp_graph, d / "path.npz", "--cell", "irb6700-mold", "-o", d / "graph.npz", "--set",
               "graph.courses=[ply_0/006]", "--set", "graph.collision=lazy", "--set",
               "graph.positioner=[{axis: axis_1, step_deg: 5, range_deg: [0, 60]}, {axis: axis_2, step_deg: 5}]")
    assert r.exit_code == 0, r.output
    r = invoke(fp_plan, d / "graph.npz", "-o", d / "plan.mcap")
    assert r.exit_code == 0, r.output
    tilt = np.degrees(read_trajectory(d / "plan.mcap", "plan", 1).knots.q[:, 6])
    assert tilt.min() >= -1e-9 and tilt.max() <= 60 + 1e-9
    assert tilt.min() < 1.0  # the optimum is at the range's edge: the test bites
