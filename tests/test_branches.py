"""Multi-turn variants (fixed layout), limit masks and angle wrapping."""

import itertools

import numpy as np
from hypothesis import given, settings, strategies as st

from fpcell.kinematics import opw
from fpcell.kinematics.branches import multi_turn_joints, turn_variants, within_limits, wrap
from urdf_fixtures import ROBOTS

TWO_PI = 2 * np.pi


def test_wrap():
    a = np.array([0.0, np.pi, -np.pi, 3 * np.pi, -3 * np.pi + 0.1, 7.0, -7.0])
    np.testing.assert_allclose(wrap(a), [0, np.pi, np.pi, np.pi, np.pi + 0.1 - TWO_PI, 7 - TWO_PI, TWO_PI - 7])
    r = np.random.default_rng(0).uniform(-20, 20, 100_000)
    w = wrap(r)
    assert (w > -np.pi).all() and (w <= np.pi).all()
    np.testing.assert_allclose(np.round((r - w) / TWO_PI), (r - w) / TWO_PI, atol=1e-12)


def test_layout_formula():
    """KR 210: A1 (±185°), A4, A6 (±350°) are multi-turn → V = 27, index b·V + v."""
    spec = ROBOTS["kr210_r2700_2"]
    joints = multi_turn_joints(spec.lower, spec.upper)
    np.testing.assert_array_equal(joints, [0, 3, 5])
    q = np.random.default_rng(1).uniform(-np.pi, np.pi, (4, 8, 6))
    out = turn_variants(q, spec.lower, spec.upper)
    assert out.shape == (4, 8 * 27, 6)
    for b in (0, 5):
        for k in itertools.product((-1, 0, 1), repeat=3):
            v = sum((ki + 1) * 3 ** (2 - i) for i, ki in enumerate(k))
            expected = q[:, b].copy()
            expected[:, joints] += TWO_PI * np.array(k)
            np.testing.assert_allclose(out[:, b * 27 + v], expected, atol=0)
    np.testing.assert_array_equal(out[:, 13::27], q)  # v = (V − 1)/2 is the unshifted branch


def test_no_multi_turn_joint_is_identity_and_nan_stays():
    q = np.random.default_rng(2).uniform(-np.pi, np.pi, (3, 2, 2))
    q[0, 1] = np.nan
    out = turn_variants(q, [-3, -3], [3, 3])
    np.testing.assert_array_equal(out, q)
    np.testing.assert_array_equal(within_limits(out, [-3, -3], [3, 3]), np.isfinite(q).all(axis=-1))


def test_irb6700_variants():
    spec = ROBOTS["irb6700_200_260"]
    np.testing.assert_array_equal(multi_turn_joints(spec.lower, spec.upper), [3, 5])  # ±300°, ±360°
    assert turn_variants(np.zeros((1, 8, 6)), spec.lower, spec.upper).shape == (1, 72, 6)


def test_within_limits():
    lower, upper = np.array([-1.0, 0.0]), np.array([1.0, 2.0])
    q = np.array([[[0.0, 1.0], [1.0, 2.0], [1.0001, 1.0], [0.0, -0.1], [np.nan, 1.0]]])
    np.testing.assert_array_equal(within_limits(q, lower, upper), [[True, True, False, False, False]])


def test_multi_turn_targets_are_found():
    """Joint vectors beyond ±180° (within the KR 210 limits) are among the masked variants."""
    spec = ROBOTS["kr210_r2700_2"]
    rng = np.random.default_rng(3)
    q = rng.uniform(spec.lower, spec.upper, (500, 6))
    q[:, 4] = rng.choice([-1, 1], 500) * rng.uniform(0.1, 2.0, 500)  # keep away from θ5 = 0
    Q = turn_variants(opw.ik(spec.params, opw.fk(spec.params, q)), spec.lower, spec.upper)
    ok = within_limits(Q, spec.lower, spec.upper)
    err = np.where(ok, np.abs(Q - q[:, None]).max(axis=-1), np.inf).min(axis=1)
    regular = np.abs(np.sin(q[:, 2] + np.arctan2(spec.params.a2, spec.params.c3))) > 1e-4
    assert err[regular].max() < 1e-9
    assert (np.abs(q[:, 3]) > np.pi).any()


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=30, deadline=None)
def test_turn_mask_equals_explicit_variants(seed):
    from fpcell.kinematics.branches import turn_mask
    rng = np.random.default_rng(seed)
    lower = np.radians([-185, -140, -120, -350, -125, -350])
    upper = np.radians([185, -5, 168, 350, 125, 350])
    q = wrap(rng.uniform(-np.pi, np.pi, size=(50, 8, 6)))
    q[rng.random((50, 8)) < 0.1] = np.nan
    expected = within_limits(turn_variants(q, lower, upper), lower, upper).reshape(50, 8, -1)
    mask = turn_mask(q, lower, upper)
    bits = (mask[..., None] >> np.arange(expected.shape[-1])) & 1
    assert np.array_equal(bits.astype(bool), expected)
