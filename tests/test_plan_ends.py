"""Where a blocked course end could be freed (fpcell.plan.ends) and how fp-plan says so."""

import dataclasses

import numpy as np
import pytest
from click.testing import CliRunner

from fpcell.cam.artefact import read_path
from fpcell.cell.collision import CollisionWorld
from fpcell.cell.model import load_cell
from fpcell.cli.path import main as fp_path
from fpcell.config import stage_section
from fpcell.graph.config import graph_config
from fpcell.plan.ends import SEARCH_STEP, free_end_ranges
from fpcell.plan.layered import PlanResult
from fpcell.plan.pipeline import Clearance, Stats, _lift_note
from fpcell.transit.retract import lift_clearance


@pytest.fixture(scope="module")
def mold(tmp_path_factory):
    """The mold cell, its world and graph config, and the first task frame of a plane course."""
    d = tmp_path_factory.mktemp("ends")
    r = CliRunner().invoke(fp_path, ["--cell", "irb6700-mold", "-o", str(d / "path.npz"),
                                     "--set", "path.plies=[{name: p, method: plane, angle_deg: 0}]"])
    assert r.exit_code == 0, r.output
    cell = load_cell("irb6700-mold")
    gcfg = graph_config(stage_section("graph", None, cell)[0], cell, "graph")
    return cell, CollisionWorld(cell), gcfg, read_path(d / "path.npz").frames[0]


def test_free_ranges_hold_free_lifts_and_stay_in_the_limits(mold):
    cell, world, gcfg, frame = mold
    free = free_end_ranges(cell, gcfg, frame, world, 0.05, 0.005)
    assert free is not None and tuple(name for name, *_ in free) == cell.positioner.limits.names
    lim = cell.positioner.limits
    for (name, lo, hi), lower, upper in zip(free, lim.lower, lim.upper):
        assert max(lower, -np.pi) - 1e-9 <= lo <= hi <= min(upper, np.pi) + 1e-9, name
    # the tilt at the reported lowest value, turn swept: some configuration there has a free lift
    from fpcell.graph.build import evaluate
    from fpcell.graph.status import Status
    from fpcell.plan.course import node_joints
    turn = np.arange(-np.pi, np.pi, SEARCH_STEP)
    grid = np.stack([np.full(len(turn), free[0][1]), turn], axis=1)
    nodes = evaluate(cell, dataclasses.replace(gcfg, collision="exact"), frame[None], grid, world)
    k, b = np.nonzero(nodes.status[0] == Status.OK)
    q = np.hstack([node_joints(cell, nodes.q_R[0, k, b]), grid[k]])
    assert any(r is None for r in lift_clearance(cell, world, q, 0.05, 0.005))


def test_no_free_range_when_no_lift_can_be_made(mold):
    cell, world, gcfg, frame = mold
    assert free_end_ranges(cell, gcfg, frame, world, 5.0, 0.5) is None  # 5 m: beyond the arm's reach


def test_the_note_names_the_free_range_and_the_sampled_one(mold):
    cell, world, gcfg, frame = mold
    narrow = dataclasses.replace(gcfg, axis_ranges=((np.radians(80), np.radians(90)), gcfg.axis_ranges[1]))
    stats = Stats(stages=[], lift_blocked={"start": {"robot:link_4/0 vs part:mold.stl": 12}, "end": {}})
    dead = PlanResult(False, np.zeros(0, np.int64), -1, np.zeros(0), np.inf, 0, {}, np.inf)
    frames = np.stack([frame, frame])
    note = _lift_note(stats, dead, cell, narrow, frames, world, Clearance(0.05, 0.005))
    assert note.startswith("12 configurations at the course start dropped: their approach is blocked "
                           "(most often robot:link_4/0 vs part:mold.stl, 12 times); free approaches exist with axis_1 ")
    assert "sampled now: 80…90°, any): set the positioner's range_deg to include them" in note
    hopeless = _lift_note(stats, dead, cell, narrow, frames, world, Clearance(5.0, 0.5))
    assert "no positioner value over the axes' whole ranges frees it" in hopeless
