"""Dense verification of a retimed course (always on in fp-smooth).

The trajectory is sampled every ``period`` s (and at every knot). At each sample: joint
positions, velocities, accelerations and jerks within the cell's limits; the TCP, in the part
frame, against the course between the two task points around it — position off the chord
(the course polyline), orientation off the task frame interpolated at the closest point (slerp);
the TCP speed relative to the part (lay-down speed on a course, approach speed on a retract or
approach: a cap per knot interval); and, if asked, collision of every robot,
head and positioner shape. Everything found is reported with time, joint and value.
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

    def describe(self) -> str:
        if self.what == "collision":
            return f"t = {self.t:.3f} s: collision {self.joint}"
        if self.what in QUANTITIES:
            scale, unit = (1e3, "mm") if self.linear else (np.degrees(1.0), "deg")
            unit += PER_S[QUANTITIES.index(self.what)]
        else:
            scale, unit = TCP_UNITS[self.what]
        return (f"t = {self.t:.3f} s: {self.joint} {self.what} {self.value * scale:.6g} {unit} "
                f"beyond {self.limit * scale:.6g} {unit}")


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
    departures, the largest TCP speed (m/s) and the indices of the colliding samples."""

    samples: Samples
    counts: dict = field(default_factory=dict)
    listed: tuple[Violation, ...] = ()
    max_path_deviation: float = 0.0
    max_angle_deviation: float | None = None
    max_tcp_speed: float = 0.0
    collision_samples: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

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
    """Check a course's spline (knots on the task frames (n, 4, 4)) on dense samples.

    path_tolerance: m; angle_tolerance: rad; speed_cap: m/s, one or (n − 1,) per knot interval
    (inf = none); world: a CollisionWorld, or None.
    """
    t = sample_times(spline.t[0], spline.t[-1], spline.t, period)
    q, qd, qdd, jerk = (spline.evaluate(t, k) for k in range(4))
    T_tcp = tcp_in_part(cell, q)
    tcp = np.concatenate([T_tcp[:, :3, 3], se3.quat_wxyz_from_R(T_tcp[:, :3, :3])], axis=1)
    samples = Samples(t, q, qd, qdd, jerk, tcp)
    found: dict[str, list] = {}

    def flag(what: str, bad: np.ndarray, values: np.ndarray, limits: np.ndarray, names) -> None:
        """Violations where bad (N, J); limits (J,) or per sample (N, J)."""
        rows, cols = np.nonzero(bad)
        limits = np.broadcast_to(limits, values.shape)
        found[what] = [Violation(float(t[i]), what, names[j], float(values[i, j]), float(limits[i, j]), linear[j])
                       for i, j in zip(rows, cols)]

    names = cell.joint_names
    linear = [kind == "prismatic" for kind in cell.robot.chain.joint_types + cell.positioner.chain.joint_types]
    lim_r, lim_p = cell.robot.limits, cell.positioner.limits
    lower, upper = np.concatenate([lim_r.lower, lim_p.lower]), np.concatenate([lim_r.upper, lim_p.upper])
    outside = (q < lower - POSITION_ATOL) | (q > upper + POSITION_ATOL)
    flag("position", outside, q, np.where(q < lower, lower, upper), names)
    for what, values, key in (("velocity", qd, "velocity"), ("acceleration", qdd, "acceleration"), ("jerk", jerk, "jerk")):
        limit = np.concatenate([getattr(lim_r, key), getattr(lim_p, key)])
        flag(what, np.abs(values) > limit * (1 + LIMIT_RTOL), values, limit, names)

    path_dev, angle_dev = _path_deviation(t, spline.t, T_tcp, frames @ T_TASK_TCP)
    planar = cell.robot.kinematics_type == "planar2r"
    found["path"] = _scalar_violations(t, path_dev, path_tolerance, "path", "TCP")
    found["angle"] = [] if planar else _scalar_violations(t, angle_dev, angle_tolerance, "angle", "TCP")
    speed = np.linalg.norm(np.diff(T_tcp[:, :3, 3], axis=0), axis=1) / np.diff(t)
    interval = np.clip(np.searchsorted(spline.t, t[1:], side="right") - 1, 0, len(spline.t) - 2)
    cap = np.broadcast_to(np.asarray(speed_cap, dtype=float), (len(spline.t) - 1,))[interval]
    found["TCP speed"] = [Violation(float(t[i + 1]), "TCP speed", "TCP", float(speed[i]), float(cap[i]))
                          for i in np.flatnonzero(speed > cap * (1 + SPEED_RTOL))]
    colliding = np.zeros(0, dtype=np.int64)
    if world is not None:
        n_r = len(lim_r.names)
        res = world.check_motion(q[:, :n_r], q[:, n_r:])
        found["collision"] = [Violation(float(t[i]), "collision", res.pair_names[res.pair[i]], 1.0, 0.0)
                              for i in np.flatnonzero(res.collides)]
        colliding = np.flatnonzero(res.collides)
    listed = sorted((v for vs in found.values() for v in vs), key=lambda v: v.t)[:MAX_LISTED]
    return Verification(samples, {k: len(v) for k, v in found.items()}, tuple(listed),
                        float(path_dev.max()), None if planar else float(angle_dev.max()),
                        float(speed.max()) if speed.size else 0.0, colliding)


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
