"""Checks on the members of an artefact as it is read: shapes, dtypes, finite values, index
ranges, rigid frames, unique ids, summary fields. Each reader of an artefact kind runs them on
its members; a failure is one ArtefactError (exit 4) naming the file and the member, and the
stage to re-run. The checks are vectorised (a dense trajectory of 10⁶ samples takes milliseconds).
"""

from typing import Any

import numpy as np

from fpcell.core.errors import ArtefactError

ORTHONORMAL_TOL = 1e-9  # |R^T R - I| and |det R - 1| of a frame's rotation


class Members:
    """The checks of one artefact file `name`, made by the stage `rerun` (e.g. "fp-graph")."""

    def __init__(self, name: str, rerun: str):
        self.name = name
        self.rerun = rerun

    def fail(self, member: str, problem: str) -> ArtefactError:
        """The error for `member`: ``<file>: <member>: <problem>; re-run <stage>``."""
        return ArtefactError(f"{self.name}: {member}: {problem}; re-run {self.rerun}")

    def array(self, member: str, value: Any, kinds: str, shape: tuple) -> np.ndarray:
        """`value` as an ndarray whose dtype kind is one of `kinds` ("f" float, "i" signed,
        "u" unsigned, "b" bool, "U" str) and whose shape matches `shape` (an int fixes a
        dimension, None leaves it free)."""
        if not isinstance(value, np.ndarray):
            raise self.fail(member, "missing or not an array")
        if value.dtype.kind not in kinds:
            raise self.fail(member, f"dtype {value.dtype} is not {_KINDS.get(kinds, kinds)}")
        if value.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, value.shape)):
            want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
            raise self.fail(member, f"shape {value.shape} is not {want}")
        return value

    def finite(self, member: str, value: np.ndarray, allow_nan: bool = False, allow_inf: bool = False) -> None:
        """Every value finite (NaN or ±inf allowed only if asked)."""
        bad = np.zeros(value.shape, bool) if allow_nan else np.isnan(value)
        if not allow_inf:
            bad |= np.isinf(value)
        if bad.any():
            at = np.unravel_index(int(np.argmax(bad)), value.shape)
            raise self.fail(member, f"{np.count_nonzero(bad)} values are not finite (first at {_at(at)}: "
                                    f"{value[at].item()!r})")

    def within(self, member: str, value: np.ndarray, lo: float, hi: float, what: str = "") -> None:
        """Every value in [lo, hi) (integers: indices into an array of hi - lo entries)."""
        bad = (value < lo) | (value >= hi)
        if bad.any():
            at = np.unravel_index(int(np.argmax(bad)), value.shape)
            raise self.fail(member, f"{np.count_nonzero(bad)} values outside [{lo}, {hi}){what} "
                                    f"(first at {_at(at)}: {value[at].item()!r})")

    def frames(self, member: str, value: np.ndarray) -> None:
        """(n, 4, 4) rigid transforms: finite, rotation orthonormal with det +1 (to
        ORTHONORMAL_TOL), bottom row 0 0 0 1."""
        self.array(member, value, "f", (None, 4, 4))
        self.finite(member, value)
        x, y, z = value[:, :3, 0], value[:, :3, 1], value[:, :3, 2]
        gram = [np.einsum("ij,ij->i", a, b) - (a is b) for a, b in ((x, x), (y, y), (z, z), (x, y), (x, z), (y, z))]
        det = np.einsum("ij,ij->i", np.cross(x, y), z)
        error = np.maximum(np.abs(np.stack(gram, axis=1)).max(axis=1, initial=0.0), np.abs(det - 1.0))
        bad = np.flatnonzero(error > ORTHONORMAL_TOL)
        if bad.size:
            raise self.fail(member, f"{bad.size} frames are not rotations (first {bad[0]}: |RᵀR − I|, |det R − 1| "
                                    f"= {error[bad[0]]:.3g} > {ORTHONORMAL_TOL:g})")
        bottom = np.flatnonzero(np.any(value[:, 3] != (0.0, 0.0, 0.0, 1.0), axis=1))
        if bottom.size:
            raise self.fail(member, f"{bottom.size} frames do not end in the row 0 0 0 1 (first {bottom[0]})")

    def unique_ids(self, member: str, value: np.ndarray) -> tuple[str, ...]:
        """(n,) non-empty, unique strings, as a tuple."""
        self.array(member, value, "U", (None,))
        ids = tuple(str(v) for v in value)
        empty = [i for i, s in enumerate(ids) if not s]
        if empty:
            raise self.fail(member, f"id {empty[0]} is empty")
        if len(set(ids)) != len(ids):
            seen = set()
            twice = next(s for s in ids if s in seen or seen.add(s))
            raise self.fail(member, f"id {twice!r} occurs more than once")
        return ids

    def increasing(self, member: str, value: np.ndarray) -> None:
        """Strictly increasing along the first axis."""
        bad = np.flatnonzero(np.diff(value.astype(np.float64) if value.dtype.kind == "u" else value) <= 0)
        if bad.size:
            raise self.fail(member, f"not strictly increasing (at {bad[0] + 1}: {value[bad[0]].item()!r} then "
                                    f"{value[bad[0] + 1].item()!r})")

    def field(self, where: str, data: Any, key: str, types: type | tuple[type, ...]) -> Any:
        """``data[key]`` of a summary or config dict `where`, of one of `types` (bool is not an int)."""
        value = data.get(key) if isinstance(data, dict) else None
        ok = isinstance(value, types) and not (isinstance(value, bool) and bool not in _tuple(types))
        if not ok:
            names = " or ".join(t.__name__ for t in _tuple(types))
            got = "missing" if value is None else f"{value!r} is not a {names}"
            raise self.fail(f"{where}.{key}", got)
        return value


_KINDS = {"f": "a float type", "iu": "an integer type", "i": "a signed integer type", "u": "an unsigned integer type",
          "b": "bool", "U": "str", "fiu": "numeric"}


def _tuple(types) -> tuple:
    return types if isinstance(types, tuple) else (types,)


def _at(index: tuple) -> str:
    return "[" + ", ".join(str(int(i)) for i in index) + "]"
