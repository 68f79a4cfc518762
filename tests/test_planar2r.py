"""Planar 2R arm: FK, both IK branches with fixed meaning, unreachable targets."""

import numpy as np
import pytest

from fpcell.kinematics import planar2r
from fpcell.kinematics.branches import wrap

L1, L2 = 0.7, 0.45


def test_fk_known_poses():
    T = planar2r.fk(L1, L2, np.array([[0.0, 0.0], [np.pi / 2, -np.pi / 2]]))
    np.testing.assert_allclose(T[0, :3, 3], [L1 + L2, 0, 0], atol=1e-15)
    np.testing.assert_allclose(T[1, :3, 3], [L2, L1, 0], atol=1e-15)
    np.testing.assert_allclose(T[1, :3, :3], np.eye(3), atol=1e-15)  # x along link 2


def test_round_trip_and_both_branches():
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (10_000, 2))
    p = planar2r.fk(L1, L2, q)[:, :3, 3]
    Q = planar2r.ik(L1, L2, p)
    assert Q.shape == (10_000, 2, 2) and np.isfinite(Q).all()
    for b in range(2):
        np.testing.assert_allclose(planar2r.fk(L1, L2, Q[:, b])[:, :3, 3], p, atol=1e-12)
    assert (Q[:, 0, 1] <= 0).all() and (Q[:, 1, 1] >= 0).all()  # 0 elbow-up, 1 elbow-down
    regular = np.abs(np.sin(q[:, 1])) > 1e-6
    err = np.abs(wrap(Q - q[:, None])).max(axis=-1).min(axis=1)
    assert err[regular].max() < 1e-9
    # elbow-up: seen from +Z the elbow is left of the base → target line
    elbow = np.stack([L1 * np.cos(Q[:, 0, 0]), L1 * np.sin(Q[:, 0, 0])], axis=1)
    side = p[:, 0] * elbow[:, 1] - p[:, 1] * elbow[:, 0]
    assert (side[regular] > 0).all()


def test_z_ignored_boundary_and_unreachable():
    p = np.array([[0.5, 0.4, 9.0], [L1 + L2, 0.0, 0.0], [L1 - L2, 0.0, 0.0], [2.0, 0.0, 0.0], [0.1, 0.0, 0.0]])
    Q = planar2r.ik(L1, L2, p)
    np.testing.assert_allclose(Q[0], planar2r.ik(L1, L2, p[:1, :2])[0])
    np.testing.assert_allclose(Q[1], [[0, 0], [0, 0]], atol=1e-7)  # stretched: both branches meet
    np.testing.assert_allclose(np.abs(Q[2, :, 1]), np.pi, atol=1e-7)  # folded
    assert np.isnan(Q[3:]).all()  # too far, too close


def test_stretched_and_folded_are_solved():
    q = np.random.default_rng(1).uniform(-np.pi, np.pi, (10_000, 2))
    q[:, 1] = np.where(q[:, 1] > 0, 0.0, np.pi)
    p = planar2r.fk(L1, L2, q)[:, :3, 3]
    Q = planar2r.ik(L1, L2, p)
    assert np.isfinite(Q).all()
    for b in range(2):
        np.testing.assert_allclose(planar2r.fk(L1, L2, Q[:, b])[:, :3, 3], p, atol=1e-12)


def test_shape_errors():
    with pytest.raises(ValueError):
        planar2r.ik(L1, L2, np.zeros((3, 4)))
    with pytest.raises(ValueError):
        planar2r.fk(L1, L2, np.zeros(2))
