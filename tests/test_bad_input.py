"""Bad input that never crashes (issue 15): bad part meshes, bad config files, values outside a
key's documented range and settings whose work would exceed the caps (fpcell.core.worksize) all
end in one line naming the file or layer, the key and the fix — exit 2 for a ``--set`` value, 3
for a file or a work-size refusal — with no traceback and no output file, through the real CLI."""

import re
from pathlib import Path

import numpy as np
import pytest
import trimesh
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from fpcell.cam.config import path_config
from fpcell.cell.model import load_cell
from fpcell.cli.graph import main as fp_graph
from fpcell.cli.path import main as fp_path
from fpcell.cli.plan import main as fp_plan
from fpcell.cli.smooth import main as fp_smooth
from fpcell.config import stage_section
from fpcell.config.loader import DEFAULTS_PATH, parse, read_yaml
from fpcell.core.errors import UsageError
from fpcell.graph.config import graph_config
from fpcell.motion.config import smooth_config
from fpcell.plan.config import plan_config
from fpcell.post.config import post_config
from fpcell.transit.config import transit_config
from quick_chain import planar_chain

PLANAR = load_cell("planar-2r")


def invoke(cmd, *args):
    return CliRunner().invoke(cmd, [str(a) for a in args])


def refused(r, code: int, *texts: str) -> str:
    """The one stderr line of a refusal with exit ``code`` containing every text."""
    assert r.exit_code == code, r.output
    assert "Traceback" not in r.output and "internal error" not in r.output
    line = r.output.strip()
    assert "\n" not in line and line.count(": error: ") == 1, line
    for text in texts:
        assert text in line, line
    return line


@pytest.fixture(scope="module")
def planar(tmp_path_factory):
    """A quick planar-2r path, graph and plan (``quick_chain``)."""
    return planar_chain(tmp_path_factory.mktemp("bad-input"))


# --- part meshes -------------------------------------------------------------------------------

def _obj(path: Path, vertices, faces) -> Path:
    path.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in vertices)
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces))
    return path


def _file(path: Path, content: bytes) -> Path:
    path.write_bytes(content)
    return path


def _box_with(value: float, stl: bool, d: Path) -> Path:
    box = trimesh.creation.box([1.0, 0.5, 0.1])
    v = box.vertices.copy()
    v[3, 1] = value
    if stl:
        trimesh.Trimesh(v, box.faces, process=False).export(d / "bad.stl")
        return d / "bad.stl"
    return _obj(d / "bad.obj", v, box.faces)


def _zero_area(d: Path) -> Path:
    v = np.array([[0, 0, 0], [0.5, 0, 0], [1.0, 0, 0], [0, 0.5, 0]], float)
    trimesh.Trimesh(v, [[0, 1, 2], [0, 2, 1], [3, 3, 0]], process=False).export(d / "flat.stl")
    return d / "flat.stl"


@pytest.mark.parametrize("make, message", [
    (_zero_area, "all 3 triangles have zero area"),
    (lambda d: _box_with(np.nan, False, d),
     "1 of 8 vertices have non-finite coordinates (NaN or inf; the first is vertex 3)"),
    (lambda d: _box_with(np.inf, False, d), "1 of 8 vertices have non-finite coordinates"),
    (lambda d: _box_with(-np.inf, True, d), "vertices have non-finite coordinates"),
    (lambda d: _obj(d / "points.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], []), "the mesh has no triangles"),
    (lambda d: _file(d / "empty.stl", b""), "the mesh file is empty"),
])
def test_bad_meshes(tmp_path, make, message):
    part = make(tmp_path)
    out = tmp_path / "path.npz"
    line = refused(invoke(fp_path, part, "-o", out), 3, message)
    assert str(part.name) in line
    assert not out.exists()


# --- config files ------------------------------------------------------------------------------

@pytest.mark.parametrize("content, message", [
    ("path: {point_spacing_mm: 10}  # café\n".encode("latin-1"), "not UTF-8 text (byte 0xe9 at offset 35)"),
    (bytes(range(256)), "not UTF-8 text (byte 0x80 at offset 128)"),
    (b"path: {point_spacing_mm: 10}\x00\n", "not valid YAML (unacceptable character #x0000: special characters are "
                                           "not allowed in \"<unicode string>\", position 28)"),
    (b"path: {point_spacing_mm: [10}\n", "line 1: not valid YAML"),
    (b"- path\n- graph\n", "expected a mapping of sections at the top level, got list"),
    (b"path: " + b"[" * 5000 + b"]" * 5000, "not valid YAML (nested too deeply)"),
    (b"pth: {point_spacing_mm: 5}\n", "unknown section 'pth' (known sections: graph, path, plan, post, smooth, "
                                      "transit); did you mean 'path'?"),
    (b"plan: {lazy_max_round: 5}\n", "plan.lazy_max_round: unknown key (known keys: "),
    (b"transit: {retract_mm: fast}\n", "transit.retract_mm: expected a number (e.g. 50.0), got 'fast'"),
    (b"path: {point_spacing_mm: 2000}\n", "path.point_spacing_mm: expected a number > 0 and <= 1000 mm, got 2000"),
])
def test_bad_config_files(tmp_path, content, message):
    """fp-path reads only the path section, yet a mistake anywhere in the file is refused."""
    user = tmp_path / "user.yaml"
    user.write_bytes(content)
    out = tmp_path / "path.npz"
    line = refused(invoke(fp_path, "--cell", "planar-2r", "--config", user, "-o", out), 3, message)
    assert str(user) in line
    assert not out.exists()


def test_deep_set_value():
    r = invoke(fp_path, "--cell", "planar-2r", "-o", "never.npz", "--set", "path.plies=" + "[" * 5000 + "]" * 5000)
    refused(r, 2, "path.plies: expected a list (e.g. ")


def test_unknown_key_names_the_closest():
    r = invoke(fp_path, "--cell", "planar-2r", "-o", "never.npz", "--set", "path.point_spacing=5")
    refused(r, 2, "--set path.point_spacing=5: path.point_spacing: unknown key", "did you mean 'point_spacing_mm'?")


def test_yaml_1_2_numbers():
    """``1e3`` (PyYAML's YAML 1.1 reads it as a string) is the number 1000; a quoted one stays text."""
    assert parse("[1e3, 2E-5, -1.5e+2, .5e1, 1_000e0, 10, 1.0]") == [1000.0, 2e-5, -150.0, 5.0, 1000.0, 10, 1.0]
    assert parse("['1e3', 1e, e3, 1e3x]") == ["1e3", "1e", "e3", "1e3x"]


def test_1e3_through_the_cli(tmp_path, planar):
    user = tmp_path / "user.yaml"
    user.write_text("path: {point_spacing_mm: 159e-1}\n")  # = 15.9, the planar cell's own
    out = tmp_path / "path.npz"
    r = invoke(fp_path, "--cell", "planar-2r", "--config", user, "-o", out)
    assert r.exit_code == 0, r.output
    assert out.read_bytes() == (planar / "path.npz").read_bytes()
    r = invoke(fp_plan, planar / "graph.npz", "-o", tmp_path / "plan.mcap", "--set", "plan.algorithm=velocity",
               "--set", "plan.refine=[]", "--set", "plan.lazy_max_rounds=1e2", "--set", "transit.max_replans=3e1")
    assert r.exit_code == 0, r.output


# --- values outside their range, through the CLI -------------------------------------------------

@pytest.mark.parametrize("args, message", [
    (["--set", "path.point_spacing_mm=2000", "--set", "path.chord_tolerance_mm=1000"],
     "--set path.point_spacing_mm=2000: path.point_spacing_mm: expected a number > 0 and <= 1000 mm, got 2000"),
    (["--set", "path.course_width_mm=0.001"], "path.course_width_mm: expected a number >= 1 and <= 2000 mm"),
    (["--set", "path.plies=[{name: a, method: plane, angle_deg: 0, offsets_m: [.nan]}]"],
     "path.plies[0].offsets_m: expected a non-empty list of plane offsets from -20 to 20 m"),
    (["--set", "path.plies=[{name: a, method: geodesic, angle_deg: 0, count: 2.5}]"],
     "path.plies[0].count: expected an integer from 1 to 100000, got 2.5"),
])
def test_path_values_out_of_range(tmp_path, args, message):
    out = tmp_path / "path.npz"
    refused(invoke(fp_path, "--cell", "planar-2r", "-o", out, *args), 2, message)
    assert not out.exists()


def test_coarsest_spacing_still_gives_a_loop(tmp_path):
    """At the largest spacing the closed contour keeps 3 points (it had 1, and the coverage crashed)."""
    r = invoke(fp_path, "--cell", "planar-2r", "-o", tmp_path / "path.npz", "--set", "path.point_spacing_mm=1000",
               "--set", "path.chord_tolerance_mm=1000", "--json")
    assert r.exit_code == 0, r.output
    assert '"total_points": 3' in r.output


@pytest.mark.parametrize("args, code, message", [
    (["--set", "plan.lazy_max_rounds=1.5"], 2, "plan.lazy_max_rounds: expected an integer from 1 to 10000, got 1.5"),
    (["--set", "plan.lazy_max_rounds=0"], 2, "plan.lazy_max_rounds: expected an integer from 1 to 10000, got 0"),
    # the graph has one course, so no transit is planned: its keys are checked all the same
    (["--set", "transit.retract_mm=0"], 2, "--set transit.retract_mm=0: transit.retract_mm: expected a number >= 1 "
                                           "and <= 1000 mm, got 0"),
    (["--set", "plan.refine=[{step_deg: 1e-320, band_deg: 5}]"], 3, "samples per axis) gives inf positioner samples"),
    (["--set", "transit.max_replans=2.5"], 2, "transit.max_replans: expected an integer from 0 to 1000, got 2.5"),
    (["--set", "plan.refine=[{step_deg: 0.0001, band_deg: 5}]"], 3,
     "plan.refine[0]: band_deg 5 / step_deg 0.0001 (100,001 samples per axis) × 100 task points × 2 IK branches "
     "gives 20,000,200 nodes in the band of one course; at most 20,000,000 are allowed: raise step_deg"),
    (["--set", "plan.refine=[{step_deg: 0.0001, band_deg: 20}]"], 3,
     "gives 400,001 positioner samples per task point; at most 200,000 are allowed"),
])
def test_plan_values(tmp_path, planar, args, code, message):
    out = tmp_path / "plan.mcap"
    refused(invoke(fp_plan, planar / "graph.npz", "-o", out, *args), code, message)
    assert not out.exists()


@pytest.mark.parametrize("text, message", [
    ("plan: {lazy_max_rounds: 1.5}", "plan.lazy_max_rounds: expected an integer from 1 to 10000, got 1.5"),
    ("transit: {joint_step_deg: 0}", "transit.joint_step_deg: expected a number >= 0.01 and <= 45 deg, got 0"),
])
def test_plan_values_in_a_file(tmp_path, planar, text, message):
    user = tmp_path / "user.yaml"
    user.write_text(text)
    out = tmp_path / "plan.mcap"
    refused(invoke(fp_plan, planar / "graph.npz", "-o", out, "--config", user), 3, f"{user}:{message}")
    assert not out.exists()


# --- work-size refusals: immediate, before anything is allocated ---------------------------------

def test_task_points_cap(tmp_path):
    out = tmp_path / "path.npz"
    refused(invoke(fp_path, "--cell", "planar-2r", "-o", out, "--set", "path.point_spacing_mm=1e-5"), 3,
            "--set path.point_spacing_mm=1e-5: path.point_spacing_mm = 1e-05 mm on 1.587 m of courses",
            "task points; at most 1,000,000 are allowed: raise path.point_spacing_mm")
    assert not out.exists()


@pytest.mark.parametrize("positioner, message", [
    ("[{step_deg: 0.0001}]", "--set graph.positioner=[{step_deg: 0.0001}]: graph.positioner[0].step_deg = 0.0001 deg "
                             "(3,600,000 samples) gives 3,600,000 positioner samples per task point; at most 200,000 "
                             "are allowed: raise step_deg or narrow range_deg"),
    ("[{step_deg: 1e-300}]", "graph.positioner[0].step_deg = 1e-300 deg (3.6e+302 samples) gives 3.6e+302 positioner"),
    ("[{step_deg: 1e-320}]", "(inf samples) gives inf positioner samples per task point"),
])
def test_positioner_samples_cap(tmp_path, planar, positioner, message):
    out = tmp_path / "graph.npz"
    refused(invoke(fp_graph, planar / "path.npz", "--cell", "planar-2r", "-o", out,
                   "--set", f"graph.positioner={positioner}"), 3, message)
    assert not out.exists()


def test_graph_nodes_cap(tmp_path):
    path = tmp_path / "path.npz"
    assert invoke(fp_path, "--cell", "planar-2r", "-o", path, "--set", "path.point_spacing_mm=0.5").exit_code == 0
    out = tmp_path / "graph.npz"
    refused(invoke(fp_graph, path, "--cell", "planar-2r", "-o", out, "--set", "graph.positioner=[{step_deg: 0.002}]"),
            3, "180,000 positioner samples per task point (graph.positioner) × 3,174 task points",
            "× 2 IK branches gives 1,142,640,000 nodes; at most 200,000,000 are allowed")
    assert not out.exists()


@pytest.mark.parametrize("args, code, message", [
    (["--set", "smooth.verify.sample_period_s=1e-9"], 3,
     "smooth.verify.sample_period_s = 1e-09 s over at least 3.14"),
    (["--set", "smooth.timing.min_interval_s=1", "--set", "smooth.verify.sample_period_s=1e-5"], 3,
     "over at least 99 s of motion (99 knot intervals, each at least smooth.timing.min_interval_s = 1 s) gives "
     "9,900,000 dense verification samples; at most 5,000,000 are allowed"),
    (["--set", "smooth.timing.min_interval_s=100"], 2,
     "smooth.timing.min_interval_s: expected a number > 0 and <= 1 s, got 100"),
    (["--set", "smooth.timing.basis_spacing=[30, 1.5]"], 2, "smooth.timing.basis_spacing: expected a non-empty list"),
])
def test_smooth_values(tmp_path, planar, args, code, message):
    out = tmp_path / "traj.mcap"
    refused(invoke(fp_smooth, planar / "plan.mcap", "-o", out, *args), code, message)
    assert not out.exists()


# --- every documented range is the enforced one --------------------------------------------------

RANGE = re.compile(r"(integers?\s)?([\[(])(-?[\d.e]+), (-?[\d.e]+)([\])])")
READERS = {
    "path": path_config, "plan": plan_config, "smooth": smooth_config, "post": post_config,
    "transit": transit_config, "graph": lambda section, source: graph_config(section, PLANAR, source),
}
# keys bounded by another key too: that one is set so that any value in the documented range passes
PARTNERS = {
    "path.region.min_angle_deg": "path.region.max_angle_deg=180",
    "path.region.max_angle_deg": "path.region.min_angle_deg=0",
    "plan.lay_down_speed_mm_s.min": "plan.lay_down_speed_mm_s.max=10000",
    "plan.lay_down_speed_mm_s.max": "plan.lay_down_speed_mm_s.min=0",
    "post.segment_s": "post.min_segment_s=0.004",
    "post.min_segment_s": "post.segment_s=10",
    "transit.retract_mm": "transit.retract_step_mm=0.1",
    "transit.retract_step_mm": "transit.retract_mm=1000",
    "transit.min_cell_mm": "transit.max_cell_mm=10000",
    "transit.max_cell_mm": "transit.min_cell_mm=10",
}


def documented_ranges() -> dict[str, tuple]:
    """Key → (integer, low, low included, high, high included) from the comments of configs/default.yaml
    (scalar keys with their value on their own line)."""
    out, stack = {}, []
    for line in DEFAULTS_PATH.read_text().splitlines():
        m = re.match(r"^( *)([a-z_]+):(.*)$", line)
        if not m:
            continue
        depth = len(m[1]) // 2
        stack[depth:] = [m[2]]
        value, _, comment = m[3].partition("#")
        r = RANGE.search(comment)
        if value.strip() and value.strip()[0] not in "{[" and r:
            out[".".join(stack)] = (bool(r[1]), float(r[3]), r[2] == "[", float(r[4]), r[5] == "]")
    return out


RANGES = documented_ranges()


def test_every_numeric_key_has_a_documented_range():
    def leaves(data, where):
        for key, value in data.items():
            if isinstance(value, dict):
                yield from leaves(value, f"{where}.{key}")
            elif isinstance(value, (int, float)) and not isinstance(value, bool):
                yield f"{where}.{key}"

    defaults = read_yaml(DEFAULTS_PATH)
    numeric = {k for s, data in defaults.items() for k in leaves(data, s)}
    inline = {"transit.heuristic.k_r", "transit.heuristic.k_d", "post.krl.machine_def"} | {
        f"post.signals.{e}.krl" for e in ("feed", "cut", "clamp", "heater", "compaction")} | {
        f"post.decimals.{k}" for k in ("joint", "position", "quaternion", "angle", "time")}
    assert numeric - inline <= set(RANGES), sorted(numeric - inline - set(RANGES))
    assert len(RANGES) >= 40


def accepts(key: str, value) -> bool:
    section = key.split(".")[0]
    overrides = [f"{key}={value!r}"] + ([PARTNERS[key]] if key in PARTNERS else [])
    data, sources = stage_section(section, None, PLANAR, overrides)
    try:
        READERS[section](data, sources)
    except UsageError as e:
        assert str(e).startswith(f"--set {key}={value!r}: {key}: expected "), str(e)
        return False
    return True


@pytest.mark.parametrize("key", sorted(RANGES))
@settings(max_examples=10, deadline=None)
@given(data=st.data())
def test_documented_range_is_enforced(key, data):
    """Any value inside a key's documented range is accepted, any outside refused with the range
    in the message; the ends as the brackets say; a count only as an integer."""
    integer, lo, lo_in, hi, hi_in = RANGES[key]
    assert accepts(key, int(lo) if integer else lo) == lo_in
    assert accepts(key, int(hi) if integer else hi) == hi_in
    if integer:
        inside = data.draw(st.integers(int(lo) + (not lo_in), int(hi) - (not hi_in)))
        assert accepts(key, inside)
        assert not accepts(key, inside + 0.5)
        outside = data.draw(st.one_of(st.integers(int(hi) + 1, int(hi) + 10**6),
                                      st.integers(int(lo) - 10**6, int(lo) - 1)))
    else:
        inside = data.draw(st.floats(lo, hi, exclude_min=not lo_in, exclude_max=not hi_in))
        assert accepts(key, inside)
        width = hi - lo
        outside = data.draw(st.one_of(st.floats(hi, hi + 10 * width, exclude_min=True),
                                      st.floats(lo - 10 * width, lo, exclude_max=True)))
    assert not accepts(key, outside)
