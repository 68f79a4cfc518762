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

from fpcell.core.errors import ArtefactError
from fpcell.io import Envelope, write_npz
from fpcell.io.npz import read_npz_digested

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
    try:
        ids = [str(v) for v in arrays["course_id"]]
        backwards = arrays.get("course_reversed", np.zeros(len(ids), bool))
        courses = tuple(CourseGraph(cid, *(arrays[f"c{c:03d}.{f}"] for f in COURSE_FIELDS), reversed=bool(r))
                        for c, (cid, r) in enumerate(zip(ids, backwards)))
        art = GraphArtefact(envelope, arrays["grid"], arrays["grid_shape"],
                            tuple(str(v) for v in arrays["status_names"]),
                            tuple(str(v) for v in arrays["pair_names"]), courses)
    except KeyError as e:
        raise ArtefactError(f"{path}: graph artefact lacks array {e.args[0]}; re-run fp-graph") from None
    m = len(art.grid)
    for c in art.courses:
        n = len(c.path_index)
        if c.frames.shape != (n, 4, 4) or c.q_R.shape[:2] != (n, m) or c.status.shape != c.q_R.shape[:3] or c.turns.shape != c.status.shape \
                or c.pair.shape != c.status.shape or c.counts.shape != (n, len(art.status_names)):
            raise ArtefactError(f"{path}: graph arrays of course {c.course_id} are inconsistent (corrupt); "
                                "re-run fp-graph")
    return art, digest
