"""The cycle-time certificate: its velocity bound is a lower bound of every verified timing
(ratio ≥ 1, property test), it is tight where velocity alone binds, and it names what binds."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fpcell.motion import JointLimits, retime
from fpcell.motion.certificate import BINDING, TCP, certify, combined, lower_bound
from fpcell.motion.verification import LIMIT_RTOL, SPEED_RTOL, Samples

INF = np.inf


def samples_of(spline, period=1e-3, tcp=None):
    """Dense samples of a spline; the TCP path is the first joint's value along x (m) unless given."""
    t = np.union1d(np.arange(spline.t[0], spline.t[-1], period), spline.t)
    q, qd, qdd, jerk = (spline.evaluate(t, k) for k in range(4))
    x = q[:, :1] if tcp is None else tcp(q)
    pose = np.hstack([x, np.zeros((len(t), 2)), np.ones((len(t), 1)), np.zeros((len(t), 3))])
    return Samples(t, q, qd, qdd, jerk, pose)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 12), J=st.integers(1, 3), cap=st.floats(0.2, 5.0))
def test_ratio_is_at_least_one_for_every_verified_timing(seed, n, J, cap):
    rng = np.random.default_rng(seed)
    q = np.cumsum(rng.normal(scale=0.5, size=(n, J)), axis=0)
    limits = JointLimits(rng.uniform(0.5, 3, J), rng.uniform(1, 10, J), rng.uniform(5, 50, J))
    chords = np.abs(np.diff(q[:, 0]))  # the TCP moves with joint 0 (m per rad)
    floor = chords / cap
    res = retime(q, limits, np.maximum(rng.uniform(0.1, 1.0, n - 1), floor), min_interval=floor,
                 zero_end_acceleration=True)
    assert max(res.velocity_ratio, res.acceleration_ratio, res.jerk_ratio) <= 1 + 1e-9
    c = certify(samples_of(res.spline), res.t, q, chords, np.full(n - 1, cap), limits,
                [f"j{k}" for k in range(J)], planned=1.0)
    assert c.ratio >= 1.0
    assert c.time == pytest.approx(res.t[-1])
    whole = combined([c, c], gaps=0.5, planned=2.0)
    assert whole.ratio >= 1.0 and whole.time == pytest.approx(2 * c.time + 0.5)


def test_bound_is_the_slowest_joint_or_the_tcp_per_interval():
    q = np.array([[0.0, 0.0], [1.0, 0.1], [1.5, 1.1]])
    velocity = np.array([2.0, 1.0])
    chords = np.array([0.2, 0.3])
    caps = np.array([0.1, INF])
    # interval 0: joint 0.5 s, TCP 2 s; interval 1: joint 1 (1.0 s) beats joint 0 (0.25 s); each
    # limit with the verification's allowance
    expected = 2.0 / (1 + SPEED_RTOL) + 1.0 / (1 + LIMIT_RTOL)
    assert lower_bound(q, chords, caps, velocity) == pytest.approx(expected, rel=1e-12)


def test_names_what_binds():
    """A long move without jerk or acceleration limits to speak of runs at its velocity limit: the
    certificate is nearly tight (a spline through fixed knots starting at rest needs a few
    intervals to reach speed) and says velocity binds on that joint."""
    q = np.linspace(0, 1, 41)[:, None] * [1.0, 0.1]
    limits = JointLimits([1.0, 1.0], [1e3, 1e3], [1e6, 1e6])
    res = retime(q, limits, np.full(40, 0.05), k_J=0.0, zero_end_acceleration=True, spacing=(30, 10, 5))
    c = certify(samples_of(res.spline, tcp=lambda q: 1e-3 * q[:, :1]), res.t, q, np.full(40, 2.5e-5),
                np.full(40, INF), limits, ["a", "b"], planned=1.0)
    assert 1.0 <= c.ratio < 1.08
    top = c.summary()["binds"][0]
    assert (top["joint"], top["limit"]) == ("a", "velocity") and top["share"] > 0.8
    assert c.binding[("b", "velocity")] == 0 and c.binding[(TCP, "speed")] == 0
    assert BINDING == 0.95
