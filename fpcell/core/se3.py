"""SE(3) helpers on 4x4 float64 arrays, batched over leading axes.

Naming: ``T_a_b`` is the pose of frame b in frame a, so ``T_a_c = T_a_b @ T_b_c``.
Quaternion order is explicit in every function name: ``wxyz`` (ABB RAPID, python-fcl) or
``xyzw`` (scipy). Angles in radians, lengths in metres.
"""

import numpy as np
from scipy.spatial.transform import Rotation


def make_T(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Compose (..., 3, 3) rotations and (..., 3) translations into (..., 4, 4) transforms."""
    R = np.asarray(R, dtype=float)
    p = np.asarray(p, dtype=float)
    shape = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    T = np.zeros(shape + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def inv(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms (..., 4, 4), using R^T rather than a general inverse."""
    T = np.asarray(T, dtype=float)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    return make_T(Rt, -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3]))


def rot_x(a) -> np.ndarray:
    """Rotations (..., 3, 3) about X by angles a (...,) in rad."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([o, z, z, z, c, -s, z, s, c], axis=-1).reshape(a.shape + (3, 3))


def rot_y(a) -> np.ndarray:
    """Rotations (..., 3, 3) about Y by angles a (...,) in rad."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([c, z, s, z, o, z, -s, z, c], axis=-1).reshape(a.shape + (3, 3))


def rot_z(a) -> np.ndarray:
    """Rotations (..., 3, 3) about Z by angles a (...,) in rad."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([c, -s, z, s, c, z, z, z, o], axis=-1).reshape(a.shape + (3, 3))


def rot_axis(axis: np.ndarray, a) -> np.ndarray:
    """Rotations (..., 3, 3) about a fixed unit axis (3,) by angles a (...,) (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    a = np.asarray(a, dtype=float)[..., None, None]
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(a) * K + (1.0 - np.cos(a)) * (K @ K)


def from_xyz_rpy(xyz, rpy) -> np.ndarray:
    """Transform from a translation and URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    r, p, y = (float(v) for v in rpy)
    return make_T(rot_z(y) @ rot_y(p) @ rot_x(r), np.asarray(xyz, dtype=float))


def rpy_from_R(R: np.ndarray) -> np.ndarray:
    """URDF roll, pitch, yaw (..., 3) of rotations (..., 3, 3); inverse of ``from_xyz_rpy``.

    Equals KUKA's (C, B, A): A about Z, then B about Y', then C about X''.
    """
    R = np.asarray(R, dtype=float)
    pitch = np.arctan2(-R[..., 2, 0], np.hypot(R[..., 0, 0], R[..., 1, 0]))
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    gimbal = np.hypot(R[..., 0, 0], R[..., 1, 0]) < 1e-12
    if np.any(gimbal):  # pitch = ±90°: put the whole rotation into yaw, roll = 0
        yaw = np.where(gimbal, np.arctan2(-R[..., 0, 1], R[..., 1, 1]), yaw)
        roll = np.where(gimbal, 0.0, roll)
    return np.stack([roll, pitch, yaw], axis=-1)


def quat_wxyz_from_R(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) in (w, x, y, z) order with w >= 0 from rotations (..., 3, 3)."""
    R = np.asarray(R, dtype=float)
    m = R.reshape(-1, 3, 3)
    tr = np.trace(m, axis1=1, axis2=2)
    # Shepperd's method: pick the largest of 4w², 4x², 4y², 4z² for numerical stability.
    cand = np.stack([tr, m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    k = np.argmax(cand, axis=1)
    q = np.empty((m.shape[0], 4))
    for case in range(4):
        sel = k == case
        if not np.any(sel):
            continue
        a = m[sel]
        if case == 0:
            s = 2.0 * np.sqrt(1.0 + tr[sel])
            q[sel] = np.stack([0.25 * s, (a[:, 2, 1] - a[:, 1, 2]) / s,
                               (a[:, 0, 2] - a[:, 2, 0]) / s, (a[:, 1, 0] - a[:, 0, 1]) / s], axis=1)
        else:
            i = case - 1
            j, l = (i + 1) % 3, (i + 2) % 3
            s = 2.0 * np.sqrt(1.0 + a[:, i, i] - a[:, j, j] - a[:, l, l])
            qv = np.empty((a.shape[0], 4))
            qv[:, 0] = (a[:, l, j] - a[:, j, l]) / s
            qv[:, 1 + i] = 0.25 * s
            qv[:, 1 + j] = (a[:, j, i] + a[:, i, j]) / s
            qv[:, 1 + l] = (a[:, l, i] + a[:, i, l]) / s
            q[sel] = qv
    q *= np.where(q[:, :1] < 0, -1.0, 1.0)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return q.reshape(R.shape[:-2] + (4,))


def R_from_quat_wxyz(q: np.ndarray) -> np.ndarray:
    """Rotations (..., 3, 3) from quaternions (..., 4) in (w, x, y, z) order (normalised first)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
    ], axis=-1).reshape(q.shape[:-1] + (3, 3))


def quat_xyzw_from_wxyz(q: np.ndarray) -> np.ndarray:
    """Reorder quaternions (..., 4) from (w, x, y, z) to (x, y, z, w)."""
    return np.roll(np.asarray(q, dtype=float), -1, axis=-1)


def quat_wxyz_from_xyzw(q: np.ndarray) -> np.ndarray:
    """Reorder quaternions (..., 4) from (x, y, z, w) to (w, x, y, z)."""
    return np.roll(np.asarray(q, dtype=float), 1, axis=-1)


def rotation_angle(R_a: np.ndarray, R_b: np.ndarray) -> np.ndarray:
    """Angle (...,) in rad of the relative rotation R_aᵀ·R_b, accurate near zero."""
    R = np.swapaxes(R_a, -1, -2) @ R_b
    w = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1)
    s = 0.5 * np.linalg.norm(w, axis=-1)
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(s, c)


def pose_error(T_a: np.ndarray, T_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position error (...,) in m and rotation error (...,) in rad between two batches of poses."""
    dp = np.linalg.norm(T_a[..., :3, 3] - T_b[..., :3, 3], axis=-1)
    return dp, rotation_angle(T_a[..., :3, :3], T_b[..., :3, :3])


def halfway(T_a: np.ndarray, T_b: np.ndarray) -> np.ndarray:
    """Poses (k, 4, 4) half way from T_a to T_b (k, 4, 4): origins averaged, the rotation turned
    half its relative angle (slerp at 1/2)."""
    step = Rotation.from_matrix(np.swapaxes(T_a[:, :3, :3], 1, 2) @ T_b[:, :3, :3]).as_rotvec()
    mid = T_a.copy()
    mid[:, :3, :3] = T_a[:, :3, :3] @ Rotation.from_rotvec(0.5 * step).as_matrix()
    mid[:, :3, 3] = 0.5 * (T_a[:, :3, 3] + T_b[:, :3, 3])
    return mid
