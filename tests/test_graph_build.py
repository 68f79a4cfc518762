"""fp-graph node evaluation: closure, limits, reachability, singularity and the infeasibility
report, on the reference cells (lazy collision mode; collision has its own tests)."""

import dataclasses

import numpy as np
import pytest
from click.testing import CliRunner

from fpcell.cam.pipeline import build_path
from fpcell.cell.model import load_cell
from fpcell.config import load_stage_config
from fpcell.core import se3
from fpcell.graph.artefact import read_graph, write_graph
from fpcell.graph.build import evaluate, flange_targets
from fpcell.graph.config import graph_config
from fpcell.graph.pipeline import build_graph
from fpcell.graph.status import Status
from fpcell.kinematics.singularity import opw_measures


@pytest.fixture(scope="module")
def liner():
    cell = load_cell("kr210-liner")
    section = load_stage_config("path", cell_process_file=cell.process_file,
                                overrides=["path.plies=[{name: h, method: helix, angle_deg: 45, circuits: 1}]"])
    path, _ = build_path(cell.part.mesh_file, cell.part.scale, section, "test", cell.digest)
    return cell, path


def lazy_config(cell, step_deg=5.0):
    section = load_stage_config("graph", cell_process_file=cell.process_file,
                                overrides=["graph.collision=lazy", f"graph.positioner=[{{step_deg: {step_deg}}}]"])
    return graph_config(section, cell, "test")


def test_closure_holds_for_every_admissible_node(liner):
    cell, path = liner
    cfg = lazy_config(cell)
    frames = path.frames[::10]
    nodes = evaluate(cell, cfg, frames, cfg.grid)
    ok = nodes.status == Status.UNCHECKED
    assert ok.sum() > 1000
    target = np.broadcast_to(flange_targets(cell, frames, cfg.grid)[:, :, None], ok.shape + (4, 4))[ok]
    dp, dr = se3.pose_error(cell.robot.fk(nodes.q_R[ok]), target)
    assert dp.max() < 1e-9 and dr.max() < 1e-9
    # and the TCP then sits on the task frame with Z into the part (task frame rotated by π about X)
    i, k, _ = np.nonzero(ok)
    T_world_tcp = cell.T_world_robot @ cell.robot.fk(nodes.q_R[ok]) @ cell.tool.T_flange_tcp
    from fpcell.graph.build import part_poses
    T_rbase_task = part_poses(cell, cfg.grid)[k] @ frames[i]
    T_world_task = cell.T_world_robot @ T_rbase_task
    assert np.allclose(T_world_tcp[:, :3, 3], T_world_task[:, :3, 3], atol=1e-9)
    assert np.allclose(T_world_tcp[:, :3, 2], -T_world_task[:, :3, 2], atol=1e-9)


def test_statuses_match_their_tests(liner):
    cell, path = liner
    cfg = lazy_config(cell)
    nodes = evaluate(cell, cfg, path.frames[::25], cfg.grid)
    lim = cell.robot.limits
    no_ik = nodes.status == Status.NO_IK
    assert np.isnan(nodes.q_R[no_ik]).any(axis=-1).all()
    jl = nodes.status == Status.JOINT_LIMIT
    assert (nodes.turns[jl] == 0).all() and (nodes.turns[nodes.status == Status.UNCHECKED] > 0).all()
    sing = nodes.status == Status.SINGULAR
    s = opw_measures(cell.robot.kinematics, nodes.q_R[sing])
    assert ((s.wrist < cfg.wrist_min) | (s.elbow < cfg.elbow_min) | (s.shoulder < cfg.shoulder_min)).all()
    ok = nodes.status == Status.UNCHECKED
    s = opw_measures(cell.robot.kinematics, nodes.q_R[ok])
    assert (s.wrist >= cfg.wrist_min).all() and (s.elbow >= cfg.elbow_min).all()
    # an admissible node's base value is in the limits for some turn variant: check the unshifted ones
    base_ok = (nodes.turns[ok] >> 13) & 1 == 1  # v = 13 is (0, 0, 0): no joint shifted (3 multi-turn joints)
    q = nodes.q_R[ok][base_ok]
    assert ((q >= lim.lower) & (q <= lim.upper)).all()


def test_tightened_joint_limit_marks_exactly_the_expected_nodes(liner):
    cell, path = liner
    cfg = lazy_config(cell)
    frames = path.frames[::25]
    before = evaluate(cell, cfg, frames, cfg.grid)
    lim = cell.robot.limits
    a5 = np.radians(60.0)
    tight = dataclasses.replace(lim, lower=np.where(np.arange(6) == 4, -a5, lim.lower),
                                upper=np.where(np.arange(6) == 4, a5, lim.upper))
    cell2 = dataclasses.replace(cell, robot=dataclasses.replace(cell.robot, limits=tight))
    after = evaluate(cell2, cfg, frames, cfg.grid)
    was_ok = before.status == Status.UNCHECKED
    outside = np.abs(before.q_R[..., 4]) > a5
    assert (after.status[was_ok & outside] == Status.JOINT_LIMIT).all()
    assert (after.status[was_ok & ~outside] == Status.UNCHECKED).all()
    assert (after.status[~was_ok] == before.status[~was_ok]).all()
    assert (was_ok & outside).sum() > 100


def test_unreachable_point_is_reported(liner, tmp_path):
    cell, path = liner
    frames = path.frames.copy()
    frames[7, :3, 3] += 10.0  # far out of reach
    moved = dataclasses.replace(path, frames=frames)
    section = load_stage_config("graph", cell_process_file=cell.process_file,
                                overrides=["graph.collision=lazy", "graph.positioner=[{step_deg: 10}]"])
    art, infeasible, _ = build_graph(moved, "sha256:" + "0" * 64, cell, section, "test")
    assert [(p.course_id, p.point, p.reason) for p in infeasible] == [(str(path.course_id[0]), 7, "NO_IK")]
    assert art.courses[0].counts[7, Status.NO_IK] == art.courses[0].status[7].size


def test_graph_round_trip(liner, tmp_path):
    cell, path = liner
    section = load_stage_config("graph", cell_process_file=cell.process_file,
                                overrides=["graph.collision=lazy", "graph.positioner=[{step_deg: 10}]"])
    art, _, _ = build_graph(path, "sha256:" + "0" * 64, cell, section, "test")
    write_graph(tmp_path / "g.npz", art)
    back = read_graph(tmp_path / "g.npz")
    assert back.envelope == art.envelope and np.array_equal(back.grid, art.grid)
    for a, b in zip(art.courses, back.courses):
        assert a.course_id == b.course_id
        for f in ("q_R", "status", "turns", "pair", "counts", "path_index"):
            assert np.array_equal(getattr(a, f), getattr(b, f), equal_nan=f == "q_R")


def test_both_directions_reverse_the_course(liner, tmp_path):
    cell, path = liner
    section = load_stage_config("graph", cell_process_file=cell.process_file,
                                overrides=["graph.collision=lazy", "graph.positioner=[{step_deg: 10}]",
                                           "graph.directions=both"])
    art, _, _ = build_graph(path, "sha256:" + "0" * 64, cell, section, "test")
    forward, backward = art.courses
    assert (forward.reversed, backward.reversed) == (False, True) and forward.course_id == backward.course_id
    assert np.array_equal(backward.path_index, forward.path_index[::-1])
    assert np.array_equal(backward.frames[:, :3, 3], forward.frames[::-1, :3, 3])
    # the head turned by π about the normal at every point: each admissible node reaches its frame
    ok = backward.status == Status.UNCHECKED
    assert ok.any(axis=(1, 2)).all()
    cfg = graph_config(section, cell, "test")
    target = np.broadcast_to(flange_targets(cell, backward.frames, cfg.grid)[:, :, None], ok.shape + (4, 4))[ok]
    dp, dr = se3.pose_error(cell.robot.fk(backward.q_R[ok].astype(float)), target)
    assert dp.max() < 1e-5 and dr.max() < 1e-5  # float32 joints
    head_x = (cell.robot.fk(backward.q_R[ok].astype(float)) @ cell.tool.T_flange_tcp)[:, :3, 0]
    forward_x = (cell.robot.fk(forward.q_R[::-1][ok].astype(float)) @ cell.tool.T_flange_tcp)[:, :3, 0]
    both = forward.status[::-1][ok] == Status.UNCHECKED
    assert np.allclose(head_x[both], -forward_x[both], atol=1e-5)  # the TCP's X turned round
    write_graph(tmp_path / "g.npz", art)
    assert [c.reversed for c in read_graph(tmp_path / "g.npz").courses] == [False, True]


def test_cli_infeasible_exit_5_no_output(tmp_path):
    from fpcell.cli.graph import main
    from fpcell.cli.path import main as fp_path
    r = CliRunner().invoke(fp_path, ["--cell", "planar-2r", "-o", str(tmp_path / "p.npz")])
    assert r.exit_code == 0, r.output
    # a singularity margin no configuration meets: every point is infeasible, SINGULAR dominates
    out = tmp_path / "g.npz"
    r = CliRunner().invoke(main, [str(tmp_path / "p.npz"), "--cell", "planar-2r", "-o", str(out),
                                  "--set", "graph.collision=lazy", "--set", "graph.positioner=[{step_deg: 30}]",
                                  "--set", "graph.singularity.planar_min=0.999"])
    assert r.exit_code == 5, r.output
    assert "no admissible node" in r.output and "SINGULAR" in r.output and not out.exists()
    r = CliRunner().invoke(main, [str(tmp_path / "p.npz"), "--cell", "planar-2r", "-o", str(out),
                                  "--set", "graph.collision=lazy", "--set", "graph.positioner=[{step_deg: 30}]",
                                  "--set", "graph.singularity.planar_min=0.999", "--allow-infeasible"])
    assert r.exit_code == 0 and out.exists()


def test_graph_config_errors():
    from fpcell.core.errors import ConfigError
    cell = load_cell("irb6700-mold")
    base = load_stage_config("graph", cell_process_file=cell.process_file)
    with pytest.raises(ConfigError, match="graph.positioner: expected 2 entries"):
        graph_config({**base, "positioner": [{"step_deg": 1.0}]}, cell, "x.yaml")
    with pytest.raises(ConfigError, match=r"graph.positioner\[0\].range_deg: range .* leaves the axis limits"):
        graph_config({**base, "positioner": [{"step_deg": 1.0, "range_deg": [-100, 0]}, {"step_deg": 5}]}, cell, "x")
    cfg = graph_config(base, cell, "x")
    assert cfg.grid.shape == (25 * 72, 2) and cfg.grid_shape == (25, 72)


@pytest.fixture(scope="module")
def liner_world(liner):
    from fpcell.cell.collision import CollisionWorld
    return CollisionWorld(liner[0])


def exact_config(cell, step_deg=10.0):
    section = load_stage_config("graph", cell_process_file=cell.process_file,
                                overrides=["graph.collision=exact", f"graph.positioner=[{{step_deg: {step_deg}}}]"])
    return graph_config(section, cell, "test")


def test_statuses_agree_with_brute_force_fcl(liner, liner_world):
    cell, path = liner
    cfg = exact_config(cell)
    frames = path.frames[::40]
    nodes = evaluate(cell, cfg, frames, cfg.grid, liner_world)
    passed = np.isin(nodes.status, (Status.OK, Status.COLLISION))  # nodes that reached the collision test
    i, k, b = np.nonzero(passed)
    brute = liner_world.check_exact(nodes.q_R[i, k, b], cfg.grid[k])
    assert np.array_equal(brute.collides, nodes.status[i, k, b] == Status.COLLISION)
    assert np.array_equal(brute.pair[brute.collides], nodes.pair[i, k, b][brute.collides])
    assert brute.collides.any() and (~brute.collides).any()


def test_planted_obstacle_changes_only_the_nodes_it_touches(liner, liner_world):
    from fpcell.cell.collision import CollisionWorld
    from fpcell.cell.shapes import Shape
    cell, path = liner
    cfg = exact_config(cell)
    frames = path.frames[::40]
    before = evaluate(cell, cfg, frames, cfg.grid, liner_world)
    # a ball in front of the robot, beside the liner
    ball = Shape("planted_ball", "sphere", (0.25,), se3.make_T(np.eye(3), [1.2, 0.9, 1.4]))
    cell2 = dataclasses.replace(cell, environment=cell.environment + (ball,))
    world2 = CollisionWorld(cell2)
    after = evaluate(cell2, cfg, frames, cfg.grid, world2)
    changed = before.status != after.status
    assert changed.any()
    assert (before.status[changed] == Status.OK).all() and (after.status[changed] == Status.COLLISION).all()
    names = world2.pair_names
    assert all("planted_ball" in names[p] for p in after.pair[changed])


def test_worker_processes_give_the_same_graph(liner):
    cell, path = liner
    section = load_stage_config("graph", cell_process_file=cell.process_file,
                                overrides=["graph.positioner=[{step_deg: 20}]"])
    one, _, _ = build_graph(path, "sha256:" + "0" * 64, cell, section, "test", jobs=1)
    two, _, _ = build_graph(path, "sha256:" + "0" * 64, cell, section, "test", jobs=2)
    for a, b in zip(one.courses, two.courses):
        for f in ("q_R", "status", "turns", "pair", "counts"):
            assert np.array_equal(getattr(a, f), getattr(b, f), equal_nan=f == "q_R")
    assert one.envelope == two.envelope
