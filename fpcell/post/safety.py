"""The safety half of the gate: the motion the written program commands is inside every joint limit
and free of collisions, over the whole timeline — checked here, whatever the input file claims.

Everything is rebuilt from the files as read back (``ReadBack``, joints from ``verify``), never
from the trajectory: points at the read-back times (the trajectory's start plus the cumulative
motion times), split into blocks at the exact stops the files command. The model (docs/post.md,
"Commanded motion"):

* At an exact stop the robot stands: velocity and acceleration 0 there (a jerk-limited motion
  that comes to a standstill has no acceleration left).
* Velocity, acceleration, jerk: divided differences of order 1, 2, 3 over every run of
  consecutive points of a block, the stop conditions included as repeated nodes (Hermite data).
  For any motion q(t) through the points at their times, k!·q[t_i … t_i+k] is a weighted mean of
  q⁽ᵏ⁾ over [t_i, t_i+k] (Peano kernel: a B-spline ≥ 0 of unit mass), so a value above a limit
  is reached by *every* interpolation the controller may run; an honest trajectory's values are
  within its own peaks (no allowance but the output rounding of the written joints).
* The path between the points (positions and collisions): per block the cubic spline through the
  points at their times with velocity and acceleration 0 at both stops (C², virtual knots in the
  middle of the first and the last motion: `fpcell.motion.spline.fit_at_rest`), sampled every
  ``GATE_PERIOD_S`` and at every point.
  Cartesian programs: that spline through the written TCP targets in the part frame (position,
  quaternion components, normalised) and the positioner axes, the robot joints by IK on the
  planned branch nearest the joint spline through the points' joints; they must stay within
  ``CARTESIAN_PATH_TOL_DEG`` of it (more is a wrist flip or a singularity between the points).
* Collisions: ``CollisionWorld.check_motion`` on those samples (every pair group, head vs part
  and positioner included, as fp-smooth's dense verification).
"""

import math
from dataclasses import dataclass

import numpy as np

from fpcell.cell.model import Cell
from fpcell.core import se3
from fpcell.motion.spline import fit_at_rest
from fpcell.motion.timing import joint_limits
from fpcell.post.cartesian import flange_poses, part_frames
from fpcell.post.program import Program
from fpcell.post.readback import ReadBack
from fpcell.cell.units import controller_units, linear_axes
from fpcell.post.verify import CARTESIAN_JOINT_TOL_DEG

GATE_PERIOD_S = 0.004       # s, dense samples of the path (and every program point)
LIMIT_RTOL = 1e-9           # a derivative violates when |x| − rounding allowance > limit·(1 + LIMIT_RTOL)
POSITION_ATOL = 1e-9        # rad / m beyond a position limit
CARTESIAN_PATH_TOL_DEG = 1.0  # joints along a Cartesian motion vs the joint spline through its points
QUANTITIES = ("velocity", "acceleration", "jerk")
PER_S = ("/s", "/s²", "/s³")


@dataclass(frozen=True)
class SafetyResult:
    """failures: one line per failed check (first offender, count); checks: what was checked;
    samples: dense path samples; peak_ratio: largest divided difference / limit per quantity (over
    joints and windows, before the rounding allowance); collisions: colliding samples."""

    failures: tuple[str, ...]
    checks: tuple[str, ...]
    samples: int
    peak_ratio: dict
    collisions: int
    wall_s: float = 0.0


CHECKS = ("commanded velocities, accelerations and jerks (divided differences, at rest at the stops)",
          f"commanded positions on the path ({GATE_PERIOD_S * 1e3:g} ms samples)",
          f"collisions on the path ({GATE_PERIOD_S * 1e3:g} ms samples)")


def check_commanded(cell: Cell, program: Program, rb: ReadBack, q: np.ndarray, world,
                    period: float = GATE_PERIOD_S) -> SafetyResult:
    """Check the motion commanded by the read-back program: points ``q`` (m, J) model joints rebuilt
    from the files (robot by IK of the written targets in Cartesian mode), times and stops from
    ``rb``; ``world`` a CollisionWorld of ``cell``. Never raises for a failed check."""
    m = len(rb.dt)
    if q.shape != (m, len(cell.joint_names)) or not np.isfinite(q).all():
        bad = int(np.argmax(~np.isfinite(q).all(axis=1))) if q.shape[0] == m else 0
        return SafetyResult((f"commanded motion not checked: point {bad} has no joint values "
                             "(no IK solution for its target?)",), (), 0, {}, 0)
    if m < 2 or not (rb.dt[1:] > 0).all() or not rb.fine[0] or not rb.fine[-1]:
        return SafetyResult(("commanded motion not checked: the program needs positive motion times and "
                             "exact stops at its first and last point",), (), 0, {}, 0)
    t = program.t[0] + np.cumsum(rb.dt)  # rb.dt[0] = 0: the untimed approach ends at the first point
    stops = np.flatnonzero(rb.fine)
    names = cell.joint_names
    scale, unit = controller_units(cell)
    ctx = _Context(t, program.course, program.course_ids, names, scale, unit)

    # allowance: what the writer's rounding moved each joint (verify bounds it; capped here as well)
    eps = np.minimum(np.abs(q - program.q), np.where(linear_axes(cell), 1e-5, np.radians(CARTESIAN_JOINT_TOL_DEG)))
    fails, ratio = _derivatives(cell, ctx, t, q, eps, stops)

    ts, qs, path_fails = _path(cell, program, rb, t, q, stops, period, ctx)
    fails += path_fails
    lo = np.concatenate([cell.robot.limits.lower, cell.positioner.limits.lower])
    hi = np.concatenate([cell.robot.limits.upper, cell.positioner.limits.upper])
    out = (qs < lo - POSITION_ATOL) | (qs > hi + POSITION_ATOL)
    if out.any():
        i, j = np.argwhere(out)[0]
        fails.append(f"{ctx.at(ts[i])}: {names[j]} = {qs[i, j] * scale[j]:.4f} {unit[j]} outside its limits "
                     f"{lo[j] * scale[j]:g}..{hi[j] * scale[j]:g} {unit[j]} ({out.any(axis=1).sum()} of "
                     f"{len(ts)} path samples)")
    n_r = cell.robot.chain.n_joints
    res = world.check_motion(qs[:, :n_r], qs[:, n_r:])
    hits = np.flatnonzero(res.collides)
    if hits.size:
        pairs = list(dict.fromkeys(res.pair_names[p] for p in res.pair[hits]))
        run_end = hits[0] + int(np.argmin(np.r_[res.collides[hits[0]:], False]))  # first sample free again
        fails.append(f"{ctx.at(ts[hits[0]])}: collision {pairs[0]} until t = {ts[run_end - 1]:.4f} s "
                     f"({hits.size} of {len(ts)} path samples collide"
                     + (f"; also {', '.join(pairs[1:4])}" if len(pairs) > 1 else "") + ")")
    return SafetyResult(tuple(fails), CHECKS, len(ts), ratio, int(hits.size))


@dataclass(frozen=True)
class _Context:
    """What a message needs to name a time: point times, their course, joint names and units."""

    t: np.ndarray
    course: np.ndarray
    course_ids: tuple[str, ...]
    names: tuple[str, ...]
    scale: np.ndarray
    unit: list

    def label(self, i: int) -> str:
        """Course id of the motion into point i (i ≥ 1), or transit."""
        c = self.course
        i = int(np.clip(i, 1, len(c) - 1))
        return self.course_ids[c[i]] if c[i] >= 0 and c[i - 1] == c[i] else "transit"

    def at(self, time: float) -> str:
        i = int(np.searchsorted(self.t, time - 1e-12))
        return f"t = {time:.4f} s ({self.label(i)})"


def _derivatives(cell: Cell, ctx: _Context, t, q, eps, stops):
    """Divided differences of order 1–3 over every block's Hermite node sequence (each stop three
    times: value, velocity 0, acceleration 0). Returns the failure lines and the peak ratios."""
    limits = joint_limits(cell)
    limit = (limits.velocity, limits.acceleration, limits.jerk)
    idx = np.concatenate([np.r_[a, a, np.arange(a, b + 1), b, b] for a, b in zip(stops[:-1], stops[1:])])
    block = np.concatenate([np.full(b - a + 5, k) for k, (a, b) in enumerate(zip(stops[:-1], stops[1:]))])
    z, D, E = t[idx], q[idx], eps[idx]
    fails, ratio = [], {}
    for k in (1, 2, 3):
        span = z[k:] - z[:-k]
        rep = span == 0  # repeated node: the stop's velocity (k = 1) or acceleration / 2 (k = 2), both 0
        width = np.where(rep, 1.0, span)[:, None]
        D = np.where(rep[:, None], 0.0, (D[1:] - D[:-1]) / width)
        E = np.where(rep[:, None], 0.0, (E[1:] + E[:-1]) / width)
        valid = block[k:] == block[:-k]
        value, allowance = math.factorial(k) * D, math.factorial(k) * E
        lim = limit[k - 1]
        ratio[QUANTITIES[k - 1]] = float((np.abs(value[valid]) / lim).max()) if valid.any() else 0.0
        bad = (np.abs(value) - allowance > lim * (1 + LIMIT_RTOL)) & valid[:, None]
        if bad.any():
            i, j = np.argwhere(bad)[0]
            p0, p1 = idx[i], idx[i + k]
            u = f"{ctx.unit[j]}{PER_S[k - 1]}"
            stop = " and the stop at rest" if (z[i:i + k + 1] == z[i]).sum() > 1 or (z[i:i + k + 1] == z[i + k]).sum() > 1 else ""
            fails.append(f"t = {z[i]:.4f}…{z[i + k]:.4f} s ({ctx.label(p1)}): {ctx.names[j]} {QUANTITIES[k - 1]} "
                         f"{abs(value[i, j]) * ctx.scale[j]:.4g} {u}, above its limit {lim[j] * ctx.scale[j]:g} {u} "
                         f"(points {p0}–{p1}{stop}: every motion through them reaches it; "
                         f"{int(bad.any(axis=1).sum())} windows)")
    return fails, ratio


def _path(cell: Cell, program: Program, rb: ReadBack, t, q, stops, period, ctx: _Context):
    """Dense samples (ts (N,), qs (N, J)) of the commanded path and failure lines (Cartesian mode:
    targets the controller cannot follow on the planned configuration)."""
    ts = np.union1d(t[0] + period * np.arange(int(np.ceil((t[-1] - t[0]) / period))), t)
    block = np.clip(np.searchsorted(t[stops], ts, side="right") - 1, 0, len(stops) - 2)
    n_r = cell.robot.chain.n_joints
    cart = np.isnan(rb.c[:, 0])  # NaN robot values: a Cartesian target
    if not cart.any():
        qs = np.empty((len(ts), q.shape[1]))
        for k, (a, b) in enumerate(zip(stops[:-1], stops[1:])):
            at = block == k
            qs[at] = fit_at_rest(t[a:b + 1], q[a:b + 1]).evaluate(ts[at])
        return ts, qs, []
    # Cartesian: TCP targets in the part frame of the written base; a joint point's from its joints
    pose = rb.pose.copy()
    joint_pts = ~cart
    T_world_tcp = cell.T_world_robot @ cell.robot.fk(q[joint_pts, :n_r]) @ rb.tool
    pose[joint_pts] = se3.inv(part_frames(cell, q[joint_pts, n_r:], rb.part)) @ T_world_tcp
    quat = se3.quat_wxyz_from_R(pose[:, :3, :3])
    flip = np.r_[1.0, np.where(np.einsum("ij,ij->i", quat[1:], quat[:-1]) < 0, -1.0, 1.0)]
    quat *= np.cumprod(flip)[:, None]  # the shorter way between consecutive targets
    columns = np.hstack([pose[:, :3, 3], quat, q[:, n_r:], q[:, :n_r]])
    dense = np.empty((len(ts), columns.shape[1]))
    for k, (a, b) in enumerate(zip(stops[:-1], stops[1:])):
        at = block == k
        dense[at] = fit_at_rest(t[a:b + 1], columns[a:b + 1]).evaluate(ts[at])
    q_P, q_ref = dense[:, 7:7 + q.shape[1] - n_r], dense[:, 7 + q.shape[1] - n_r:]
    T_part_tcp = se3.make_T(se3.R_from_quat_wxyz(dense[:, 3:7]), dense[:, :3])
    point = np.clip(np.searchsorted(t, ts, side="left"), 1, len(t) - 1)  # the point each sample moves to
    branch = program.branch[point]
    cand = cell.robot.ik(flange_poses(cell, q_P, T_part_tcp, rb.tool, rb.part))  # (N, 8, 6)
    q_R = cand[np.arange(len(ts)), np.clip(branch, 0, cand.shape[1] - 1)]
    q_R = q_R + 2 * np.pi * np.round((q_ref - q_R) / (2 * np.pi))  # the turn the controller is on
    off = np.nan_to_num(np.abs(q_R - q_ref).max(axis=1), nan=np.inf)
    fails = []
    tol = np.radians(CARTESIAN_PATH_TOL_DEG)
    bad = off > tol
    if bad.any():
        i = int(np.argmax(bad))
        what = ("has no IK solution on branch " + str(branch[i]) if not np.isfinite(off[i]) else
                f"leaves the joint interpolation of its points by {np.degrees(off[i]):.3g} deg "
                f"(tolerance {CARTESIAN_PATH_TOL_DEG:g} deg: a wrist flip or singularity between them)")
        fails.append(f"{ctx.at(ts[i])}: the Cartesian motion into point {point[i]} {what} "
                     f"({int(bad.sum())} path samples)")
        q_R = np.where(np.isfinite(q_R), q_R, q_ref)
    return ts, np.hstack([q_R, q_P]), fails
