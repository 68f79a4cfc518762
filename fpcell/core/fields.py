"""Read a YAML mapping field by field with messages like ``file:key.path: expected …, got …``.

Used for cell files and the typed sections of stage configs. Units are in key names
(``_deg``, ``_m``, ``_mm``, ``_deg_s``…); the reader converts to SI where it is asked to. The
source is one file, or for a merged config section a ``SourceMap`` naming the layer of each key
(``--set plan.algorithm=fast: plan.algorithm: …``).
"""

import math
from typing import Any, Protocol

import numpy as np

from fpcell.core.errors import ConfigError, UsageError
from fpcell.core import se3

_MISSING = object()


class SourceMap(Protocol):
    """Where each key of a merged config section comes from (fpcell.config.Sources)."""

    def source_of(self, key: str) -> str: ...


def source_of(source: str | SourceMap, key: str) -> str:
    """The file or layer to name for ``key`` (a dotted path like ``plan.refine[0].step_deg``)."""
    return source if isinstance(source, str) else source.source_of(key)


class Fields:
    """A mapping being read; ``done()`` fails on keys that nobody asked for."""

    def __init__(self, data: Any, source: str | SourceMap, where: str = ""):
        self.source, self.where = source, where
        if not isinstance(data, dict):
            self.fail(f"expected a mapping, got {describe(data)}")
        self.data = data
        self.used: set[str] = {"assumption"}

    def path(self, key: str = "") -> str:
        return ".".join(p for p in (self.where, key) if p)

    def fail(self, message: str, key: str = "") -> None:
        where = self.path(key)
        source = source_of(self.source, where)
        sep = ": " if " " in source else ":"  # "--set a.b=1: a.b: …", "file.yaml:a.b: …"
        error = UsageError if source.startswith("--set ") else ConfigError  # the command line's mistake: exit 2
        raise error(f"{source}{sep}{where}: {message}" if where else f"{source}: {message}")

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self.used.add(key)
        if key not in self.data:
            if default is _MISSING:
                self.fail("missing (required)", key)
            return default
        return self.data[key]

    def sub(self, key: str, default: Any = _MISSING) -> "Fields":
        value = self.raw(key, default)
        return Fields(value, self.source, self.path(key))

    def items(self, key: str, default: Any = _MISSING) -> list["Fields"]:
        value = self.raw(key, default)
        if not isinstance(value, list):
            self.fail(f"expected a list, got {describe(value)}", key)
        return [Fields(v, self.source, f"{self.path(key)}[{i}]") for i, v in enumerate(value)]

    def string(self, key: str, default: Any = _MISSING, choices: tuple[str, ...] | None = None) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str) or not value:
            self.fail(f"expected a non-empty string, got {describe(value)}", key)
        if choices is not None and value not in choices:
            self.fail(f"expected one of {', '.join(choices)}, got {value!r}", key)
        return value

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            self.fail(f"expected true or false, got {describe(value)}", key)
        return value

    def number(self, key: str, default: Any = _MISSING, *, positive: bool = False,
               nonnegative: bool = False) -> float:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(f"expected a number, got {describe(value)}", key)
        if positive and value <= 0:
            self.fail(f"expected a number > 0, got {value}", key)
        if nonnegative and value < 0:
            self.fail(f"expected a number >= 0, got {value}", key)
        return float(value)

    def vector(self, key: str, length: int, default: Any = _MISSING) -> np.ndarray:
        value = self.raw(key, default)
        ok = isinstance(value, (list, tuple)) and len(value) == length and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
        if not ok:
            self.fail(f"expected a list of {length} numbers, got {describe(value)}", key)
        return np.asarray(value, dtype=float)

    def pose(self, key: str, default: Any = _MISSING) -> np.ndarray:
        """A ``{xyz_m, rpy_deg}`` mapping as a (4, 4) transform (metres, radians inside)."""
        if default is not _MISSING and key not in self.data:
            self.used.add(key)
            return np.eye(4)
        p = self.sub(key)
        xyz = p.vector("xyz_m", 3, [0.0, 0.0, 0.0])
        rpy = np.radians(p.vector("rpy_deg", 3, [0.0, 0.0, 0.0]))
        p.done()
        return se3.from_xyz_rpy(xyz, rpy)

    def done(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            self.fail("unknown key (check the spelling against the documented keys)", unknown[0])


def describe(value: Any) -> str:
    """Short description of a bad value for an error message."""
    if value is None:
        return "nothing"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
