"""Order and direction of the courses of a ply, minimising the non-productive time.

Course i laid in direction d (0 = as in the path, 1 = reversed) starts at configuration
``start[i, d]`` and ends at ``end[i, d]`` (J,) rad. The time between course (i, d) and the next
(j, e) is estimated as ``C[i, d, j, e]`` = the slowest joint's |Δq|/v_max (or its rest-to-rest
time under acceleration and jerk limits, in the shape fp-smooth times a straight move in) from
end[i, d] to start[j, e], plus the fixed retract and approach time (``transit_costs``); any other
(n, 2, n, 2) cost array, e.g. from planned and timed transits, works as well.

``sequence_plies`` keeps the courses of each ply together and the plies in their given order (a
ply boundary is where a program may pause). The sequencing mode (``Sequencing``) constrains the directions: GIVEN keeps the path's order and
directions; SAME lays every course in one direction, ALTERNATE alternates along the sequence (either
starting direction), CHOSEN picks each one. Up to ``exact_max`` courses the order is exact (dynamic
programming over subsets, states (set, last course, its direction)); above, nearest neighbour then
2-opt and or-opt moves, each order's directions chosen optimally for the mode (for CHOSEN by a
two-state Viterbi pass). The result is never worse than the given order under the same mode.
"""

from dataclasses import dataclass

import numpy as np
from numba import njit

from fpcell.transit.config import Sequencing


@dataclass(frozen=True)
class Sequence:
    """The chosen ``order`` (n,) of course indices and ``reverse`` (n,) bool per position; ``time``
    s, its non-productive time; ``given_time`` s, the given order and directions; ``baseline_time``
    s, the given order with the directions the mode allows chosen at best (``time`` ≤ it);
    ``method``: "given", "exact" or "heuristic"."""

    order: np.ndarray
    reverse: np.ndarray
    time: float
    given_time: float
    baseline_time: float
    method: str

    @property
    def saved(self) -> float:
        """Non-productive time saved against the given order and directions (s)."""
        return self.given_time - self.time


# Peaks of the rest-to-rest spline fp-smooth fits through a straight move of d in time T
# (``fit_at_rest`` through two knots: v, a and jerk 0 at both ends): velocity, acceleration and
# jerk reach these multiples of d/T, d/T², d/T³.
REST_SPLINE_PEAKS = (2.25, 9.0, 54.0)


def transit_costs(start: np.ndarray, end: np.ndarray, velocity: np.ndarray, fixed: float = 0.0,
                  acceleration: np.ndarray | None = None, jerk: np.ndarray | None = None) -> np.ndarray:
    """Estimated times C (n, 2, n, 2) s from end[i, d] to start[j, e] (both (n, 2, J) rad): the
    slowest joint at ``velocity`` (J,) rad/s plus ``fixed`` s; the diagonal i = j is inf. With
    ``acceleration`` and ``jerk`` (J,) rad/s², rad/s³, each joint's time is the shortest T at
    which the rest-to-rest spline of a straight move stays within all three limits
    (``REST_SPLINE_PEAKS``): max(2.25·|Δq|/v, sqrt(9·|Δq|/a), cbrt(54·|Δq|/j))."""
    dq = np.abs(end[:, :, None, None, :] - start[None, None, :, :, :])
    if acceleration is None or jerk is None:
        t = dq / velocity
    else:
        kv, ka, kj = REST_SPLINE_PEAKS
        t = np.maximum(kv * dq / velocity, np.maximum(np.sqrt(ka * dq / acceleration), np.cbrt(kj * dq / jerk)))
    C = t.max(axis=-1) + fixed
    idx = np.arange(len(start))
    C[idx, :, idx, :] = np.inf
    return C


def tour_time(C: np.ndarray, order, reverse) -> float:
    """Non-productive time (s) of laying the courses in ``order`` with directions ``reverse``."""
    order, d = np.asarray(order), np.asarray(reverse, dtype=int)
    return float(C[order[:-1], d[:-1], order[1:], d[1:]].sum())


def sequence_courses(C: np.ndarray, mode: Sequencing, given_reverse=None, exact_max: int = 12) -> Sequence:
    """Order and directions of n courses with transit costs C (n, 2, n, 2) s under ``mode``;
    ``given_reverse`` (n,) bool: the path's directions (default all forward)."""
    n = C.shape[0]
    given = np.arange(n)
    given_reverse = np.zeros(n, dtype=bool) if given_reverse is None else np.asarray(given_reverse, dtype=bool)
    given_time = tour_time(C, given, given_reverse)
    if mode is Sequencing.GIVEN:
        return Sequence(given, given_reverse, given_time, given_time, given_time, "given")
    baseline_time, baseline_reverse = _best_directions(C, given, mode)
    if n <= exact_max:
        order, reverse = _exact(C, mode)
        method = "exact"
    else:
        order, reverse = _heuristic(C, mode, given)
        method = "heuristic"
    time = tour_time(C, order, reverse)
    if time > baseline_time:
        order, reverse, time = given, baseline_reverse, baseline_time
    return Sequence(order, reverse, time, given_time, baseline_time, method)


def sequence_plies(C: np.ndarray, plies, mode: Sequencing, given_reverse=None, exact_max: int = 12) -> Sequence:
    """``sequence_courses`` with the courses of a ply laid together and the plies in the order of
    their first course (``plies`` (n,): each course's ply): each ply is sequenced among its own
    courses and the plies are joined in order; never worse than the given order regrouped by ply
    with the directions the mode allows chosen at best (``baseline_time``). GIVEN keeps the given
    order as it is."""
    labels = list(dict.fromkeys(plies))
    if len(labels) == 1 or mode is Sequencing.GIVEN:
        return sequence_courses(C, mode, given_reverse, exact_max)
    n = C.shape[0]
    given_reverse = np.zeros(n, dtype=bool) if given_reverse is None else np.asarray(given_reverse, dtype=bool)
    groups = [np.flatnonzero(np.asarray(plies) == label) for label in labels]
    parts = [sequence_courses(C[np.ix_(g, [0, 1], g, [0, 1])], mode, given_reverse[g], exact_max) for g in groups]
    order = np.concatenate([g[part.order] for g, part in zip(groups, parts)])
    reverse = np.concatenate([part.reverse for part in parts])
    time = tour_time(C, order, reverse)
    grouped = np.concatenate(groups)
    baseline_time, baseline_reverse = _best_directions(C, grouped, mode)
    if time > baseline_time:
        order, reverse, time = grouped, baseline_reverse, baseline_time
    method = "exact" if all(part.method == "exact" for part in parts) else "heuristic"
    return Sequence(order, reverse, time, tour_time(C, np.arange(n), given_reverse), baseline_time, method)


def _parities(mode: Sequencing) -> tuple[int, ...]:
    return (0,) if mode is Sequencing.CHOSEN else (0, 1)


def _allowed(mode: Sequencing, parity: int, position: int) -> np.ndarray:
    """Directions (2,) bool allowed at a position of the sequence."""
    if mode is Sequencing.SAME:
        return np.arange(2) == parity
    if mode is Sequencing.ALTERNATE:
        return np.arange(2) == (parity + position) % 2
    return np.ones(2, dtype=bool)


def _best_directions(C: np.ndarray, order: np.ndarray, mode: Sequencing) -> tuple[float, np.ndarray]:
    """The best directions (n,) bool for a fixed order under the mode, and their time."""
    n = len(order)
    if mode is Sequencing.CHOSEN:
        d = np.zeros(n, dtype=np.int64)
        cost = _viterbi(C, np.asarray(order, dtype=np.int64), d)
        return cost, d.astype(bool)
    best = None
    for parity in (0, 1):
        d = np.array([np.flatnonzero(_allowed(mode, parity, p))[0] for p in range(n)], dtype=bool)
        t = tour_time(C, order, d)
        if best is None or t < best[0]:
            best = (t, d)
    return best


@njit(cache=True)
def _viterbi(C, order, d):
    """Viterbi over (position, direction) for a fixed order (n,): the least time, the directions
    into d (n,) (0 forward, 1 reversed; on a tie the lower direction)."""
    n = len(order)
    cost = np.zeros(2)
    back = np.zeros((n, 2), dtype=np.int64)
    for p in range(1, n):
        new = np.empty(2)
        for e in range(2):
            from0 = cost[0] + C[order[p - 1], 0, order[p], e]
            from1 = cost[1] + C[order[p - 1], 1, order[p], e]
            back[p, e] = 1 if from1 < from0 else 0
            new[e] = from1 if from1 < from0 else from0
        cost = new
    d[n - 1] = 1 if cost[1] < cost[0] else 0
    for p in range(n - 1, 0, -1):
        d[p - 1] = back[p, d[p]]
    return min(cost[0], cost[1])


def _exact(C: np.ndarray, mode: Sequencing) -> tuple[np.ndarray, np.ndarray]:
    """Held–Karp over (subset, last course, its direction), per starting parity of the mode."""
    n = C.shape[0]
    full = (1 << n) - 1
    flat = C.reshape(2 * n, 2 * n)
    popcount = np.array([bin(m).count("1") for m in range(1 << n)])
    best = None
    for parity in _parities(mode):
        D = np.full((1 << n, 2 * n), np.inf)
        parent = np.full((1 << n, 2 * n), -1, dtype=np.int32)
        allowed0 = np.tile(_allowed(mode, parity, 0), n)
        for i in range(n):
            D[1 << i, 2 * i:2 * i + 2] = np.where(allowed0[2 * i:2 * i + 2], 0.0, np.inf)
        allowed = np.array([np.tile(_allowed(mode, parity, p), n) for p in range(n)])
        bits = 1 << np.arange(n)
        for mask in range(1, full):
            row = D[mask]
            if not np.isfinite(row).any():
                continue
            cand = row[:, None] + flat  # (from state, to state)
            arg = np.argmin(cand, axis=0)
            val = cand[arg, np.arange(2 * n)]
            js = np.flatnonzero((mask & bits) == 0)
            s = (2 * js[:, None] + np.arange(2)).ravel()  # states of the courses not yet laid
            nxt = np.repeat(mask | bits[js], 2)
            ok = allowed[popcount[mask], s] & (val[s] < D[nxt, s])
            D[nxt[ok], s[ok]], parent[nxt[ok], s[ok]] = val[s[ok]], arg[s[ok]]
        s = int(np.argmin(D[full]))
        if best is None or D[full, s] < best[0]:
            states, mask = [s], full
            while parent[mask, states[-1]] >= 0:
                prev = int(parent[mask, states[-1]])
                mask ^= 1 << (states[-1] // 2)
                states.append(prev)
            best = (D[full, s], states[::-1])
    states = np.array(best[1])
    return states // 2, (states % 2).astype(bool)


def _heuristic(C: np.ndarray, mode: Sequencing, given: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest neighbour from every course, the best of those and the given order improved by
    2-opt and or-opt (segments of 1–3 courses) until no move helps."""
    n = C.shape[0]
    M = C.min(axis=(1, 3))  # (n, n) best direction pair
    starts = []
    for first in range(n):
        order, left = [first], set(range(n)) - {first}
        while left:
            nxt = min(left, key=lambda j: M[order[-1], j])
            order.append(nxt)
            left.remove(nxt)
        starts.append(np.array(order))
    starts.append(given)
    order = min(starts, key=lambda o: _best_directions(C, o, mode)[0])
    cost = _best_directions(C, order, mode)[0]
    improved = True
    while improved:
        improved = False
        for cand in _moves(order):
            t = _best_directions(C, cand, mode)[0]
            if t < cost - 1e-12:
                order, cost, improved = cand, t, True
                break
    return order, _best_directions(C, order, mode)[1]


def _moves(order: np.ndarray):
    """2-opt (reverse order[i:j]) and or-opt (move a segment of 1–3 elsewhere) neighbours."""
    n = len(order)
    for i in range(n - 1):
        for j in range(i + 2, n + 1):
            yield np.concatenate([order[:i], order[i:j][::-1], order[j:]])
    for length in (1, 2, 3):
        for i in range(n - length + 1):
            seg, rest = order[i:i + length], np.concatenate([order[:i], order[i + length:]])
            for k in range(len(rest) + 1):
                if k != i:
                    yield np.concatenate([rest[:k], seg, rest[k:]])
