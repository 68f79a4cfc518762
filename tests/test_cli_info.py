"""fp-info on cells and artefacts; exit codes and one-line errors without tracebacks."""

import json
import shutil

import numpy as np
import pytest
from click.testing import CliRunner

from fpcell.cell.model import CELLS_DIR
from fpcell.cli.info import main
from fpcell.io import Envelope, JointSeries, TrajectoryArtefact, write_npz, write_trajectory


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_cell_summary_and_checks():
    r = run("irb6700-mold", "--check")
    assert r.exit_code == 0, r.output
    assert "ABB IRB 6700" in r.output and "check ok   IK round trip" in r.output
    assert "check ok   self-collision" in r.output and "FAIL" not in r.output


def test_kr210_envelope_passes_the_self_collision_check():
    r = run("kr210-liner", "--check")
    assert r.exit_code == 0, r.output
    assert "KUKA KR 210 R2700-2" in r.output and "check ok   self-collision" in r.output and "FAIL" not in r.output


def test_cell_json():
    r = run(str(CELLS_DIR / "irb6700-mold" / "cell.yaml"), "--json", "--check")
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert data["kind"] == "cell" and data["controller"]["external_axes"] == ["eax_a", "eax_b"]
    assert all(c["ok"] for c in data["checks"])


def test_bad_cell_exit_3_one_line(tmp_path):
    d = tmp_path / "c"
    shutil.copytree(CELLS_DIR / "planar-2r", d)
    text = (d / "cell.yaml").read_text().replace("l1_m: 0.8", "l1_m: 0.9")
    (d / "cell.yaml").write_text(text)
    r = run(str(d))
    assert r.exit_code == 3
    assert r.output.count("\n") == 1 and "robot.kinematics: parameters disagree" in r.output
    assert "Traceback" not in r.output


def test_artefacts(tmp_path):
    env = Envelope.new("path", (1, 0), {"cell": "sha256:" + "0" * 64}, {"path": {}}, {"courses": 2})
    write_npz(tmp_path / "p.npz", env, {"frames": np.zeros((2, 4, 4))})
    r = run(str(tmp_path / "p.npz"), "--json")
    assert r.exit_code == 0, r.output
    info = json.loads(r.output)
    assert info["kind"] == "path" and info["arrays"]["frames"]["shape"] == [2, 4, 4]

    t = np.linspace(0.0, 2.0, 4)
    art = TrajectoryArtefact(Envelope.new("plan", (1, 0), {}, {}, {"cycle_s": 2.0}), ("j1", "e1"), ("c0",),
                             JointSeries(t, np.zeros((4, 2)), None, None), np.zeros(4, np.int32),
                             np.arange(4, dtype=np.int32), None, {})
    write_trajectory(tmp_path / "plan.mcap", art)
    r = run(str(tmp_path / "plan.mcap"))
    assert r.exit_code == 0, r.output
    assert "plan artefact" in r.output and "duration 2.000 s" in r.output


@pytest.mark.parametrize("content, code", [(b"garbage", 4), (b"PK\x03\x04broken", 4)])
def test_bad_artefacts_exit_4(tmp_path, content, code):
    p = tmp_path / "x.npz"
    p.write_bytes(content)
    r = run(str(p))
    assert r.exit_code == code and "Traceback" not in r.output and str(p) in r.output


def test_missing_file_exit_2(tmp_path):
    r = run(str(tmp_path / "none.npz"))
    assert r.exit_code == 2 and "no such file" in r.output


def test_cell_by_name_from_the_cells_folder(tmp_path, monkeypatch):
    shutil.copytree(CELLS_DIR / "planar-2r", tmp_path / "mine")
    monkeypatch.setenv("FPCELL_CELLS", str(tmp_path))
    r = run("mine", "--json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.output)["directory"] == str(tmp_path / "mine")
