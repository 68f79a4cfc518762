"""Serial kinematic chains compiled to arrays, with batched FK, link frames and Jacobians.

A chain has J moving joints (revolute or prismatic). Fixed joints are folded into the
neighbouring transforms. Moving frame k (k = 0…J) is the base frame for k = 0 and the frame of
the child link of moving joint k−1 otherwise (the URDF joint frame, which moves with the joint).
Joint values in rad (revolute) or m (prismatic).
"""

from dataclasses import dataclass

import numpy as np
from numba import njit

from fpcell.core import se3

JOINT_TYPES = ("revolute", "prismatic")


@dataclass(frozen=True, eq=False)
class Chain:
    """A serial chain as arrays.

    ``T_fixed[j]`` (J, 4, 4): origin of moving joint j in moving frame j (fixed joints before
    it folded in); ``axes[j]`` (J, 3): unit axis in joint j's frame; ``T_tip`` (4, 4): the tip
    in the last moving frame. ``link_names`` (L,) are all links on the path base → tip, link i
    rigidly carried by moving frame ``link_frame[i]`` at ``T_frame_link[i]`` (L, 4, 4).
    """

    joint_names: tuple[str, ...]
    joint_types: tuple[str, ...]
    T_fixed: np.ndarray
    axes: np.ndarray
    T_tip: np.ndarray
    link_names: tuple[str, ...]
    link_frame: tuple[int, ...]
    T_frame_link: np.ndarray

    @classmethod
    def from_urdf_joints(cls, joints) -> "Chain":
        """Compile an ordered path of joints (``fpcell.cell.urdf.UrdfJoint``, e.g. from
        ``chain_between``); 'continuous' joints become 'revolute'."""
        if not joints:
            raise ValueError("a chain needs at least one joint")
        names, types, T_fixed, axes = [], [], [], []
        links, link_frame, T_frame_link = [joints[0].parent], [0], [np.eye(4)]
        T_acc = np.eye(4)  # current link in the last moving frame
        for prev, j in zip((None,) + tuple(joints[:-1]), joints):
            if prev is not None and j.parent != prev.child:
                raise ValueError(f"joint '{j.name}' does not follow '{prev.name}' (parent '{j.parent}', "
                                 f"expected '{prev.child}')")
            T_acc = T_acc @ j.T_parent_joint
            if j.type == "fixed":
                link_frame.append(len(names))
                T_frame_link.append(T_acc)
            else:
                names.append(j.name)
                types.append("prismatic" if j.type == "prismatic" else "revolute")
                T_fixed.append(T_acc)
                axes.append(np.asarray(j.axis, dtype=float) / np.linalg.norm(j.axis))
                T_acc = np.eye(4)
                link_frame.append(len(names))
                T_frame_link.append(T_acc)
            links.append(j.child)
        if not names:
            raise ValueError("the chain has no moving joint")
        return cls(tuple(names), tuple(types), _ro(T_fixed), _ro(axes), _ro(T_acc),
                   tuple(links), tuple(link_frame), _ro(T_frame_link))

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def _revolute(self) -> np.ndarray:
        return np.array([t == "revolute" for t in self.joint_types])

    def link_frames(self, q) -> np.ndarray:
        """Moving frames (N, J+1, 4, 4) in the base frame for joint values q (N, J): index 0 is the
        base, index j+1 the child link of moving joint j (0-based); links carried by frame k are
        those with ``link_frame == k``, at ``frame @ T_frame_link``."""
        R, p = self._frames(q)
        return se3.make_T(R, p)

    def fk(self, q) -> np.ndarray:
        """Tip poses T_base_tip (N, 4, 4) for joint values q (N, J)."""
        R, p = self._frames(q, last_only=True)
        return se3.make_T(R, p) @ self.T_tip

    def jacobian(self, q) -> np.ndarray:
        """Geometric Jacobians (N, 6, J) of the tip, rows (v_x, v_y, v_z, ω_x, ω_y, ω_z) in the
        base frame: linear velocity of the tip point in m/s and angular velocity in rad/s per
        unit joint speed."""
        R, p = self._frames(q)
        z = np.einsum("njab,jb->nja", R[:, 1:], self.axes)  # joint axes in the base frame
        p_tip = p[:, -1] + R[:, -1] @ self.T_tip[:3, 3]
        revolute = self._revolute[:, None]
        lin = np.where(revolute, np.cross(z, p_tip[:, None, :] - p[:, 1:]), z)
        ang = np.where(revolute, z, 0.0)
        return np.concatenate([lin, ang], axis=2).transpose(0, 2, 1)

    def _frames(self, q, last_only: bool = False):
        """Rotations (N, J+1, 3, 3) and origins (N, J+1, 3) of the moving frames (or only the
        last), by the compiled ``_frames_kernel``; ``frames_numpy`` is its reference."""
        q = self._checked(q)
        n, J = q.shape
        R, p = np.empty((n, J + 1, 3, 3)), np.empty((n, J + 1, 3))
        _frames_kernel(q, np.ascontiguousarray(self.T_fixed[:, :3, :3]), np.ascontiguousarray(self.T_fixed[:, :3, 3]),
                       np.ascontiguousarray(self.axes), self._revolute, R, p)
        return (R[:, -1], p[:, -1]) if last_only else (R, p)

    def frames_numpy(self, q):
        """The vectorised reference of ``_frames`` (rotations (N, J+1, 3, 3), origins (N, J+1, 3))."""
        q = self._checked(q)
        n = q.shape[0]
        R_loc, p_loc = self._local(q)
        R = np.broadcast_to(np.eye(3), (n, 3, 3))
        p = np.zeros((n, 3))
        Rs, ps = [R], [p]
        for j in range(self.n_joints):
            p = p + np.einsum("nab,nb->na", R, p_loc[:, j])
            R = R @ R_loc[:, j]
            Rs.append(R)
            ps.append(p)
        return np.stack(Rs, axis=1), np.stack(ps, axis=1)

    def _checked(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.ndim != 2 or q.shape[1] != self.n_joints:
            raise ValueError(f"q must have shape (N, {self.n_joints}), got {q.shape}")
        return q

    def _local(self, q):
        """Rotations (N, J, 3, 3) and translations (N, J, 3) of each moving frame in the previous one."""
        k = self.axes
        K = np.zeros((self.n_joints, 3, 3))
        K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
        K -= K.transpose(0, 2, 1)
        R0 = self.T_fixed[:, :3, :3]
        qr = np.where(self._revolute, q, 0.0)[:, :, None, None]
        qp = np.where(self._revolute, 0.0, q)[:, :, None]
        # Rodrigues: R0·exp(θK) = R0 + sinθ·R0K + (1−cosθ)·R0K²
        R = R0 + np.sin(qr) * (R0 @ K) + (1.0 - np.cos(qr)) * (R0 @ K @ K)
        p = self.T_fixed[:, :3, 3] + qp * np.einsum("jab,jb->ja", R0, k)
        return R, p


@njit(cache=True)
def _frames_kernel(q, R0, p0, axes, revolute, R_out, p_out):
    """Moving frames into R_out (N, J+1, 3, 3), p_out (N, J+1, 3) for joint values q (N, J): joint
    j's frame in the previous one is R0[j]·exp(θK) (Rodrigues, K the axis' cross matrix) at
    p0[j] for revolute joints, R0[j] at p0[j] + q·R0[j]·axis for prismatic ones."""
    n, J = q.shape
    R0K, R0KK, R0k = np.empty((J, 3, 3)), np.empty((J, 3, 3)), np.empty((J, 3))
    for j in range(J):
        x, y, z = axes[j]
        K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
        R0K[j] = R0[j] @ K
        R0KK[j] = R0K[j] @ K
        R0k[j] = R0[j] @ axes[j]
    local = np.empty((3, 3))
    offset = np.empty(3)
    for i in range(n):
        R_out[i, 0] = np.eye(3)
        p_out[i, 0] = 0.0
        for j in range(J):
            s = np.sin(q[i, j]) if revolute[j] else 0.0
            c = 1.0 - np.cos(q[i, j]) if revolute[j] else 0.0
            d = 0.0 if revolute[j] else q[i, j]
            for a in range(3):
                for b in range(3):
                    local[a, b] = R0[j, a, b] + s * R0K[j, a, b] + c * R0KK[j, a, b]
                offset[a] = p0[j, a] + d * R0k[j, a]
            R, p = R_out[i, j], p_out[i, j]
            for a in range(3):
                p_out[i, j + 1, a] = p[a] + R[a, 0] * offset[0] + R[a, 1] * offset[1] + R[a, 2] * offset[2]
                for b in range(3):
                    R_out[i, j + 1, a, b] = R[a, 0] * local[0, b] + R[a, 1] * local[1, b] + R[a, 2] * local[2, b]


def _ro(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a
