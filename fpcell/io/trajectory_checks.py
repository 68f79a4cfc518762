"""What a plan or a traj artefact must hold beyond its data model (`fpcell.io.trajectory`), checked
against the cell it was made for when a later stage reads it: the cell's joints, knots laid out
as pieces (courses and the transits between them) of at least two knots, task indices that
number each course's task points, IK branches of the cell's robot, rigid task frames, positive
TCP speed caps. One ArtefactError (exit 4) naming the file and the member.
"""

import numpy as np

from fpcell.io.trajectory import TrajectoryArtefact
from fpcell.io.validate import Members


def check_trajectory(art: TrajectoryArtefact, name: str, cell, rerun: str, upstream: str,
                     required: tuple[str, ...] = ()) -> None:
    """Check `art` (read from `name`, made by stage `rerun` from the artefact whose digest is
    ``inputs[upstream]``) against `cell`. `required` names the point_data members the reader
    needs."""
    m = Members(name, rerun)
    m.field("inputs", art.envelope.inputs, upstream, str)
    if art.joint_names != cell.joint_names:
        raise m.fail("joint_names", f"{', '.join(art.joint_names)} are not the cell {cell.reference}'s joints "
                                    f"{', '.join(cell.joint_names)}")
    if not art.course_ids:
        raise m.fail("course_ids", "the trajectory has no course")
    n = art.knots.n
    c, task = art.course, art.task_index
    _pieces(m, c, len(art.course_ids))
    off = np.flatnonzero((c < 0) & (task >= 0))
    if off.size:
        raise m.fail("knots.task_index", f"transit knot {off[0]} has task index {task[off[0]]} (expected -1)")
    on = (c >= 0) & (task >= 0)
    points = np.bincount(c[on], minlength=len(art.course_ids))
    over = np.flatnonzero(task[on] >= points[c[on]])
    if over.size:
        k = np.flatnonzero(on)[over[0]]
        raise m.fail("knots.task_index", f"knot {k} has task index {task[k]}, its course "
                                         f"{art.course_ids[c[k]]} has {points[c[k]]} task points")
    pairs = c[on].astype(np.int64) * n + task[on]
    if len(np.unique(pairs)) != len(pairs):
        raise m.fail("knots.task_index", "a task point of a course occurs more than once")
    for key in required:
        if key not in art.point_data:
            raise m.fail(f"point_data.{key}", f"missing (written by an older {rerun.split()[-1]})")
    data = art.point_data
    if "branch" in data:
        branch = m.array("point_data.branch", data["branch"], "iu", (n,))
        m.within("point_data.branch", branch, 0, cell.robot.branches, f" (IK branches of {cell.reference})")
    if "T_part_task" in data:
        m.frames("point_data.T_part_task", m.array("point_data.T_part_task", data["T_part_task"], "f", (n, 4, 4)))
    if "tcp_speed_max" in data:  # of the interval into each knot: the lay-down cap along a course
        cap = m.array("point_data.tcp_speed_max", data["tcp_speed_max"], "f", (n,))
        m.finite("point_data.tcp_speed_max", cap, allow_inf=True)
        laid = np.r_[False, (c[1:] == c[:-1]) & (c[1:] >= 0)]
        if np.any(~np.isfinite(cap[laid])) or np.any(cap[1:] <= 0):
            raise m.fail("point_data.tcp_speed_max", "a TCP speed cap is not > 0 m/s (and finite along a course)")
    for key, lo, hi in (("node", -1, np.iinfo(np.int64).max), ("bottleneck", -1, len(cell.joint_names) + 1)):
        if key in data:
            m.within(f"point_data.{key}", m.array(f"point_data.{key}", data[key], "iu", (n,)), lo, hi)


def _pieces(m: Members, course: np.ndarray, count: int) -> None:
    """Knots laid out as runs: each course one run of ≥ 2 knots, every course present, transit
    runs (course −1) between them and, from and to HOME, first and last."""
    starts = np.flatnonzero(np.r_[True, course[1:] != course[:-1]])
    lengths = np.diff(np.r_[starts, len(course)])
    ids = course[starts]
    runs = ids[ids >= 0]
    if len(np.unique(runs)) != len(runs):
        k = next(int(v) for i, v in enumerate(runs) if v in runs[:i])
        raise m.fail("knots.course", f"course {k}'s knots are not one run")
    if len(runs) != count:
        raise m.fail("knots.course", f"{len(runs)} of the {count} courses have knots")
    short = np.flatnonzero((ids >= 0) & (lengths < 2))
    if short.size:
        raise m.fail("knots.course", f"course {ids[short[0]]} has {lengths[short[0]]} knot (a piece needs ≥ 2)")
