"""Trajectory artefact: the joint motion handed from fp-plan to fp-smooth to fp-post.

Pure data model with validation; the file format lives in :mod:`fpcell.io.trajectory_mcap`.
Arrays are copied on construction and made read-only, so an artefact cannot change after
it was checked.
"""

from dataclasses import dataclass, field

import numpy as np

from fpcell.io.envelope import Envelope

_INT32 = np.iinfo(np.int32)


@dataclass(frozen=True, eq=False)
class JointSeries:
    """Joint values over time, J joints (robot joints then positioner axes).

    t: (n,) s, float64, finite, strictly increasing, n >= 1.
    q: (n, J) joint values, rad (revolute) or m (prismatic).
    qd: (n, J) velocities, rad/s or m/s, or None if not given.
    qdd: (n, J) accelerations, rad/s^2 or m/s^2, or None if not given.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray | None = None
    qdd: np.ndarray | None = None

    def __post_init__(self):
        t = _frozen_float(self.t, "t")
        if t.ndim != 1 or t.size == 0:
            raise ValueError(f"t must have shape (n,) with n >= 1, got {t.shape}")
        if np.any(np.diff(t) <= 0):
            raise ValueError("t must be strictly increasing")
        object.__setattr__(self, "t", t)
        q = _frozen_float(self.q, "q")
        if q.ndim != 2 or q.shape[0] != t.size or q.shape[1] == 0:
            raise ValueError(f"q must have shape ({t.size}, J) with J >= 1, got {q.shape}")
        object.__setattr__(self, "q", q)
        for name in ("qd", "qdd"):
            value = getattr(self, name)
            if value is not None:
                value = _frozen_float(value, name)
                if value.shape != q.shape:
                    raise ValueError(f"{name} must have the shape of q {q.shape}, got {value.shape}")
                object.__setattr__(self, name, value)

    @property
    def n(self) -> int:
        """Number of time points."""
        return self.t.size

    @property
    def J(self) -> int:
        """Number of joints."""
        return self.q.shape[1]


@dataclass(frozen=True, eq=False)
class TrajectoryArtefact:
    """A robot + positioner motion through the task points of the fiber courses.

    envelope: provenance; its kind tells a plan from a smoothed trajectory.
    joint_names: J names, robot joints then positioner axes.
    course_ids: ids of the fiber courses, indexed by `course`.
    knots: the planned points (n of them).
    course: (n,) int32 index into course_ids, -1 for a transit point.
    task_index: (n,) int32 task-point index within its course, -1 if not a task point.
    samples: dense samples of the executable motion, or None.
    point_data: extra named arrays (per knot or otherwise, e.g. IK branch, TCP path);
        any dtype but Python objects.
    """

    envelope: Envelope
    joint_names: tuple[str, ...]
    course_ids: tuple[str, ...]
    knots: JointSeries
    course: np.ndarray
    task_index: np.ndarray
    samples: JointSeries | None = None
    point_data: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.envelope, Envelope):
            raise ValueError(f"envelope must be an Envelope, got {type(self.envelope).__name__}")
        object.__setattr__(self, "joint_names", _names(self.joint_names, "joint_names"))
        object.__setattr__(self, "course_ids", _names(self.course_ids, "course_ids"))
        n, J = self.knots.n, self.knots.J
        if len(self.joint_names) != J:
            raise ValueError(f"{len(self.joint_names)} joint_names for {J} joints")
        if self.samples is not None and self.samples.J != J:
            raise ValueError(f"samples have {self.samples.J} joints, knots {J}")
        course = _frozen_index(self.course, n, "course")
        if np.any(course < -1) or np.any(course >= len(self.course_ids)):
            raise ValueError(f"course values must lie in [-1, {len(self.course_ids)})")
        object.__setattr__(self, "course", course)
        task_index = _frozen_index(self.task_index, n, "task_index")
        if np.any(task_index < -1):
            raise ValueError("task_index values must be >= -1")
        object.__setattr__(self, "task_index", task_index)
        if not isinstance(self.point_data, dict) or not all(
            isinstance(k, str) and isinstance(v, np.ndarray) for k, v in self.point_data.items()
        ):
            raise ValueError("point_data must be a dict of str -> numpy.ndarray")
        object.__setattr__(self, "point_data", dict(self.point_data))


def _frozen_float(value, name: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric array: {exc}") from None
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    array.setflags(write=False)
    return array


def _frozen_index(value, n: int, name: str) -> np.ndarray:
    array = np.array(value)
    if array.shape != (n,) or array.dtype.kind not in "iu":
        raise ValueError(f"{name} must be an integer array of shape ({n},), got {array.dtype} {array.shape}")
    if array.size and (array.min() < _INT32.min or array.max() > _INT32.max):
        raise ValueError(f"{name} values must fit in int32")
    array = array.astype(np.int32)
    array.setflags(write=False)
    return array


def _names(value, name: str) -> tuple[str, ...]:
    names = tuple(value)
    if not all(isinstance(s, str) and s for s in names) or len(set(names)) != len(names):
        raise ValueError(f"{name} must be unique non-empty strings, got {names!r}")
    return names
