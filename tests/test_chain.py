"""Array chains: folding of fixed joints, FK, link frames, Jacobian, prismatic joints, positioner."""

import numpy as np
import pytest

from fpcell.cell.urdf import chain_between, load_urdf
from fpcell.core import se3
from fpcell.kinematics.chain import Chain
from fpcell.kinematics.positioner import PositionerKinematics
from urdf_fixtures import random_q, robot_chain

POSITIONER = """<robot name="positioner">
  <link name="base"/><link name="tilt"/><link name="slide"/><link name="table"/><link name="flange"/>
  <joint name="axis_1" type="revolute"><parent link="base"/><child link="tilt"/>
    <origin xyz="0 0 0.51" rpy="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="tilt"/><child link="slide"/>
    <origin xyz="0 0.1 0" rpy="0 0.4 0"/><axis xyz="0 0 2"/><limit lower="0" upper="0.5" velocity="0.2" effort="1"/></joint>
  <joint name="table_mount" type="fixed"><parent link="slide"/><child link="table"/><origin xyz="0 0 0.2" rpy="0 0 0.3"/></joint>
  <joint name="axis_2" type="continuous"><parent link="table"/><child link="flange"/>
    <origin xyz="0 0 0.147"/><axis xyz="0 0 1"/></joint>
</robot>
"""


@pytest.fixture()
def positioner_urdf(tmp_path):
    path = tmp_path / "positioner.urdf"
    path.write_text(POSITIONER)
    return path


@pytest.fixture()
def positioner_chain(positioner_urdf):
    return Chain.from_urdf_joints(chain_between(load_urdf(positioner_urdf), "base", "flange"))


def reference_fk(q):
    """The POSITIONER chain composed by hand."""
    T = se3.from_xyz_rpy([0, 0, 0.51], [0.1, 0, 0]) @ se3.make_T(se3.rot_x(q[0]), [0, 0, 0])
    T = T @ se3.from_xyz_rpy([0, 0.1, 0], [0, 0.4, 0]) @ se3.make_T(np.eye(3), [0, 0, q[1]])
    T = T @ se3.from_xyz_rpy([0, 0, 0.2], [0, 0, 0.3]) @ se3.from_xyz_rpy([0, 0, 0.147], [0, 0, 0])
    return T @ se3.make_T(se3.rot_z(q[2]), [0, 0, 0])


def test_kuka_chain_folds_fixed_joints(tmp_path):
    chain = robot_chain(tmp_path, "kr210_r2700_2")
    assert chain.joint_names == tuple(f"joint_a{i}" for i in range(1, 7))
    assert chain.joint_types == ("revolute",) * 6
    assert chain.T_fixed.shape == (6, 4, 4) and chain.axes.shape == (6, 3)
    np.testing.assert_allclose(chain.T_tip, se3.from_xyz_rpy([0.215, 0, 0], [0, np.pi / 2, 0]), atol=1e-15)
    assert chain.link_names[-2:] == ("flange", "tool0") and chain.link_frame[-2:] == (6, 6)
    np.testing.assert_allclose(chain.T_frame_link[-2], se3.make_T(np.eye(3), [0.215, 0, 0]))
    np.testing.assert_allclose(chain.T_frame_link[-1], chain.T_tip)
    assert not chain.T_fixed.flags.writeable


def test_link_frames_are_consistent_with_fk(tmp_path):
    chain = robot_chain(tmp_path, "irb6700_200_260")
    q = random_q(np.random.default_rng(0), 500)
    F = chain.link_frames(q)
    assert F.shape == (500, 7, 4, 4)
    np.testing.assert_allclose(F[:, 0], np.broadcast_to(np.eye(4), (500, 4, 4)))
    np.testing.assert_allclose(F[:, -1] @ chain.T_tip, chain.fk(q), atol=1e-14)
    # frame k+1 = frame k · T_fixed[k] · rotation about axis k
    for k in range(6):
        step = chain.T_fixed[k] @ se3.make_T(se3.rot_axis(chain.axes[k], q[:, k]), np.zeros(3))
        np.testing.assert_allclose(F[:, k + 1], F[:, k] @ step, atol=1e-13)


def test_mixed_chain_with_prismatic_and_continuous(positioner_chain):
    chain = positioner_chain
    assert chain.joint_names == ("axis_1", "slide", "axis_2")
    assert chain.joint_types == ("revolute", "prismatic", "revolute")
    np.testing.assert_allclose(chain.axes[1], [0, 0, 1])
    assert chain.link_names == ("base", "tilt", "slide", "table", "flange")
    assert chain.link_frame == (0, 1, 2, 2, 3)
    q = np.random.default_rng(1).uniform(-1, 1, (50, 3))
    np.testing.assert_allclose(chain.fk(q), [reference_fk(v) for v in q], atol=1e-14)


@pytest.mark.parametrize("which", ["kr6_r700_sixx", "positioner"])
def test_jacobian_matches_finite_differences(which, tmp_path, positioner_chain):
    chain = positioner_chain if which == "positioner" else robot_chain(tmp_path, which)
    rng = np.random.default_rng(2)
    q = rng.uniform(-1.5, 1.5, (20, chain.n_joints))
    J = chain.jacobian(q)
    assert J.shape == (20, 6, chain.n_joints)
    h = 1e-6
    T0 = chain.fk(q)
    for j in range(chain.n_joints):
        dq = np.zeros_like(q)
        dq[:, j] = h
        Tp, Tm = chain.fk(q + dq), chain.fk(q - dq)
        v = (Tp[:, :3, 3] - Tm[:, :3, 3]) / (2 * h)
        dR = (Tp[:, :3, :3] - Tm[:, :3, :3]) / (2 * h) @ np.swapaxes(T0[:, :3, :3], 1, 2)  # skew(ω)
        w = np.stack([dR[:, 2, 1], dR[:, 0, 2], dR[:, 1, 0]], axis=1)
        np.testing.assert_allclose(J[:, :3, j], v, atol=1e-8)
        np.testing.assert_allclose(J[:, 3:, j], w, atol=1e-8)


def test_positioner_kinematics(positioner_chain):
    kin = PositionerKinematics(positioner_chain)
    assert kin.n_axes == 3
    q = np.array([[0.2, 0.1, -0.7]])
    np.testing.assert_allclose(kin.fk(q)[0], reference_fk(q[0]), atol=1e-14)


def test_two_axis_tilt_rotate_positioner(tmp_path):
    """Tilt about x at 0.51 m, faceplate 0.347 m up the rotation axis (§5 generic model)."""
    path = tmp_path / "p.urdf"
    path.write_text("""<robot name="p"><link name="base"/><link name="tilt"/><link name="flange"/>
      <joint name="tilt" type="revolute"><parent link="base"/><child link="tilt"/><origin xyz="0 0 0.51"/>
        <axis xyz="1 0 0"/><limit lower="-2.4" upper="2.4" velocity="1" effort="1"/></joint>
      <joint name="rotate" type="continuous"><parent link="tilt"/><child link="flange"/><origin xyz="0 0 0.347"/>
        <axis xyz="0 0 1"/></joint></robot>""")
    kin = PositionerKinematics(Chain.from_urdf_joints(chain_between(load_urdf(path), "base", "flange")))
    T = kin.fk(np.array([[np.pi / 2, 0.3]]))[0]
    np.testing.assert_allclose(T[:3, 3], [0, -0.347, 0.51], atol=1e-15)
    np.testing.assert_allclose(T[:3, :3], se3.rot_x(np.pi / 2) @ se3.rot_z(0.3), atol=1e-15)


def test_errors(positioner_urdf, positioner_chain):
    joints = chain_between(load_urdf(positioner_urdf), "base", "flange")
    with pytest.raises(ValueError, match="does not follow"):
        Chain.from_urdf_joints((joints[0], joints[2]))
    with pytest.raises(ValueError, match="no moving joint"):
        Chain.from_urdf_joints((joints[2],))
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        positioner_chain.fk(np.zeros((4, 2)))



@pytest.mark.parametrize("which", ["kr6_r700_sixx", "positioner", "kr210-liner", "irb6700-mold"])
def test_compiled_frames_match_the_numpy_reference(which, tmp_path, positioner_chain):
    """The compiled kernel behind link_frames / fk against the vectorised Rodrigues reference,
    revolute and prismatic joints, joint values well beyond ±π."""
    if which == "positioner":
        chain = positioner_chain
    elif which == "kr6_r700_sixx":
        chain = robot_chain(tmp_path, which)
    else:
        from fpcell.cell.model import load_cell
        chain = load_cell(which).robot.chain
    q = np.random.default_rng(7).uniform(-7, 7, (300, chain.n_joints))
    R, p = chain.frames_numpy(q)
    F = chain.link_frames(q)
    np.testing.assert_allclose(F[..., :3, :3], R, atol=1e-13)
    np.testing.assert_allclose(F[..., :3, 3], p, atol=1e-13)
    np.testing.assert_allclose(chain.fk(q), F[:, -1] @ chain.T_tip, atol=1e-13)
