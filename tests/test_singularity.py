"""Singularity measures vanish at the known singular configurations and not elsewhere."""

import math

import numpy as np

from fpcell.kinematics import opw
from fpcell.kinematics.singularity import min_singular_value, opw_measures, planar2r_measure
from urdf_fixtures import ROBOTS, random_q, robot_chain


def q_from_theta(params, theta):
    return np.array(params.signs) * (np.asarray(theta, dtype=float) + np.array(params.offsets))


def test_wrist_and_elbow(tmp_path):
    for name, spec in ROBOTS.items():
        p = spec.params
        psi3 = math.atan2(p.a2, p.c3)
        th = np.array([[0.3, 0.2, 0.9, 0.4, 0.0, 0.1],  # θ5 = 0
                       [0.3, 0.2, -psi3, 0.4, 0.8, 0.1],  # stretched
                       [0.3, 0.2, np.pi - psi3, 0.4, 0.8, 0.1],  # folded
                       [0.3, 0.2, 0.9, 0.4, 0.8, 0.1]])  # regular
        q = q_from_theta(p, th)
        m = opw_measures(p, q)
        assert m.wrist[0] < 1e-15 and m.wrist[1:].min() > 0.5
        assert m.elbow[1] < 1e-12 and m.elbow[2] < 1e-12 and min(m.elbow[0], m.elbow[3]) > 0.1
        s = min_singular_value(robot_chain(tmp_path, name), q)
        assert s[0] < 1e-9 and s[1] < 1e-9 and s[3] > 1e-3


def test_shoulder_wrist_centre_on_axis_1(tmp_path):
    """Pose whose wrist centre is on axis 1: the shoulder measure (m) is zero there."""
    p = ROBOTS["kr210_r2700_2"].params
    T = np.eye(4)[None].copy()
    T[0, :3, :3] = np.diag([1.0, -1.0, -1.0])  # flange z down: wrist centre straight above the tip
    T[0, :3, 3] = [0.0, 0.0, 1.9 - p.c4]
    Q = opw.ik(p, T)[0]
    q = Q[~np.isnan(Q[:, 0])]
    assert len(q) > 0
    m = opw_measures(p, q)
    assert m.shoulder.max() < 1e-12
    assert (min_singular_value(robot_chain(tmp_path, "kr210_r2700_2"), q) < 1e-9).all()
    q0 = random_q(np.random.default_rng(0), 1000)
    c = opw.wrist_centre(p, opw.internal_angles(p, q0))
    np.testing.assert_allclose(opw_measures(p, q0).shoulder, np.hypot(c[:, 0], c[:, 1]), atol=1e-15)


def test_planar2r_measure():
    m = planar2r_measure(np.array([[0.3, 0.0], [0.3, np.pi], [0.3, np.pi / 2], [1.0, -0.5]]))
    np.testing.assert_allclose(m, [0.0, 0.0, 1.0, math.sin(0.5)], atol=1e-15)
