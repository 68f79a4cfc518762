"""RRT-Connect in a planar configuration space with box obstacles: a path found is free on
dense samples of every segment and joins the two ends; a wall with a gap is passed, a wall
without one gives None; the same seed gives the same path."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fpcell.transit.rrt import rrt_connect

LOWER, UPPER, VELOCITY = np.array([-1.0, -1.0]), np.array([1.0, 1.0]), np.array([1.0, 2.0])
A, B = np.array([-0.8, 0.0]), np.array([0.8, 0.0])


def world(boxes):
    """segment_free for axis-aligned boxes (lo (2,), hi (2,)), checked every 1 mm."""
    def inside(q):
        return np.any([np.all((q > lo) & (q < hi), axis=1) for lo, hi in boxes], axis=0) if boxes else \
            np.zeros(len(q), bool)

    def segment_free(p, q):
        n = int(np.ceil(np.abs(q - p).max() / 1e-3)) + 1
        return not inside(p + np.linspace(0, 1, n)[:, None] * (q - p)).any()
    return segment_free


def dense_free(path, segment_free):
    return all(segment_free(p, q) for p, q in zip(path[:-1], path[1:]))


WALL_WITH_GAP = [(np.array([-0.1, -1.5]), np.array([0.1, 0.6]))]  # free only above y = 0.6


def test_a_wall_with_a_gap_is_passed_through_the_gap():
    free = world(WALL_WITH_GAP)
    path = rrt_connect(A, B, free, LOWER, UPPER, VELOCITY, samples=2000)
    assert path is not None
    assert np.array_equal(path[0], A) and np.array_equal(path[-1], B)
    assert dense_free(path, free)
    assert path[:, 1].max() > 0.6  # it went over the wall
    assert np.all((path >= LOWER) & (path <= UPPER))


def test_the_same_seed_gives_the_same_path():
    free = world(WALL_WITH_GAP)
    one = rrt_connect(A, B, free, LOWER, UPPER, VELOCITY, samples=2000, seed=3)
    assert np.array_equal(one, rrt_connect(A, B, free, LOWER, UPPER, VELOCITY, samples=2000, seed=3))


def test_a_closed_wall_gives_none():
    free = world([(np.array([-0.1, -1.5]), np.array([0.1, 1.5]))])
    assert rrt_connect(A, B, free, LOWER, UPPER, VELOCITY, samples=300) is None


boxes = st.lists(st.tuples(st.floats(-0.9, 0.9), st.floats(-0.9, 0.9), st.floats(0.02, 0.4), st.floats(0.02, 0.4)),
                 max_size=6)


@settings(max_examples=40, deadline=None)
@given(boxes)
def test_any_path_found_is_free_and_joins_the_ends(spec):
    obstacles = [(np.array([x, y]), np.array([x + w, y + h])) for x, y, w, h in spec]
    free = world(obstacles)
    if not free(A, A) or not free(B, B):
        return  # an end inside an obstacle: nothing to join
    path = rrt_connect(A, B, free, LOWER, UPPER, VELOCITY, samples=300)
    if path is not None:
        assert np.array_equal(path[0], A) and np.array_equal(path[-1], B)
        assert dense_free(path, free)
