"""Cycle-time certificate of a timed piece, and of the whole trajectory: how far its time is from
the fastest traversal of the same knots, and which limits bind.

Lower bound: a motion through the knots q_i (rad) with every joint within its velocity limit v_j
and the TCP within its speed cap c_i on each interval needs, by the mean value theorem and the
triangle inequality, at least

    h_i ≥ max( max_j |q_{i+1, j} − q_{i, j}| / v_j ,  chord_i / c_i )

on interval i, so the sum of those is a lower bound of the piece's time on its knots (whatever
the acceleration and jerk limits allow). ``ratio`` = time / bound is then ≥ 1 for every timing
that passes the verification (the bound uses the limits with the verification's own allowances),
and says how much of the time the acceleration and jerk limits, and the timing, cost.

What binds: per limit — a joint's velocity, acceleration or jerk, or the TCP speed cap — the
share of the dense samples at ≥ ``BINDING`` of it.
"""

from dataclasses import dataclass

import numpy as np

from fpcell.motion.verification import LIMIT_RTOL, SPEED_RTOL, Samples

BINDING = 0.95   # a sample binds on a limit at ≥ 95 % of it
LISTED = 3       # limits named in a summary, the most binding first
KINDS = ("velocity", "acceleration", "jerk")
TCP = "TCP"


@dataclass(frozen=True)
class Certificate:
    """time, lower_bound, planned: s (planned: fp-plan's figure for the piece); samples: dense
    samples looked at; binding: {(joint or "TCP", kind): samples at ≥ BINDING of that limit}."""

    time: float
    lower_bound: float
    planned: float
    samples: int
    binding: dict

    @property
    def ratio(self) -> float:
        return self.time / self.lower_bound if self.lower_bound > 0 else 1.0

    def summary(self) -> dict:
        share = sorted(((n / self.samples, who, kind) for (who, kind), n in self.binding.items() if n),
                       key=lambda x: (-x[0], x[1], x[2]))
        return {"time_s": round(self.time, 6), "lower_bound_s": round(self.lower_bound, 6),
                "ratio": round(self.ratio, 6), "planned_s": round(self.planned, 6),
                "ratio_to_plan": round(self.time / self.planned, 6) if self.planned > 0 else None,
                "binds": [{"joint": who, "limit": kind, "share": round(s, 4)} for s, who, kind in share[:LISTED]]}


def interval_bounds(q: np.ndarray, chords: np.ndarray, caps: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """Shortest time (n − 1,) s of each interval of a motion through knots q (n, J) rad: chords
    (n − 1,) m of the TCP between them, caps (n − 1,) m/s (inf: none), velocity (J,) rad/s limits
    (inf: none)."""
    joint = (np.abs(np.diff(q, axis=0)) / (velocity * (1 + LIMIT_RTOL))).max(axis=1, initial=0.0)
    return np.maximum(joint, chords / (caps * (1 + SPEED_RTOL)))


def lower_bound(q: np.ndarray, chords: np.ndarray, caps: np.ndarray, velocity: np.ndarray) -> float:
    """Velocity lower bound (s) of a motion through knots q (n, J): the sum of ``interval_bounds``."""
    return float(interval_bounds(q, chords, caps, velocity).sum())


def certify(samples: Samples, knot_t: np.ndarray, q: np.ndarray, chords: np.ndarray, caps: np.ndarray, limits,
            names, planned: float) -> Certificate:
    """The certificate of a piece timed at knot_t (n,) s through q (n, J) rad (chords, caps as in
    ``lower_bound``), its dense samples, joint ``names`` (J,), JointLimits ``limits``."""
    binding = {}
    for kind, x in zip(KINDS, (samples.qd, samples.qdd, samples.jerk)):
        limit = getattr(limits, kind)
        count = (np.abs(x) >= BINDING * limit).sum(axis=0)
        binding.update({(name, kind): int(n) for name, n in zip(names, count)})
    speed = np.linalg.norm(np.diff(samples.tcp[:, :3], axis=0), axis=1) / np.diff(samples.t)
    interval = np.clip(np.searchsorted(knot_t, samples.t[1:], side="right") - 1, 0, len(caps) - 1)
    binding[(TCP, "speed")] = int((speed >= BINDING * caps[interval]).sum())
    return Certificate(float(knot_t[-1] - knot_t[0]), lower_bound(q, chords, caps, limits.velocity), planned,
                       len(samples.t), binding)


def combined(certificates: list[Certificate], gaps: float, planned: float) -> Certificate:
    """The whole trajectory's certificate: the pieces' times and bounds summed, each plus ``gaps``
    (s, the still time between pieces not joined by a transit), fp-plan's ``planned`` total (s),
    the samples and binding counts summed."""
    binding: dict = {}
    for c in certificates:
        for key, n in c.binding.items():
            binding[key] = binding.get(key, 0) + n
    return Certificate(sum(c.time for c in certificates) + gaps, sum(c.lower_bound for c in certificates) + gaps,
                       planned, sum(c.samples for c in certificates), binding)
