"""Dense verification of a retimed course (always on in fp-smooth), and of the joined timeline.

``verify_course``: the piece is sampled every ``period`` s (and at every knot). At each sample: joint
positions, velocities, accelerations and jerks within the cell's limits; the TCP, in the part
frame, against the course between the two task points around it — position off the chord
(the course polyline), orientation off the task frame interpolated at the closest point (slerp);
the TCP speed relative to the part (lay-down speed on a course, approach speed on a retract or
approach: a cap per knot interval); and, if asked, collision of every robot,
head and positioner shape. Everything found is reported with time, joint and value.

``verify_timeline``: the pieces joined into one trajectory, sampled every ``period`` s from its
start, plus both sides of every join: the joint limits again, and the jerk across each pair of
consecutive samples as the finite difference of the acceleration. Where the acceleration is
continuous that difference is the mean of the jerk over the pair, so it is within the limit
whenever the jerk is (no discretisation allowance); an acceleration step at a join shows as
step / period.
"""

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from fpcell.cell.model import Cell
from fpcell.core import se3
from fpcell.graph.build import T_TASK_TCP, part_poses
from fpcell.motion.spline import CubicSpline

LIMIT_RTOL = 1e-9         # a derivative violates when |x| > limit·(1 + LIMIT_RTOL)
POSITION_ATOL = 1e-9      # rad: a position violates when outside [lower − a, upper + a]
SPEED_RTOL = 1e-3         # the lay-down speed is a finite difference over one sample period
MAX_LISTED = 20           # violations listed per course (all are counted)
QUANTITIES = ("position", "velocity", "acceleration", "jerk")
PER_S = ("", "/s", "/s²", "/s³")  # unit suffix of each quantity
TCP_UNITS = {"path": (1e3, "mm"), "angle": (np.degrees(1.0), "deg"), "TCP speed": (1e3, "mm/s")}


@dataclass(frozen=True)
class Violation:
    """One failed check at time ``t`` (s, course time): ``what`` is a quantity of QUANTITIES,
    ``path``, ``angle``, ``TCP speed`` or ``collision``; ``joint`` names the joint (or the
    colliding pair; ``linear``: a prismatic joint); ``value`` and ``limit`` in SI units (rad,
    m, m/s …). ``describe`` gives them in the units of the config and cell keys (mm, deg,
    deg/s … ; mm, mm/s … for a prismatic joint)."""

    t: float
    what: str
    joint: str
    value: float
    limit: float
    linear: bool = False
    note: str = ""  # how the value was found, if not at one sample (e.g. a finite difference)

    def describe(self) -> str:
        if self.what == "collision":
            return f"t = {self.t:.3f} s: collision {self.joint}"
        if self.what in QUANTITIES:
            scale, unit = (1e3, "mm") if self.linear else (np.degrees(1.0), "deg")
            unit += PER_S[QUANTITIES.index(self.what)]
        else:
            scale, unit = TCP_UNITS[self.what]
        note = f" ({self.note})" if self.note else ""
        return (f"t = {self.t:.3f} s: {self.joint} {self.what} {self.value * scale:.6g} {unit} "
                f"beyond {self.limit * scale:.6g} {unit}{note}")


@dataclass(frozen=True)
class Samples:
    """Dense samples of a course: t (m,) s; q, qd, qdd, jerk (m, J) in rad/s^k; tcp (m, 7) the
    TCP in the part frame, position m then quaternion w, x, y, z."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    jerk: np.ndarray
    tcp: np.ndarray


@dataclass(frozen=True)
class Verification:
    """Result of ``verify_course``: counts per check, the first MAX_LISTED violations, the
    largest path (m) and angle (rad; None for a planar arm, which follows positions only)
    departures, the largest TCP speed (m/s) and the indices of the colliding samples and of those
    off the course by more than the path or angle tolerance."""

    samples: Samples
    counts: dict = field(default_factory=dict)
    listed: tuple[Violation, ...] = ()
    max_path_deviation: float = 0.0
    max_angle_deviation: float | None = None
    max_tcp_speed: float = 0.0
    collision_samples: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    off_path_samples: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def violations(self) -> int:
        return int(sum(self.counts.values()))


def sample_times(t0: float, t1: float, knots: np.ndarray, period: float) -> np.ndarray:
    """Times (m,) s every ``period`` from t0, plus t1 and every knot time."""
    return np.union1d(np.arange(t0, t1, period), np.concatenate([knots, [t1]]))


def tcp_in_part(cell: Cell, q: np.ndarray) -> np.ndarray:
    """T_part_tcp (m, 4, 4) of joint states q (m, J), robot joints then positioner axes."""
    n_r = len(cell.robot.limits.names)
    T_rbase_flange = cell.robot.fk(q[:, :n_r])
    return se3.inv(part_poses(cell, q[:, n_r:])) @ T_rbase_flange @ cell.tool.T_flange_tcp


def verify_course(cell: Cell, spline: CubicSpline, frames: np.ndarray, period: float, path_tolerance: float,
                  angle_tolerance: float, speed_cap, world=None) -> Verification:
    """Check a course's spline (its knots ``knot_t`` on the task frames (n, 4, 4)) on dense samples.

    path_tolerance: m; angle_tolerance: rad; speed_cap: m/s, one or (n − 1,) per knot interval
    (inf = none); world: a CollisionWorld, or None.
    """
    knots = spline.knot_t  # the task points' times (a `fit_at_rest` spline has virtual knots too)
    t = sample_times(spline.t[0], spline.t[-1], spline.t, period)
    q, qd, qdd, jerk = (spline.evaluate(t, k) for k in range(4))
    T_tcp = tcp_in_part(cell, q)
    tcp = np.concatenate([T_tcp[:, :3, 3], se3.quat_wxyz_from_R(T_tcp[:, :3, :3])], axis=1)
    samples = Samples(t, q, qd, qdd, jerk, tcp)
    found = _joint_violations(cell, t, (q, qd, qdd, jerk))

    path_dev, angle_dev = _path_deviation(t, knots, T_tcp, frames @ T_TASK_TCP)
    planar = cell.robot.kinematics_type == "planar2r"
    found["path"] = _scalar_violations(t, path_dev, path_tolerance, "path", "TCP")
    found["angle"] = [] if planar else _scalar_violations(t, angle_dev, angle_tolerance, "angle", "TCP")
    speed = np.linalg.norm(np.diff(T_tcp[:, :3, 3], axis=0), axis=1) / np.diff(t)
    interval = np.clip(np.searchsorted(knots, t[1:], side="right") - 1, 0, len(knots) - 2)
    cap = np.broadcast_to(np.asarray(speed_cap, dtype=float), (len(knots) - 1,))[interval]
    found["TCP speed"] = [Violation(float(t[i + 1]), "TCP speed", "TCP", float(speed[i]), float(cap[i]))
                          for i in np.flatnonzero(speed > cap * (1 + SPEED_RTOL))]
    colliding = np.zeros(0, dtype=np.int64)
    if world is not None:
        n_r = len(cell.robot.limits.names)
        res = world.check_motion(q[:, :n_r], q[:, n_r:])
        found["collision"] = [Violation(float(t[i]), "collision", res.pair_names[res.pair[i]], 1.0, 0.0)
                              for i in np.flatnonzero(res.collides)]
        colliding = np.flatnonzero(res.collides)
    listed = sorted((v for vs in found.values() for v in vs), key=lambda v: v.t)[:MAX_LISTED]
    off_path = np.flatnonzero((path_dev > path_tolerance) | (~planar & (angle_dev > angle_tolerance)))
    return Verification(samples, {k: len(v) for k, v in found.items()}, tuple(listed),
                        float(path_dev.max()), None if planar else float(angle_dev.max()),
                        float(speed.max()) if speed.size else 0.0, colliding, off_path)


def _cell_limits(cell: Cell):
    """(lower, upper, velocity, acceleration, jerk) limits (J,) and linear (J,) bool: robot then positioner."""
    r, p = cell.robot.limits, cell.positioner.limits
    values = tuple(np.concatenate([getattr(r, k), getattr(p, k)])
                   for k in ("lower", "upper", "velocity", "acceleration", "jerk"))
    kinds = cell.robot.chain.joint_types + cell.positioner.chain.joint_types
    linear = np.array([kind == "prismatic" for kind in kinds])
    return values, linear


def _joint_violations(cell: Cell, t: np.ndarray, values) -> dict[str, list]:
    """Samples at times t (N,) whose q, qd, qdd or jerk (each (N, J)) leave the cell's limits."""
    (lower, upper, *derivative_limits), linear = _cell_limits(cell)
    names = cell.joint_names
    found: dict[str, list] = {}

    def flag(what: str, bad: np.ndarray, x: np.ndarray, limits: np.ndarray) -> None:
        """Violations where bad (N, J); limits (J,) or per sample (N, J)."""
        rows, cols = np.nonzero(bad)
        limits = np.broadcast_to(limits, x.shape)
        found[what] = [Violation(float(t[i]), what, names[j], float(x[i, j]), float(limits[i, j]), bool(linear[j]))
                       for i, j in zip(rows, cols)]

    q = values[0]
    flag("position", (q < lower - POSITION_ATOL) | (q > upper + POSITION_ATOL), q, np.where(q < lower, lower, upper))
    for what, x, limit in zip(QUANTITIES[1:], values[1:], derivative_limits):
        flag(what, np.abs(x) > limit * (1 + LIMIT_RTOL), x, limit)
    return found


@dataclass(frozen=True)
class TimelineCheck:
    """Result of ``verify_timeline``: counts per check (the joint quantities and ``FD_JERK``), the
    first MAX_LISTED violations, the number of samples and joins, and per join the largest
    finite-difference jerk across it / its limit and acceleration step / its limit (over joints;
    0 without joins)."""

    counts: dict
    listed: tuple[Violation, ...]
    samples: int
    joins: int
    max_join_jerk_ratio: float
    max_join_acceleration_step: float

    @property
    def violations(self) -> int:
        return int(sum(self.counts.values()))


FD_JERK = "jerk (finite difference)"  # count key of the jerk across consecutive timeline samples


def verify_timeline(cell: Cell, pieces, period: float) -> TimelineCheck:
    """Check the joined trajectory of ``pieces``: (start s, spline timed from 0, joined) in trajectory
    order, ``joined`` when the piece starts where the previous one ends (the two are then checked
    across the join; a piece not joined starts a new run, with no check across the gap).

    Each run is sampled every ``period`` s from its start and at its end, each sample on the piece
    it falls in (a join on the piece that starts there), plus both one-sided ends at every join.
    Checked: positions, velocities, accelerations and jerks (the splines') within the limits, as
    in ``verify_course``; and between consecutive samples (Δt = period) the finite-difference jerk
    Δa/Δt: a violation where |Δa| > jerk limit·Δt·(1 + LIMIT_RTOL) + LIMIT_RTOL·acceleration limit
    (the last term: rounding of the two accelerations, relevant only for Δt ≪ period).
    """
    (_, _, _, acc_limit, jerk_limit), linear = _cell_limits(cell)
    names = cell.joint_names
    runs: list[list] = []
    for start, spline, joined in pieces:
        if joined and runs:
            runs[-1].append((start, spline))
        else:
            runs.append([(start, spline)])
    found: dict[str, list] = {}
    fd_found: list[Violation] = []
    n_samples, n_joins, join_jerk, join_step = 0, 0, 0.0, 0.0
    for run in runs:
        starts = np.array([a for a, _ in run])
        t0, t1 = starts[0], run[-1][0] + run[-1][1].duration
        grid = np.append(t0 + period * np.arange(np.ceil((t1 - t0) / period)), t1)
        piece = np.clip(np.searchsorted(starts, grid, side="right") - 1, 0, len(run) - 1)
        values = [np.empty((len(grid), len(names))) for _ in range(4)]
        for k, (start, spline) in enumerate(run):
            at = piece == k
            for order in range(4):
                values[order][at] = spline.evaluate(grid[at] - start, order)
        joins = starts[1:]
        ends = [[s.evaluate(s.t[-1:], order)[0] for _, s in run[:-1]] for order in range(4)]  # left of each join
        begins = [[s.evaluate(s.t[:1], order)[0] for _, s in run[1:]] for order in range(4)]  # right of it
        t_all = np.concatenate([grid, joins, joins])
        all_values = [np.concatenate([values[o], np.reshape(ends[o], (-1, len(names))),
                                      np.reshape(begins[o], (-1, len(names)))]) for o in range(4)]
        for what, listed in _joint_violations(cell, t_all, all_values).items():
            found.setdefault(what, []).extend(listed)
        dt = np.diff(grid)
        da = np.diff(values[2], axis=0)
        fd = da / dt[:, None]
        atol = LIMIT_RTOL * np.where(np.isfinite(acc_limit), acc_limit, np.abs(values[2]).max(axis=0))
        bad = np.abs(da) > jerk_limit * dt[:, None] * (1 + LIMIT_RTOL) + atol
        pair_of_join = np.searchsorted(grid, joins, side="left") - 1  # grid[p] < join ≤ grid[p + 1]
        for i, j in zip(*np.nonzero(bad)):
            across = joins[(pair_of_join == i)]
            note = f"Δa/Δt over {grid[i]:.4f}…{grid[i + 1]:.4f} s" + (
                f", across the join at t = {across[0]:.4f} s" if across.size else "")
            fd_found.append(Violation(float(grid[i + 1]), "jerk", names[j], float(fd[i, j]), float(jerk_limit[j]),
                                      bool(linear[j]), note))
        if joins.size:
            join_jerk = max(join_jerk, float((np.abs(fd[pair_of_join]) / jerk_limit).max()))
            step = np.abs(np.reshape(begins[2], (-1, len(names))) - np.reshape(ends[2], (-1, len(names))))
            join_step = max(join_step, float((step / acc_limit).max()))
        n_samples += len(t_all)
        n_joins += joins.size
    found[FD_JERK] = fd_found
    listed = sorted((v for vs in found.values() for v in vs), key=lambda v: v.t)[:MAX_LISTED]
    return TimelineCheck({k: len(v) for k, v in found.items()}, tuple(listed), n_samples, n_joins, join_jerk, join_step)


def _scalar_violations(t, values, limit, what, name) -> list[Violation]:
    return [Violation(float(t[i]), what, name, float(values[i]), float(limit)) for i in np.flatnonzero(values > limit)]


def _path_deviation(t: np.ndarray, knots: np.ndarray, T_tcp: np.ndarray, T_ref: np.ndarray):
    """Per sample: distance (m) of the TCP from the chord between the task points of its interval,
    and angle (rad) between the TCP frame and the reference frames T_ref (n, 4, 4) slerped to the
    closest point of the chord."""
    i = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)
    a, b = T_ref[i, :3, 3], T_ref[i + 1, :3, 3]
    d = b - a
    length2 = np.einsum("ij,ij->i", d, d)
    x = T_tcp[:, :3, 3]
    u = np.clip(np.einsum("ij,ij->i", x - a, d) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    distance = np.linalg.norm(x - (a + u[:, None] * d), axis=1)
    R_a = Rotation.from_matrix(T_ref[i, :3, :3])
    step = (R_a.inv() * Rotation.from_matrix(T_ref[i + 1, :3, :3])).as_rotvec()
    R_ref = (R_a * Rotation.from_rotvec(u[:, None] * step)).as_matrix()
    angle = se3.rotation_angle(R_ref, T_tcp[:, :3, :3])
    return distance, angle
