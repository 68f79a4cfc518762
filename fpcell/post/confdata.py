"""Arm configuration of 6-axis OPW robots as the controllers encode it, and its inverse.

Both controllers name the IK solution of a Cartesian target by three geometric facts about
the joint values, plus the turn of the multi-turn axes (docs/reference/robot-programs.md
§1.3, §2.2; docs/reference/kinematics.md §6.8):

* rear: the wrist centre has negative x in the frame that turns with axis 1 (KUKA manual
  quote in robot-forum thread 7173: "overhead area"; ABB cfx "wrist centre behind axis 1");
* elbow back: the wrist centre lies behind the line of the lower arm, i.e. internal
  θ3 + atan2(a2, c3) < 0 (KUKA: A3 below the model angle φ where the wrist centre crosses the
  lower-arm line; ABB cfx "wrist centre behind the lower arm");
* wrist negative: controller axis 5 < 0.

ABB confdata [cf1, cf4, cf6, cfx]: cf_i = floor(axis_i / 90°) (RAPID manual "confdata",
via yumpu "Basic Characteristics RAPID" p.165); cfx = 4·rear + 2·elbow back + wrist
negative (serial IRC5 arms; RoboDK ``4*REAR + 2*LOWERARM + FLIP``; the table itself is
recalled, not found in a stored source).

KUKA Status S = rear + 2·(not elbow back) + 4·(wrist negative) (bit 0 robot-forum 7173; bit 1
= 1 for A3 ≥ φ and bit 2 = 1 for A5 < 0 as RoboDK's default 'B010' = front, elbow up, no
flip; KUKA's own wording for bit 2 is ambiguous, robot-forum 45777); Turn T: bit i set when
axis i+1 < 0 (Beckhoff Kin_Typ_45 page, RoboDK ``joints_2_turn_str``).

With the OPW branch b = 4·w + 2·s + e of ``fpcell.kinematics.opw`` (signs +1 on axes 3 and 5):
rear = s, elbow back = e, wrist negative = w, so cfx = 4s + 2e + w.
"""

import math

import numpy as np

from fpcell.cell.model import Cell
from fpcell.kinematics import opw
from fpcell.kinematics.branches import turn_variants, within_limits, wrap
from fpcell.cell.units import to_controller


NEAR_DEG = 0.01  # a joint this close to a quadrant / sign boundary may read either way
NEAR_M = 1e-4    # wrist centre this close to the axis-1 plane: rear bit either way


def arm_bits(cell: Cell, q_R: np.ndarray):
    """(rear, elbow back, wrist negative) (n, 3) bool and (n, 3) bool "near the boundary", for
    model robot joints q_R (n, 6) rad."""
    p = cell.robot.kinematics
    th = opw.internal_angles(p, q_R)
    C = opw.wrist_centre(p, th)
    x_a1 = np.cos(th[:, 0]) * C[:, 0] + np.sin(th[:, 0]) * C[:, 1]
    elbow = np.degrees(wrap(th[:, 2] + math.atan2(p.a2, p.c3)))
    a5 = _robot_controller(cell, q_R)[:, 4]
    bits = np.column_stack([x_a1 < 0, elbow < 0, a5 < 0])
    near = np.column_stack([np.abs(x_a1) < NEAR_M, np.abs(elbow) < NEAR_DEG, np.abs(a5) < NEAR_DEG])
    return bits, near


def abb_digits(cell: Cell, q_R: np.ndarray):
    """[cf1, cf4, cf6, rear, elbow back, wrist negative] (n, 6) int and near-boundary flags (n, 6)."""
    c = _robot_controller(cell, q_R)[:, [0, 3, 5]]
    bits, near = arm_bits(cell, q_R)
    r = np.mod(c, 90.0)
    quad_near = np.minimum(r, 90.0 - r) < NEAR_DEG
    return np.hstack([np.floor(c / 90.0).astype(int), bits]), np.hstack([quad_near, near])


def kuka_digits(cell: Cell, q_R: np.ndarray):
    """[rear, A3 ≥ φ, A5 < 0, A1 < 0 … A6 < 0] (n, 9) int and near-boundary flags (n, 9)."""
    c = _robot_controller(cell, q_R)
    bits, near = arm_bits(cell, q_R)
    bits[:, 1] = ~bits[:, 1]
    return np.hstack([bits, c < 0]).astype(int), np.hstack([near, np.abs(c) < NEAR_DEG])


def confdata(cell: Cell, q_R: np.ndarray) -> np.ndarray:
    """ABB [cf1, cf4, cf6, cfx] (n, 4) int for model robot joints q_R (n, 6) rad."""
    return pack_abb(abb_digits(cell, q_R)[0])


def status_turn(cell: Cell, q_R: np.ndarray) -> np.ndarray:
    """KUKA (S, T) (n, 2) int for model robot joints q_R (n, 6) rad."""
    return pack_kuka(kuka_digits(cell, q_R)[0])


def pack_abb(g: np.ndarray) -> np.ndarray:
    return np.column_stack([g[:, :3], 4 * g[:, 3] + 2 * g[:, 4] + g[:, 5]])


def unpack_abb(code: np.ndarray) -> np.ndarray:
    cfx = code[:, 3]
    return np.column_stack([code[:, :3], (cfx >> 2) & 1, (cfx >> 1) & 1, cfx & 1])


def pack_kuka(g: np.ndarray) -> np.ndarray:
    return np.column_stack([g[:, :3] @ (1 << np.arange(3)), g[:, 3:] @ (1 << np.arange(6))])


def unpack_kuka(code: np.ndarray) -> np.ndarray:
    s, t = code[:, :1], code[:, 1:2]
    return np.hstack([(s >> np.arange(3)) & 1, (t >> np.arange(6)) & 1])


def solve(cell: Cell, T_rbase_flange: np.ndarray, wanted: np.ndarray, digits,
          start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The joints a controller reaches for consecutive flange poses (n, 4, 4) with configuration
    digits ``wanted`` (n, k) of ``digits`` (``abb_digits`` or ``kuka_digits``), starting from
    joints ``start`` (6,) rad: the IK solution inside the joint limits (turn variants included)
    whose digits match, a digit near its boundary matching its neighbour value too. Among several,
    the one with most exact matches, then the one nearest the previous point (a Cartesian motion
    keeps its configuration; KUKA Turn bits cannot tell q from q + 360°). Returns q_R (n, 6) rad
    and the OPW branch (n,); NaN / −1 where nothing matches."""
    lim = cell.robot.limits
    cand = turn_variants(cell.robot.ik(T_rbase_flange), lim.lower, lim.upper)  # (n, 8·V, 6)
    n, m, _ = cand.shape
    ok = within_limits(cand, lim.lower, lim.upper)
    g, near = digits(cell, np.where(ok[..., None], cand, 0.0).reshape(n * m, 6))
    diff = np.abs(g.reshape(n, m, -1) - wanted[:, None, :])
    match = ok & np.all((diff == 0) | (near.reshape(n, m, -1) & (diff <= 1)), axis=-1)
    score = np.where(match, (diff == 0).sum(axis=-1), -1)
    best = score == score.max(axis=1, keepdims=True)
    q, pick, previous = np.full((n, 6), np.nan), np.full(n, -1), start
    for i in range(n):
        options = np.flatnonzero(best[i] & match[i])
        if options.size:
            pick[i] = options[np.argmin(np.abs(cand[i, options] - previous).max(axis=1))]
            q[i] = previous = cand[i, pick[i]]
    return q, np.where(pick >= 0, pick // (m // opw.N_BRANCHES), -1)


def _robot_controller(cell: Cell, q_R: np.ndarray) -> np.ndarray:
    n_p = cell.positioner.chain.n_joints
    return to_controller(cell, np.hstack([q_R, np.zeros((len(q_R), n_p))]))[:, :6]
