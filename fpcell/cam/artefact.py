"""The path artefact (kind "path"): every course's task frames in the part frame, with per-point
analytics, as a deterministic .npz. Points of all courses are concatenated; course c owns rows
``course_start[c]:course_start[c + 1]``."""

from dataclasses import dataclass

import numpy as np

from fpcell.core.errors import ArtefactError
from fpcell.io import Envelope, write_npz
from fpcell.io.npz import read_npz_digested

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
    missing = [k for k in POINT_ARRAYS + COURSE_ARRAYS + PLY_ARRAYS if k not in arrays]
    if missing:
        raise ArtefactError(f"{path}: path artefact lacks arrays {', '.join(missing)}; re-run fp-path")
    art = PathArtefact(envelope, **{k: arrays[k] for k in POINT_ARRAYS + COURSE_ARRAYS + PLY_ARRAYS})
    n, c = len(art.frames), art.n_courses
    ok = (art.frames.shape == (n, 4, 4) and all(len(getattr(art, k)) == n for k in POINT_ARRAYS)
          and len(art.course_start) == c + 1 and art.course_start[0] == 0 and art.course_start[-1] == n
          and np.all(np.diff(art.course_start) > 0)
          and all(len(getattr(art, k)) == c for k in COURSE_ARRAYS[1:])
          and np.all((art.course_ply >= 0) & (art.course_ply < len(art.ply_name))))
    if not ok:
        raise ArtefactError(f"{path}: path artefact arrays are inconsistent (corrupt); re-run fp-path")
    return art, digest
