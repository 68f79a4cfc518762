"""Course sequencing: never worse than the given order, exact for small n (brute force), the
heuristic too on random costs; the estimate from configurations."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fpcell.motion.spline import fit_at_rest
from fpcell.transit.config import Sequencing
from fpcell.transit.sequence import sequence_courses, sequence_plies, tour_time, transit_costs

MODES = (Sequencing.SAME, Sequencing.ALTERNATE, Sequencing.CHOSEN)


def random_costs(seed: int, n: int) -> np.ndarray:
    """Costs from random configurations (a metric like the real estimate), with noise so that
    the two directions of a course are not mirror images."""
    rng = np.random.default_rng(seed)
    start, end = rng.uniform(-3, 3, (n, 2, 4)), rng.uniform(-3, 3, (n, 2, 4))
    return transit_costs(start, end, np.ones(4), fixed=rng.uniform(0, 1)) + rng.uniform(0, 0.5, (n, 2, n, 2))


def allowed(mode, reverse) -> bool:
    d = np.asarray(reverse, dtype=int)
    if mode is Sequencing.SAME:
        return bool(np.all(d == d[0]))
    if mode is Sequencing.ALTERNATE:
        return bool(np.all(np.diff(d) != 0))
    return True


def brute_force(C, mode) -> float:
    n = C.shape[0]
    return min(tour_time(C, order, rev) for order in itertools.permutations(range(n))
               for rev in itertools.product((0, 1), repeat=n) if allowed(mode, rev))


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("n", [1, 2, 4, 6])
def test_exact_equals_brute_force(mode, n):
    for seed in range(3):
        C = random_costs(seed, n)
        seq = sequence_courses(C, mode)
        assert seq.method == "exact"
        assert allowed(mode, seq.reverse)
        assert sorted(seq.order.tolist()) == list(range(n))
        assert seq.time == pytest.approx(tour_time(C, seq.order, seq.reverse))
        assert seq.time == pytest.approx(brute_force(C, mode), abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 14), mode=st.sampled_from(MODES),
       exact_max=st.sampled_from([0, 8]))
def test_never_worse_than_given_order(seed, n, mode, exact_max):
    C = random_costs(seed, n)
    given_reverse = np.random.default_rng(seed + 1).random(n) < 0.5
    seq = sequence_courses(C, mode, given_reverse, exact_max=exact_max)
    assert sorted(seq.order.tolist()) == list(range(n))
    assert allowed(mode, seq.reverse)
    assert seq.time <= seq.baseline_time + 1e-9
    assert seq.time == pytest.approx(tour_time(C, seq.order, seq.reverse))
    if mode is Sequencing.CHOSEN:  # the given directions are a choice too
        assert seq.time <= seq.given_time + 1e-9 and seq.saved >= -1e-9


def test_heuristic_finds_the_optimum_of_an_easy_ply():
    """Courses on a line, given in shuffled order: the best tour walks along the line."""
    n = 20
    x = np.random.default_rng(3).permutation(n).astype(float)
    start = np.stack([x, x + 0.5], axis=1)[..., None]  # forward starts at x, ends at x + 0.5
    end = np.stack([x + 0.5, x], axis=1)[..., None]
    C = transit_costs(start, end, np.ones(1))
    seq = sequence_courses(C, Sequencing.CHOSEN, exact_max=0)
    assert seq.method == "heuristic"
    assert seq.time == pytest.approx(n - 1 - 0.5 * (n - 1))  # 0.5 per step between neighbours
    assert seq.saved > 0


def test_given_mode_keeps_the_path():
    C = random_costs(0, 5)
    rev = np.array([0, 1, 0, 1, 0], dtype=bool)
    seq = sequence_courses(C, Sequencing.GIVEN, rev)
    assert seq.order.tolist() == list(range(5)) and seq.reverse.tolist() == rev.tolist()
    assert seq.time == seq.given_time and seq.saved == 0


def test_costs_are_the_slowest_joint_plus_fixed():
    start = np.zeros((2, 2, 2))
    end = np.zeros((2, 2, 2))
    end[0, 0] = [1.0, 3.0]
    C = transit_costs(start, end, np.array([1.0, 6.0]), fixed=2.0)
    assert C[0, 0, 1, 0] == pytest.approx(1.0 + 2.0)
    assert np.isinf(C[0, 0, 0, 1]) and np.isinf(C[1, 1, 1, 0])


def test_costs_with_acceleration_and_jerk_are_the_rest_to_rest_spline():
    """The time at which fp-smooth's rest-to-rest spline of the move meets the tightest limit; the
    spline at that time touches it (and no other limit is exceeded)."""
    start, end = np.zeros((2, 2, 1)), np.zeros((2, 2, 1))
    end[0, 0] = [9.0]   # v = 1, a = 9, j = 1000: velocity binds, 2.25·9/1 = 20.25 s
    end[1, 0] = [1.0]   # v = 1: 2.25 s; a: sqrt(9·1/9) = 1 s; j: cbrt(54/1000) = 0.38 s
    v, a, j = np.array([1.0]), np.array([9.0]), np.array([1000.0])
    C = transit_costs(start, end, v, acceleration=a, jerk=j)
    assert C[0, 0, 1, 0] == pytest.approx(20.25) and C[1, 0, 0, 0] == pytest.approx(2.25)
    for d, limits in ((0.01, (10.0, 1.0, 1e6)), (1e-4, (10.0, 1e6, 1.0))):  # acceleration, then jerk binds
        end[1, 0] = [d]
        T = transit_costs(start, end, *[np.array([x]) for x in limits[:1]], acceleration=np.array([limits[1]]),
                          jerk=np.array([limits[2]]))[1, 0, 0, 0]
        spline = fit_at_rest(np.array([0.0, T]), np.array([[0.0], [d]]))
        t = np.linspace(0.0, T, 20001)
        peaks = [np.abs(spline.evaluate(t, k)).max() / lim for k, lim in zip((1, 2, 3), limits)]
        assert max(peaks) == pytest.approx(1.0, rel=1e-3)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), sizes=st.lists(st.integers(1, 5), min_size=1, max_size=4),
       mode=st.sampled_from(MODES), exact_max=st.sampled_from([0, 8]))
def test_plies_stay_plies(seed, sizes, mode, exact_max):
    """Each ply's courses are laid together, the plies in the order of their first course (here
    interleaved in the given order), the mode holds within each ply, and the result is never
    worse than the given order regrouped by ply."""
    rng = np.random.default_rng(seed)
    plies = rng.permutation(np.repeat([f"ply{k}" for k in range(len(sizes))], sizes))
    n = len(plies)
    C = random_costs(seed, n)
    seq = sequence_plies(C, plies, mode, rng.random(n) < 0.5, exact_max=exact_max)
    assert sorted(seq.order.tolist()) == list(range(n))
    laid = plies[seq.order]
    blocks = [label for k, label in enumerate(laid) if k == 0 or laid[k - 1] != label]
    assert blocks == list(dict.fromkeys(plies))  # contiguous, in their given order
    for label in blocks:
        assert allowed(mode, seq.reverse[laid == label])
    assert seq.time <= seq.baseline_time + 1e-9
    assert seq.time == pytest.approx(tour_time(C, seq.order, seq.reverse))
