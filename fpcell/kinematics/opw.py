"""Analytic kinematics of ortho-parallel 6R robots with a spherical wrist (OPW model).

Model and parameters as in Brandstötter, Angerer, Hofbaur (2014) and opw_kinematics, see
docs reference/kinematics.md §1: internal angles θ = signs·q − offsets, end frame = ROS-I
``tool0`` (z out of the flange). Lengths in m, angles in rad.

IK branch index b = 4·w + 2·s + e, with a fixed meaning across targets (the order of
opw_kinematics):

* s = 0: shoulder "front" (θ1 turns the arm plane towards the wrist centre), s = 1: "back"
  (θ1 + π, the arm reaches over its head);
* e = 0: θ3 + atan2(a2, c3) ≥ 0, e = 1: ≤ 0 (the two elbow solutions);
* w = 0: internal θ5 ≥ 0, w = 1: the wrist flip (θ4 + π, −θ5, θ6 + π).

So pairs (0, 4), (1, 5), (2, 6), (3, 7) are wrist flips. Missing branches (target out of reach)
are NaN rows. At the wrist singularity (|sin θ5| < 1e-12) θ4 is set to 0 and the whole
θ4 + θ6 rotation goes into θ6. Returned joint values are wrapped to (−π, π]; add the ±2π
variants of multi-turn joints with ``branches.turn_variants``.

``ik`` runs a compiled numba kernel (serial loop over poses); ``ik_numpy`` is the vectorised
reference it is tested against.
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from fpcell.core import se3
from fpcell.kinematics.branches import wrap

N_BRANCHES = 8
WRIST_SINGULAR = 1e-12  # |sin θ5| below which θ4 := 0
ACOS_SLACK = 1e-12  # cosines within 1 + slack are clipped (targets on the workspace boundary)


@dataclass(frozen=True)
class OPWParams:
    """OPW geometry (m): a1, a2, b, c1, c2, c3, c4; per joint ``offsets`` (6,) rad and
    ``signs`` (6,) ±1, with internal θi = signs_i·q_i − offsets_i."""

    a1: float
    a2: float
    b: float
    c1: float
    c2: float
    c3: float
    c4: float
    offsets: tuple[float, ...] = (0.0,) * 6
    signs: tuple[float, ...] = (1.0,) * 6

    def __post_init__(self):
        offsets = tuple(float(v) for v in np.ravel(self.offsets))
        signs = tuple(float(v) for v in np.ravel(self.signs))
        if len(offsets) != 6 or len(signs) != 6:
            raise ValueError(f"offsets and signs need 6 values, got {len(offsets)} and {len(signs)}")
        if any(s not in (-1.0, 1.0) for s in signs):
            raise ValueError(f"signs must be +1 or -1, got {signs}")
        object.__setattr__(self, "offsets", offsets)
        object.__setattr__(self, "signs", signs)

    @property
    def geometry(self) -> np.ndarray:
        """(7,) array a1, a2, b, c1, c2, c3, c4 in m."""
        return np.array([self.a1, self.a2, self.b, self.c1, self.c2, self.c3, self.c4])


def internal_angles(params: OPWParams, q) -> np.ndarray:
    """Internal OPW angles θ (N, 6) from joint values q (N, 6)."""
    return _check_q(q) * np.array(params.signs) - np.array(params.offsets)


def wrist_centre(params: OPWParams, theta) -> np.ndarray:
    """Wrist centres (N, 3) in the base frame from internal angles θ (N, 6)."""
    p = params
    t1, t2, t3 = theta[:, 0], theta[:, 1], theta[:, 2]
    k = math.hypot(p.a2, p.c3)
    phi = t2 + t3 + math.atan2(p.a2, p.c3)
    x = p.c2 * np.sin(t2) + k * np.sin(phi) + p.a1  # in the plane turned by θ1
    z = p.c2 * np.cos(t2) + k * np.cos(phi) + p.c1
    c1, s1 = np.cos(t1), np.sin(t1)
    return np.stack([c1 * x - s1 * p.b, s1 * x + c1 * p.b, z], axis=-1)


def fk(params: OPWParams, q) -> np.ndarray:
    """Flange (tool0) poses T_base_flange (N, 4, 4) for joint values q (N, 6)."""
    th = internal_angles(params, q)
    R = (se3.rot_z(th[:, 0]) @ se3.rot_y(th[:, 1] + th[:, 2]) @ se3.rot_z(th[:, 3])
         @ se3.rot_y(th[:, 4]) @ se3.rot_z(th[:, 5]))
    return se3.make_T(R, wrist_centre(params, th) + params.c4 * R[:, :, 2])


def ik(params: OPWParams, T_base_flange) -> np.ndarray:
    """All 8 IK branches (N, 8, 6) for flange poses (N, 4, 4); NaN rows for missing branches."""
    T = np.ascontiguousarray(_check_T(T_base_flange), dtype=np.float64)
    out = np.empty((T.shape[0], N_BRANCHES, 6))
    _ik_kernel(T, params.geometry, np.array(params.offsets), np.array(params.signs), out)
    return out


def ik_numpy(params: OPWParams, T_base_flange) -> np.ndarray:
    """Vectorised numpy reference of ``ik`` (same algorithm, same results to rounding)."""
    T = _check_T(T_base_flange)
    a1, a2, b, c1, c2, c3, c4 = params.geometry
    R, p = T[:, :3, :3], T[:, :3, 3]
    C = p - c4 * R[:, :, 2]  # wrist centre
    psi3 = math.atan2(a2, c3)
    k = math.hypot(a2, c3)  # axis 3 → wrist centre
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.sqrt(C[:, 0] ** 2 + C[:, 1] ** 2 - b * b)  # NaN inside the b-cylinder: no solution
        nx1 = r - a1
        dz = C[:, 2] - c1
        base = np.arctan2(C[:, 1], C[:, 0])
        g = np.arctan2(b, r)
        t1_front, t1_back = base - g, base + g - np.pi
        th = []  # arm solutions (θ1, θ2, θ3) in branch order 0..3
        for t1, u, sgn in ((t1_front, nx1, 1.0), (t1_back, nx1 + 2.0 * a1, -1.0)):
            s2 = u * u + dz * dz
            cg = _cosine((s2 - c2 * c2 - k * k) / (2.0 * c2 * k))  # cos(θ3 + ψ3), law of cosines
            gamma = np.arccos(cg)
            # angle at axis 2 between the upper arm and the wrist centre, from the same triangle
            # (consistent with γ, so stretched poses keep full precision)
            alpha = np.arctan2(k * np.sqrt((1.0 - cg) * (1.0 + cg)), c2 + k * cg)
            lead = sgn * np.arctan2(u, dz)
            th.append((t1, lead - alpha, gamma - psi3))
            th.append((t1, lead + alpha, -gamma - psi3))
    t1 = np.stack([t[0] for t in th], axis=1)  # (N, 4)
    t2 = np.stack([t[1] for t in th], axis=1)
    t3 = np.stack([t[2] for t in th], axis=1)
    t4, t5, t6 = _wrist(R[:, None], t1, t2 + t3)
    arm = np.stack([t1, t2, t3], axis=-1)  # (N, 4, 3)
    wrist = np.stack([t4, t5, t6], axis=-1)
    flip = np.stack([t4 + np.pi, -t5, t6 + np.pi], axis=-1)
    theta = np.concatenate([np.concatenate([arm, wrist], axis=-1),
                            np.concatenate([arm, flip], axis=-1)], axis=1)  # (N, 8, 6)
    theta[np.isnan(theta).any(axis=-1)] = np.nan
    return wrap(np.array(params.signs) * (theta + np.array(params.offsets)))


def _cosine(x):
    """Cosines clipped to [−1, 1] within ACOS_SLACK; NaN beyond (unreachable)."""
    return np.where(np.abs(x) <= 1.0 + ACOS_SLACK, np.clip(x, -1.0, 1.0), np.nan)


def _wrist(R, t1, t23):
    """θ4, θ5 ≥ 0, θ6 (…) such that Rz(θ4)·Ry(θ5)·Rz(θ6) = (Rz(θ1)·Ry(θ23))ᵀ·R; R (…, 3, 3)."""
    c1, s1, c23, s23 = np.cos(t1), np.sin(t1), np.cos(t23), np.sin(t23)

    def column(j):
        u = c1 * R[..., 0, j] + s1 * R[..., 1, j]
        return c23 * u - s23 * R[..., 2, j], -s1 * R[..., 0, j] + c1 * R[..., 1, j], s23 * u + c23 * R[..., 2, j]

    m00, m10, m20 = column(0)
    m02, m12, m22 = column(2)
    s5 = np.hypot(m02, m12)
    regular = s5 >= WRIST_SINGULAR
    t4 = np.where(regular, np.arctan2(m12, m02), 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        c4 = np.where(regular, m02 / s5, 1.0)
        s4 = np.where(regular, m12 / s5, 0.0)
    t5 = np.arctan2(s5, m22)
    # θ6 from Ry(−θ5)·Rz(−θ4)·M = Rz(θ6): absorbs any rounding of θ4 (and all of θ4+θ6 when singular)
    t6 = np.arctan2(c4 * m10 - s4 * m00, m22 * (c4 * m00 + s4 * m10) - s5 * m20)
    return t4, t5, t6


@njit(cache=True)
def _wrap1(a):
    return a - 2.0 * math.pi * math.ceil((a - math.pi) / (2.0 * math.pi))


@njit(cache=True)
def _cosine1(x):
    if not abs(x) <= 1.0 + ACOS_SLACK:
        return math.nan
    return min(1.0, max(-1.0, x))


@njit(cache=True)
def _ik_kernel(T, geom, offsets, signs, out):
    a1, a2, b, c1, c2, c3, c4 = geom[0], geom[1], geom[2], geom[3], geom[4], geom[5], geom[6]
    psi3 = math.atan2(a2, c3)
    k = math.hypot(a2, c3)
    arm = np.empty((4, 3))
    for n in range(T.shape[0]):
        r00, r02 = T[n, 0, 0], T[n, 0, 2]
        r10, r12 = T[n, 1, 0], T[n, 1, 2]
        r20, r22 = T[n, 2, 0], T[n, 2, 2]
        cx = T[n, 0, 3] - c4 * r02
        cy = T[n, 1, 3] - c4 * r12
        cz = T[n, 2, 3] - c4 * r22
        r2 = cx * cx + cy * cy - b * b
        r = math.sqrt(r2) if r2 >= 0.0 else math.nan
        nx1 = r - a1
        dz = cz - c1
        base = math.atan2(cy, cx)
        g = math.atan2(b, r)
        for side in range(2):
            if side == 0:
                t1, u, sgn = base - g, nx1, 1.0
            else:
                t1, u, sgn = base + g - math.pi, nx1 + 2.0 * a1, -1.0
            s2 = u * u + dz * dz
            cg = _cosine1((s2 - c2 * c2 - k * k) / (2.0 * c2 * k))
            gamma = math.acos(cg)
            alpha = math.atan2(k * math.sqrt((1.0 - cg) * (1.0 + cg)), c2 + k * cg)
            lead = sgn * math.atan2(u, dz)
            arm[2 * side, 0] = t1
            arm[2 * side, 1] = lead - alpha
            arm[2 * side, 2] = gamma - psi3
            arm[2 * side + 1, 0] = t1
            arm[2 * side + 1, 1] = lead + alpha
            arm[2 * side + 1, 2] = -gamma - psi3
        for i in range(4):
            t1, t2, t3 = arm[i, 0], arm[i, 1], arm[i, 2]
            if math.isnan(t1) or math.isnan(t2) or math.isnan(t3):
                for w in range(2):
                    for j in range(6):
                        out[n, i + 4 * w, j] = math.nan
                continue
            cs1, sn1 = math.cos(t1), math.sin(t1)
            t23 = t2 + t3
            cs23, sn23 = math.cos(t23), math.sin(t23)
            u0 = cs1 * r00 + sn1 * r10
            m00 = cs23 * u0 - sn23 * r20
            m10 = -sn1 * r00 + cs1 * r10
            m20 = sn23 * u0 + cs23 * r20
            u2 = cs1 * r02 + sn1 * r12
            m02 = cs23 * u2 - sn23 * r22
            m12 = -sn1 * r02 + cs1 * r12
            m22 = sn23 * u2 + cs23 * r22
            s5 = math.hypot(m02, m12)
            if s5 >= WRIST_SINGULAR:
                t4 = math.atan2(m12, m02)
                cs4, sn4 = m02 / s5, m12 / s5
            else:
                t4, cs4, sn4 = 0.0, 1.0, 0.0
            t5 = math.atan2(s5, m22)
            t6 = math.atan2(cs4 * m10 - sn4 * m00, m22 * (cs4 * m00 + sn4 * m10) - s5 * m20)
            for w in range(2):
                th4 = t4 + math.pi if w else t4
                th5 = -t5 if w else t5
                th6 = t6 + math.pi if w else t6
                idx = i + 4 * w
                out[n, idx, 0] = _wrap1(signs[0] * (t1 + offsets[0]))
                out[n, idx, 1] = _wrap1(signs[1] * (t2 + offsets[1]))
                out[n, idx, 2] = _wrap1(signs[2] * (t3 + offsets[2]))
                out[n, idx, 3] = _wrap1(signs[3] * (th4 + offsets[3]))
                out[n, idx, 4] = _wrap1(signs[4] * (th5 + offsets[4]))
                out[n, idx, 5] = _wrap1(signs[5] * (th6 + offsets[5]))


def _check_q(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != 6:
        raise ValueError(f"q must have shape (N, 6), got {q.shape}")
    return q


def _check_T(T) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    if T.ndim != 3 or T.shape[1:] != (4, 4):
        raise ValueError(f"poses must have shape (N, 4, 4), got {T.shape}")
    return T
