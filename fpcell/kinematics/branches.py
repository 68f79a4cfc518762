"""Angle wrapping, multi-turn IK variants and joint-limit masks, with a fixed branch layout.

A joint whose range is wider than 2π reaches some targets with q and q ± 2π. ``turn_variants``
adds those as extra branches. With the M multi-turn joints j_0 < j_1 < … < j_{M−1} and their
turn offsets k_i ∈ {−1, 0, +1} (variant value q_j + 2π·k_i), base branch b becomes

    b·V + v,   V = 3^M,   v = Σ_i (k_i + 1)·3^(M−1−i)

so v = (V − 1)/2 is the unshifted branch itself and the first multi-turn joint varies slowest.
Variants cover ranges inside (−3π, 3π] (every robot of the reference tables) when the base
solutions are wrapped to (−π, π].
"""

import itertools

import numpy as np
from numba import njit

TWO_PI = 2.0 * np.pi


def wrap(a):
    """Angles wrapped to (−π, π] (to one rounding step at the ends)."""
    return a - 2.0 * np.pi * np.ceil((a - np.pi) / (2.0 * np.pi))


def multi_turn_joints(lower, upper) -> np.ndarray:
    """Indices of the joints whose range upper − lower exceeds 2π."""
    return np.flatnonzero(np.asarray(upper, dtype=float) - np.asarray(lower, dtype=float) > 2.0 * np.pi)


def turn_variants(q, lower, upper) -> np.ndarray:
    """(N, B, D) joint values → (N, B·V, D) with the ±2π variants of the multi-turn joints.

    ``lower``/``upper`` (D,) are the joint limits (rad); variants outside them are kept (mask them
    with ``within_limits``) so that the layout does not depend on the values.
    """
    q = np.asarray(q, dtype=float)
    if q.ndim != 3:
        raise ValueError(f"q must have shape (N, B, D), got {q.shape}")
    joints = multi_turn_joints(lower, upper)
    n_var = 3 ** len(joints)
    turns = np.array(list(itertools.product((-1, 0, 1), repeat=len(joints))), dtype=float)
    shifts = np.zeros((n_var, q.shape[2]))
    shifts[:, joints] = 2.0 * np.pi * turns.reshape(n_var, len(joints))
    out = q[:, :, None, :] + shifts  # (N, B, V, D)
    return out.reshape(q.shape[0], -1, q.shape[2])


def within_limits(q, lower, upper) -> np.ndarray:
    """(N, B, D) joint values → (N, B) True where every joint is inside [lower, upper] (NaN → False)."""
    q = np.asarray(q, dtype=float)
    return np.all((q >= np.asarray(lower)) & (q <= np.asarray(upper)), axis=-1)


def turn_mask(q, lower, upper) -> np.ndarray:
    """(N, B, D) base joint values → (N, B) uint32 bit masks: bit v is set when turn variant v
    (the layout of ``turn_variants``) is inside the limits. Same answer as
    ``within_limits(turn_variants(q, …))`` without building the variants (V ≤ 27: three
    multi-turn joints at most, e.g. KUKA A1 ±185°, A4 and A6 ±350°); NaN → 0."""
    q = np.ascontiguousarray(q, dtype=float)
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    joints = multi_turn_joints(lower, upper)
    if 3 ** len(joints) > 32:
        raise ValueError(f"{len(joints)} multi-turn joints give more than 32 variants")
    single = np.setdiff1d(np.arange(q.shape[2]), joints)
    out = np.empty(q.shape[:2], np.uint32)
    _turn_mask_kernel(q.reshape(-1, q.shape[2]), lower, upper, joints, single, out.reshape(-1))
    return out


@njit(cache=True)
def _turn_mask_kernel(q, lower, upper, joints, single, out):
    """``turn_mask`` over rows q (N, D) into out (N,): the single-turn joints must be inside,
    then the variants' bits are combined joint by joint, the first multi-turn joint slowest."""
    for r in range(q.shape[0]):
        inside = True
        for j in single:
            inside &= lower[j] <= q[r, j] <= upper[j]
        mask = np.uint32(1) if inside else np.uint32(0)  # bits of the nv variants so far
        nv = 1
        for j in joints:
            grown = np.uint32(0)
            for t in range(3):  # turn offset t − 1
                x = q[r, j] + TWO_PI * (t - 1)
                if lower[j] <= x <= upper[j]:
                    for v in range(nv):
                        if mask >> np.uint32(v) & np.uint32(1):
                            grown |= np.uint32(1) << np.uint32(3 * v + t)
            mask, nv = grown, 3 * nv
        out[r] = mask
