"""The path artefact (kind "path"): every course's task frames in the part frame, with per-point
analytics, as a deterministic .npz. Points of all courses are concatenated; course c owns rows
``course_start[c]:course_start[c + 1]``."""

from dataclasses import dataclass

import numpy as np

from fpcell.core.digest import digest_file
from fpcell.core.errors import ArtefactError
from fpcell.io import Envelope, write_npz
from fpcell.io.atomic import display_name
from fpcell.io.npz import read_npz_digested
from fpcell.io.validate import Members

KIND = "path"
SCHEMA = (1, 0)
POINT_ARRAYS = ("frames", "s", "geodesic_curvature", "normal_curvature", "angle_deviation")
COURSE_ARRAYS = ("course_start", "course_id", "course_ply", "course_closed")
PLY_ARRAYS = ("ply_name", "ply_method", "ply_angle")


@dataclass(frozen=True)
class PathArtefact:
    """Frames (N, 4, 4) T_part_task; s (N,) m from the course start; curvatures (N,) 1/m;
    angle_deviation (N,) rad; course_start (C+1,); course_id (C,) str; course_ply (C,) index
    into the plies; course_closed (C,) bool; ply_name, ply_method (P,) str, ply_angle (P,) rad."""

    envelope: Envelope
    frames: np.ndarray
    s: np.ndarray
    geodesic_curvature: np.ndarray
    normal_curvature: np.ndarray
    angle_deviation: np.ndarray
    course_start: np.ndarray
    course_id: np.ndarray
    course_ply: np.ndarray
    course_closed: np.ndarray
    ply_name: np.ndarray
    ply_method: np.ndarray
    ply_angle: np.ndarray

    @property
    def n_courses(self) -> int:
        return len(self.course_id)

    def course(self, c: int) -> slice:
        """Rows of course c in the point arrays."""
        return slice(int(self.course_start[c]), int(self.course_start[c + 1]))

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: getattr(self, k) for k in POINT_ARRAYS + COURSE_ARRAYS + PLY_ARRAYS}


def write_path(path, art: PathArtefact) -> None:
    """Atomically write the artefact ("-" = stdout)."""
    write_npz(path, art.envelope, art.arrays())


def read_path(path) -> PathArtefact:
    """Read and check a path artefact; one-line ArtefactError if it is of another kind or inconsistent."""
    return read_path_digested(path)[0]


def read_path_digested(path) -> tuple[PathArtefact, str]:
    """``read_path`` and the digest of the bytes read (one read, so stdin works too)."""
    envelope, arrays, digest = read_npz_digested(path, KIND, SCHEMA[0])
    m = Members(display_name(path), "fp-path")
    frames = arrays.get("frames")
    m.frames("frames", frames)
    n = len(frames)
    for key in POINT_ARRAYS[1:]:
        m.finite(key, m.array(key, arrays.get(key), "f", (n,)))
    course_id = arrays.get("course_id")
    ids = m.unique_ids("course_id", course_id)
    c = len(ids)
    if c == 0:
        raise m.fail("course_id", "the path has no course")
    start = m.array("course_start", arrays.get("course_start"), "iu", (c + 1,))
    if start[0] != 0 or start[-1] != n:
        raise m.fail("course_start", f"runs from {start[0]} to {start[-1]}, not from 0 to the {n} frames")
    m.increasing("course_start", start)
    plies = m.unique_ids("ply_name", arrays.get("ply_name"))
    m.array("ply_method", arrays.get("ply_method"), "U", (len(plies),))
    m.finite("ply_angle", m.array("ply_angle", arrays.get("ply_angle"), "f", (len(plies),)))
    m.within("course_ply", m.array("course_ply", arrays.get("course_ply"), "iu", (c,)), 0, len(plies), " (plies)")
    m.array("course_closed", arrays.get("course_closed"), "b", (c,))
    m.field("inputs", envelope.inputs, "part", str)
    art = PathArtefact(envelope, **{k: arrays[k] for k in POINT_ARRAYS + COURSE_ARRAYS + PLY_ARRAYS})
    return art, digest


def check_path_cell(art: PathArtefact, path, cell) -> None:
    """Refuse a path made on another part than `cell`'s (ArtefactError): its recorded part digest
    must be the cell's part mesh. A path is in the part's frame and depends on nothing else of the
    cell (its own config is recorded with it), so a cell whose robot, positioner or process.yaml
    changed keeps its paths; the later artefacts record the whole cell's digest."""
    part = digest_file(cell.part.mesh_file)
    if art.envelope.inputs.get("part") != part:
        raise ArtefactError(f"{display_name(path)}: inputs.part: the path was made on another part than "
                            f"{cell.reference}'s {cell.part.mesh_file.name} (part digest differs); "
                            f"re-run fp-path --cell {cell.reference}")
