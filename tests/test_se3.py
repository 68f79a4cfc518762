"""SE(3) helpers: quaternion and roll-pitch-yaw round trips, inverses, rotation angles."""

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from fpcell.core import se3

unit = st.floats(-1.0, 1.0, allow_nan=False)
quaternions = st.tuples(unit, unit, unit, unit).filter(lambda q: np.linalg.norm(q) > 1e-3)
angles = st.floats(-np.pi, np.pi, allow_nan=False)


@settings(max_examples=200)
@given(quaternions)
def test_quaternion_round_trip(q):
    R = se3.R_from_quat_wxyz(np.array(q))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) > 0
    q_back = se3.quat_wxyz_from_R(R)
    assert q_back[0] >= 0 and np.isclose(np.linalg.norm(q_back), 1.0)
    np.testing.assert_allclose(se3.R_from_quat_wxyz(q_back), R, atol=1e-12)
    q_ref = np.array(q) / np.linalg.norm(q)
    assert min(np.abs(q_back - q_ref).max(), np.abs(q_back + q_ref).max()) < 1e-9


@settings(max_examples=200)
@given(quaternions)
def test_quaternion_order_matches_scipy(q):
    q = np.array(q) / np.linalg.norm(q)
    R = se3.R_from_quat_wxyz(q)
    np.testing.assert_allclose(Rotation.from_quat(se3.quat_xyzw_from_wxyz(q)).as_matrix(), R, atol=1e-12)
    np.testing.assert_allclose(se3.quat_wxyz_from_xyzw(se3.quat_xyzw_from_wxyz(q)), q)


@settings(max_examples=200)
@given(angles, st.floats(-np.pi / 2, np.pi / 2, allow_nan=False), angles)
def test_rpy_round_trip(roll, pitch, yaw):
    T = se3.from_xyz_rpy([1.0, -2.0, 0.5], [roll, pitch, yaw])
    np.testing.assert_allclose(T[:3, :3], Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix(), atol=1e-12)
    rpy = se3.rpy_from_R(T[:3, :3])
    np.testing.assert_allclose(se3.from_xyz_rpy(T[:3, 3], rpy), T, atol=1e-9)
    assume(abs(abs(pitch) - np.pi / 2) > 1e-3 and abs(abs(roll) - np.pi) > 1e-9 and abs(abs(yaw) - np.pi) > 1e-9)
    np.testing.assert_allclose(rpy, [roll, pitch, yaw], atol=1e-9)


def test_rpy_gimbal_lock_puts_everything_in_yaw():
    R = se3.from_xyz_rpy([0, 0, 0], [0.3, np.pi / 2, 0.2])[:3, :3]
    rpy = se3.rpy_from_R(R)
    assert rpy[0] == 0.0
    np.testing.assert_allclose(se3.from_xyz_rpy([0, 0, 0], rpy)[:3, :3], R, atol=1e-12)


@settings(max_examples=100)
@given(quaternions, st.tuples(unit, unit, unit))
def test_inverse_and_pose_error(q, p):
    T = se3.make_T(se3.R_from_quat_wxyz(np.array(q)), np.array(p) * 3)
    np.testing.assert_allclose(se3.inv(T) @ T, np.eye(4), atol=1e-12)
    dp, dr = se3.pose_error(T, T)
    assert dp < 1e-15 and dr < 1e-12


@settings(max_examples=100)
@given(st.tuples(unit, unit, unit).filter(lambda a: np.linalg.norm(a) > 1e-3), st.floats(0.0, 3.1))
def test_rotation_angle_and_axis(axis, a):
    R = se3.rot_axis(np.array(axis), a)
    np.testing.assert_allclose(se3.rotation_angle(np.eye(3), R), a, atol=1e-12)
    np.testing.assert_allclose(R, Rotation.from_rotvec(np.array(axis) / np.linalg.norm(axis) * a).as_matrix(),
                               atol=1e-12)


def test_batched_shapes():
    q = np.random.default_rng(0).normal(size=(5, 7, 4))
    R = se3.R_from_quat_wxyz(q)
    assert R.shape == (5, 7, 3, 3) and se3.quat_wxyz_from_R(R).shape == (5, 7, 4)
    assert se3.rpy_from_R(R).shape == (5, 7, 3)
