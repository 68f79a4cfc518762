"""The graph artefact (kind "graph"): per course, every node's joints, status, turn-variant mask
and colliding pair, plus the positioner grid and the per-point build report, as a .npz.

Arrays: ``grid`` (m, nP) rad (the last axis fastest; ``grid_shape`` (nP,)), ``status_names``,
``pair_names``, ``course_id`` (C,) str, and per course c (prefix ``c{c:03d}.``): ``path_index``
(n,) row of each task point in the path artefact, ``frames`` (n, 4, 4) its task frames
T_part_task (what fp-plan's stage II regenerates nodes from), ``q_R`` (n, m, B, J) float32 rad (NaN where
there is no IK solution or none inside the joint limits), ``status`` (n, m, B) uint8, ``turns`` (n, m, B) uint32, ``pair``
(n, m, B) int16, ``counts`` (n, S) int32 nodes per status. ``course_reversed`` (C,) bool marks a
course laid against the path's direction (``graph.directions: both``; schema 1.1, absent = all
False): its task points in reverse order, each frame turned by π about its Z (``reversed_course``).
"""

from dataclasses import dataclass

import numpy as np

from fpcell.cell.model import Cell, artefact_cell
from fpcell.core.errors import ConfigError
from fpcell.graph.config import graph_config
from fpcell.graph.status import ADMISSIBLE, STATUS_NAMES
from fpcell.io import Envelope, write_npz
from fpcell.io.atomic import display_name
from fpcell.io.npz import read_npz_digested
from fpcell.io.validate import Members

KIND = "graph"
SCHEMA = (1, 1)
COURSE_FIELDS = ("path_index", "frames", "q_R", "status", "turns", "pair", "counts")


@dataclass(frozen=True)
class CourseGraph:
    """One course's nodes; shapes as in the module docstring."""

    course_id: str
    path_index: np.ndarray
    frames: np.ndarray
    q_R: np.ndarray
    status: np.ndarray
    turns: np.ndarray
    pair: np.ndarray
    counts: np.ndarray
    reversed: bool = False


@dataclass(frozen=True)
class GraphArtefact:
    envelope: Envelope
    grid: np.ndarray
    grid_shape: np.ndarray
    status_names: tuple[str, ...]
    pair_names: tuple[str, ...]
    courses: tuple[CourseGraph, ...]


def write_graph(path, art: GraphArtefact) -> None:
    arrays = {"grid": art.grid, "grid_shape": np.asarray(art.grid_shape, dtype=np.int64),
              "status_names": np.array(art.status_names, dtype=str),
              "pair_names": np.array(art.pair_names, dtype=str),
              "course_id": np.array([c.course_id for c in art.courses], dtype=str),
              "course_reversed": np.array([c.reversed for c in art.courses], dtype=bool)}
    for c, course in enumerate(art.courses):
        for field in COURSE_FIELDS:
            arrays[f"c{c:03d}.{field}"] = getattr(course, field)
    write_npz(path, art.envelope, arrays)


def read_graph(path) -> GraphArtefact:
    """Read and check a graph artefact; one-line ArtefactError if it is of another kind or inconsistent."""
    return read_graph_digested(path)[0]


def read_graph_digested(path) -> tuple[GraphArtefact, str]:
    """``read_graph`` and the digest of the bytes read (one read, so stdin works too)."""
    envelope, arrays, digest = read_npz_digested(path, KIND, SCHEMA[0])
    m = Members(display_name(path), "fp-graph")
    grid = m.array("grid", arrays.get("grid"), "f", (None, None))
    m.finite("grid", grid)
    size, axes = grid.shape
    dims = m.array("grid_shape", arrays.get("grid_shape"), "iu", (axes,))
    if size == 0 or np.any(dims < 1) or int(np.prod(dims)) != size:
        raise m.fail("grid_shape", f"{dims.tolist()} does not lay out the grid's {size} positioner samples")
    status_names = m.unique_ids("status_names", arrays.get("status_names"))
    if status_names != STATUS_NAMES:
        raise m.fail("status_names", f"{list(status_names)} are not the node statuses {list(STATUS_NAMES)}")
    pair_names = m.unique_ids("pair_names", arrays.get("pair_names"))
    ids = m.array("course_id", arrays.get("course_id"), "U", (None,))
    if len(ids) == 0:
        raise m.fail("course_id", "the graph has no course")
    backwards = m.array("course_reversed", arrays.get("course_reversed", np.zeros(len(ids), bool)), "b", (len(ids),))
    m.unique_ids("course_id", np.array([f"{i} reversed" if r else str(i) for i, r in zip(ids, backwards)]))
    courses = tuple(_course(m, f"c{c:03d}.", arrays, str(cid), bool(r), size, len(pair_names))
                    for c, (cid, r) in enumerate(zip(ids, backwards)))
    branches = {c.q_R.shape[2:] for c in courses}
    if len(branches) > 1:
        raise m.fail("c001.q_R" if len(courses) > 1 else "c000.q_R", "courses have different branch or joint counts")
    m.field("summary", envelope.summary, "cell", str)
    m.field("inputs", envelope.inputs, "path", str)
    m.field("config", envelope.config, "graph", dict)
    return GraphArtefact(envelope, grid, dims, status_names, pair_names, courses), digest


def _course(m: Members, prefix: str, arrays: dict, cid: str, backwards: bool, size: int, pairs: int) -> CourseGraph:
    """One course's members checked: shapes, dtypes, index ranges, frames, joints of admissible nodes."""
    path_index = m.array(prefix + "path_index", arrays.get(prefix + "path_index"), "iu", (None,))
    n = len(path_index)
    if n == 0:
        raise m.fail(prefix + "path_index", "the course has no task point")
    m.within(prefix + "path_index", path_index, 0, n, " (the course's task points)")
    if len(np.unique(path_index)) != n:
        raise m.fail(prefix + "path_index", "a task point occurs more than once")
    m.frames(prefix + "frames", arrays.get(prefix + "frames"))
    if len(arrays[prefix + "frames"]) != n:
        raise m.fail(prefix + "frames", f"{len(arrays[prefix + 'frames'])} frames for {n} task points")
    q_R = m.array(prefix + "q_R", arrays.get(prefix + "q_R"), "f", (n, size, None, None))
    nodes = q_R.shape[:3]
    status = m.array(prefix + "status", arrays.get(prefix + "status"), "u", nodes)
    m.within(prefix + "status", status, 0, len(STATUS_NAMES), " (status_names)")
    m.finite(prefix + "q_R", q_R[np.isin(status, ADMISSIBLE)])
    m.finite(prefix + "q_R", q_R, allow_nan=True)
    turns = m.array(prefix + "turns", arrays.get(prefix + "turns"), "u", nodes)
    pair = m.array(prefix + "pair", arrays.get(prefix + "pair"), "i", nodes)
    m.within(prefix + "pair", pair, -1, pairs, " (pair_names; -1 = none)")
    counts = m.array(prefix + "counts", arrays.get(prefix + "counts"), "iu", (n, len(STATUS_NAMES)))
    S = len(STATUS_NAMES)
    found = np.bincount((np.arange(n)[:, None] * S + status.reshape(n, -1)).ravel(), minlength=n * S).reshape(n, S)
    wrong = np.flatnonzero(np.any(counts != found, axis=1))
    if wrong.size:
        raise m.fail(prefix + "counts", f"the status counts of task point {wrong[0]} are not those of its nodes")
    return CourseGraph(cid, path_index, arrays[prefix + "frames"], q_R, status, turns, pair, counts, backwards)


def graph_cell(art: GraphArtefact, path, override: str | None = None) -> Cell:
    """The cell the graph was made for (`artefact_cell`, ``override`` = ``--cell``), its joints and
    IK branches checked against the graph's nodes and its recorded graph config against the cell
    (ArtefactError)."""
    name = display_name(path)
    cell = artefact_cell(name, art.envelope, "fp-graph", override)
    m = Members(name, "fp-graph")
    _, _, B, J = art.courses[0].q_R.shape
    if (B, J) != (cell.robot.branches, len(cell.robot.limits.names)):
        raise m.fail("c000.q_R", f"{B} IK branches of {J} joints, the cell {cell.reference} has "
                                 f"{cell.robot.branches} of {len(cell.robot.limits.names)}")
    if art.grid.shape[1] != len(cell.positioner.limits.names):
        raise m.fail("grid", f"{art.grid.shape[1]} positioner axes, the cell {cell.reference} has "
                             f"{len(cell.positioner.limits.names)}")
    try:
        graph_config(art.envelope.config["graph"], cell, "config.graph")
    except ConfigError as e:
        raise m.fail("config.graph", str(e)) from None
    return cell
