"""Read a YAML mapping field by field with messages like ``file:key.path: expected …, got …``.

Used for cell files and the typed sections of stage configs. Units are in key names
(``_deg``, ``_m``, ``_mm``, ``_deg_s``…); the reader converts to SI where it is asked to. The
source is one file, or for a merged config section a ``SourceMap`` naming the layer of each key
(``--set plan.algorithm=fast: plan.algorithm: …``).
"""

import difflib
import math
from typing import Any, Protocol

import numpy as np

from fpcell.core.errors import ConfigError, UsageError
from fpcell.core import se3

_MISSING = object()
# A missing key this close (difflib ratio) to a key not read yet was misspelt (robot: robtot 0.91), while
# a key a later read wants is not taken for it (lower_deg: upper_deg 0.67).
TYPO_CUTOFF = 0.8


class SourceMap(Protocol):
    """Where each key of a merged config section comes from (fpcell.config.Sources)."""

    def source_of(self, key: str) -> str: ...


def source_of(source: str | SourceMap, key: str) -> str:
    """The file or layer to name for ``key`` (a dotted path like ``plan.refine[0].step_deg``)."""
    return source if isinstance(source, str) else source.source_of(key)


class Fields:
    """A mapping being read; ``done()`` fails on keys that nobody asked for, and a key misspelt
    (a required key missing, or a key nobody asked for) is named with the closest asked-for key."""

    def __init__(self, data: Any, source: str | SourceMap, where: str = ""):
        self.source, self.where = source, where
        if not isinstance(data, dict):
            self.fail(f"expected a mapping, got {describe(data)}")
        self.data = data
        self.used: set[str] = {"assumption"}
        self.known: set[str] = set()  # every key asked for, present or not (``raw``, ``has``)

    def path(self, key: str = "") -> str:
        return ".".join(p for p in (self.where, key) if p)

    def fail(self, message: str, key: str = "") -> None:
        where = self.path(key)
        source = source_of(self.source, where)
        sep = ": " if " " in source else ":"  # "--set a.b=1: a.b: …", "file.yaml:a.b: …"
        error = UsageError if source.startswith("--set ") else ConfigError  # the command line's mistake: exit 2
        raise error(f"{source}{sep}{where}: {message}" if where else f"{source}: {message}")

    def has(self, key: str) -> bool:
        self.known.add(key)
        return key in self.data

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self.used.add(key)
        self.known.add(key)
        if key not in self.data:
            if default is _MISSING:
                unread = [str(k) for k in self.data if k not in self.used]
                typo = difflib.get_close_matches(key, unread, n=1, cutoff=TYPO_CUTOFF)
                if typo:
                    self.fail(f"unknown key; did you mean '{key}'?", typo[0])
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

    def number(self, key: str, default: Any = _MISSING, *, positive: bool = False, nonnegative: bool = False,
               minimum: float | None = None, maximum: float | None = None, below: float | None = None,
               what: str = "a number", note: str = "") -> float:
        """A finite number in its documented range: ``> 0`` (positive), ``>= 0`` (nonnegative) or
        ``>= minimum``, and ``<= maximum`` or ``< below``; the message gives the range in the key's
        unit (``what`` names the quantity, ``note`` says why the range is what it is)."""
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(f"expected {what}, got {describe(value)}", key)
        low = (">", 0) if positive else (">=", 0) if nonnegative else (">=", minimum) if minimum is not None else None
        high = ("<=", maximum) if maximum is not None else ("<", below) if below is not None else None
        bounds = [b for b in (low, high) if b is not None]
        if not all(_holds(value, op, limit) for op, limit in bounds):
            text = " and ".join(f"{op} {limit:g}" for op, limit in bounds) + unit_of(self.path(key), " ")
            self.fail(f"expected {what} {text}{f' ({note})' if note else ''}, got {value:g}", key)
        return float(value)

    def integer(self, key: str, default: Any = _MISSING, *, minimum: int = 0, maximum: int | None = None) -> int:
        """A whole number (a count) from ``minimum`` to ``maximum``; ``2.0`` and ``1e3`` count, ``1.5`` does not."""
        value = self.raw(key, default)
        whole = (not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
                 and value == int(value))
        if not whole or value < minimum or (maximum is not None and value > maximum):
            bounds = f">= {minimum}" if maximum is None else f"from {minimum} to {maximum}"
            self.fail(f"expected an integer {bounds}, got {describe(value)}", key)
        return int(value)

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
            hint = did_you_mean(unknown[0], self.known) or " (check the spelling against the documented keys)"
            self.fail(f"unknown key{hint}", unknown[0])


def _holds(value: float, op: str, limit: float) -> bool:
    return {">": value > limit, ">=": value >= limit, "<=": value <= limit, "<": value < limit}[op]


UNITS = (("_mm_s", "mm/s"), ("_deg_s", "deg/s"), ("_mm", "mm"), ("_deg", "deg"), ("_m", "m"), ("_s", "s"),
         ("_kg", "kg"), ("_percent", "%"))


def unit_of(key: str, sep: str = "") -> str:
    """The unit of a dotted key, after ``sep`` ('' if none): that of the last name ending in a
    unit (``path.point_spacing_mm`` → mm, ``plan.lay_down_speed_mm_s.max`` → mm/s)."""
    for name in reversed(key.split(".")):
        name = name.split("[", 1)[0]
        unit = next((unit for suffix, unit in UNITS if name.endswith(suffix)), None)
        if unit:
            return sep + unit
    return ""


def did_you_mean(name: Any, known) -> str:
    """``; did you mean 'path'?`` for the known name closest to a misspelt one, else ''."""
    close = difflib.get_close_matches(str(name), [str(k) for k in known], n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def describe(value: Any) -> str:
    """Short description of a bad value for an error message."""
    if value is None:
        return "nothing"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
