"""fp-path end to end: reference cells against golden outputs, bad input refused with one line
and no output file, determinism."""

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from click.testing import CliRunner

from fpcell.cam.artefact import read_path
from fpcell.cli.path import main

GOLDEN = Path(__file__).parent / "golden"
CELLS = ("planar-2r", "irb6700-mold", "kr210-liner")


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def golden_view(art) -> dict:
    """What the golden files pin: the summary and 200 task frames spread over all courses (1e-6)."""
    pick = np.unique(np.linspace(0, len(art.frames) - 1, 200).round().astype(int))
    return {"summary": art.envelope.summary,
            "frames": np.round(art.frames[pick, :3, :], 6).tolist(),
            "course_id": art.course_id.tolist()}


@pytest.fixture(scope="module")
def reference_paths(tmp_path_factory):
    out = {}
    d = tmp_path_factory.mktemp("paths")
    for cell in CELLS:
        r = run("--cell", cell, "-o", d / f"{cell}.npz")
        assert r.exit_code == 0, r.output
        out[cell] = d / f"{cell}.npz"
    return out


@pytest.mark.parametrize("cell", CELLS)
def test_reference_cells_match_golden(reference_paths, cell):
    art = read_path(reference_paths[cell])
    got = golden_view(art)
    want = json.loads((GOLDEN / f"{cell}.path.json").read_text())
    assert got["course_id"] == want["course_id"]
    assert np.allclose(got["frames"], want["frames"], atol=2e-6)
    assert got["summary"] == want["summary"]


@pytest.mark.parametrize("cell", CELLS)
def test_frames_orthonormal_right_handed(reference_paths, cell):
    R = read_path(reference_paths[cell]).frames[:, :3, :3]
    assert np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max() < 1e-12
    assert np.abs(np.linalg.det(R) - 1.0).max() < 1e-12


def test_deterministic_bytes(tmp_path, reference_paths):
    run("--cell", "irb6700-mold", "-o", tmp_path / "again.npz")
    assert (tmp_path / "again.npz").read_bytes() == reference_paths["irb6700-mold"].read_bytes()


def test_planar_benchmark_course_has_100_points(reference_paths):
    art = read_path(reference_paths["planar-2r"])
    assert art.n_courses == 1 and len(art.frames) == 100 and bool(art.course_closed[0])


def test_default_config_just_works(tmp_path):
    plate = trimesh.creation.box([1.0, 0.6, 0.02])
    plate.export(tmp_path / "plate.stl")
    r = run(tmp_path / "plate.stl", "-o", tmp_path / "p.npz", "--set", "path.region.max_angle_deg=30", "--json")
    assert r.exit_code == 0, r.output
    s = json.loads(r.output)
    # planes at k × 50.8 mm across the 0.6 m plate: k = -5 … 5
    assert s["total_courses"] == 11 and s["plies"][0]["method"] == "plane"


def _write(tmp_path, name, content):
    p = tmp_path / name
    p.write_bytes(content)
    return p


def box_mesh(tmp_path, scale=1.0, name="box.stl"):
    m = trimesh.creation.box([1.0, 0.5, 0.1])
    m.apply_scale(scale)
    m.export(tmp_path / name)
    return tmp_path / name


@pytest.mark.parametrize("make, args, code, message", [
    (lambda d: d / "missing.stl", [], 3, "mesh file not found"),
    (lambda d: _write(d, "empty.stl", b""), [], 3, "is empty"),
    (lambda d: _write(d, "junk.stl", b"solid x\nthis is not an stl\n"), [], 3, "mesh"),
    (lambda d: box_mesh(d, 1200.0), [], 3, "looks like a units mistake"),
    (lambda d: box_mesh(d), ["--set", "path.point_spacing_mm=0"], 2, "path.point_spacing_mm: expected a number > 0"),
    (lambda d: box_mesh(d), ["--set", "path.course_width_mm=-5"], 2,
     "path.course_width_mm: expected a number >= 1 and <= 2000 mm, got -5"),
    (lambda d: box_mesh(d), ["--set", "path.plies=[{name: a, method: plane, angle_deg: 0, offsets_m: [5.0]}]"],
     3, "path.plies[a]: no course on the part"),
    (lambda d: box_mesh(d), ["--set", "path.plies=[{name: a, method: spiral, angle_deg: 0}]"], 2,
     "path.plies[0].method: expected one of"),
    (lambda d: box_mesh(d), ["--set", "path.plies=[{name: a, method: plane, angle_deg: 0, circuits: 3}]"], 2,
     "path.plies[0].circuits: not a parameter of method 'plane'"),
    (lambda d: _write(d, "box.xyz", b"0 0 0\n"), [], 3, "unsupported mesh format"),
])
def test_bad_input_one_line_no_output(tmp_path, make, args, code, message):
    part = make(tmp_path)
    out = tmp_path / "out.npz"
    r = run(part, "-o", out, *args)
    assert r.exit_code == code, r.output
    assert message in r.output and "Traceback" not in r.output
    assert r.output.strip().count("\n") == 0
    assert not out.exists()


def test_non_manifold_and_flipped_faces(tmp_path):
    m = trimesh.creation.box([1.0, 0.5, 0.1])
    faces = m.faces.copy()
    faces[0] = faces[0][::-1]  # one face wound the other way
    trimesh.Trimesh(m.vertices, faces, process=False).export(tmp_path / "flip.stl")
    r = run(tmp_path / "flip.stl", "-o", tmp_path / "o.npz")
    assert r.exit_code == 3 and "orientation is inconsistent" in r.output
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float) * 0.5
    f = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])  # edge 0-1 shared by three triangles
    trimesh.Trimesh(v, f, process=False).export(tmp_path / "nm.stl")
    r = run(tmp_path / "nm.stl", "-o", tmp_path / "o.npz")
    assert r.exit_code == 3 and "non-manifold" in r.output
