"""Artefact envelope: what a file is (kind, schema version), who made it and from what.

Every artefact carries one envelope. Readers check it with :func:`expect` before touching the
payload: another kind or a different major schema version is refused with a one-line
ArtefactError naming the file; an older or newer minor version of the same major is accepted
(minor versions only add).
"""

import json
import math
import re
from dataclasses import dataclass
from typing import Any

import fpcell
from fpcell.core.digest import canonical_json
from fpcell.core.errors import ArtefactError

_KIND = re.compile(r"[a-z][a-z0-9_-]*")
_DIGEST = re.compile(r"sha256:[0-9a-f]{64}")
_SCHEMA = re.compile(r"(\d+)\.(\d+)")
_FIELDS = ("kind", "schema", "producer", "inputs", "config", "summary")


def producer() -> str:
    """The producer string written into new envelopes, e.g. "fpcell 0.1.0"."""
    return f"fpcell {fpcell.__version__}"


@dataclass(frozen=True)
class Envelope:
    """Provenance header of an artefact.

    kind: artefact kind, e.g. "path", "graph", "plan", "traj".
    schema: (major, minor) version of the kind's layout.
    producer: tool and version that wrote it, e.g. "fpcell 0.1.0".
    inputs: name -> "sha256:<hex>" digest of each input (upstream artefact, cell, config).
    config: the effective config of the producing stage, plain data.
    summary: key figures of the result, plain data.

    config and summary are stored as plain JSON data (tuples become lists); anything else
    (numpy scalars, NaN, non-string keys) is refused with ValueError.
    """

    kind: str
    schema: tuple[int, int]
    producer: str
    inputs: dict[str, str]
    config: dict
    summary: dict

    def __post_init__(self):
        if not isinstance(self.kind, str) or not _KIND.fullmatch(self.kind):
            raise ValueError(f"envelope kind must be a lower-case identifier, got {self.kind!r}")
        schema = self.schema
        if not (
            isinstance(schema, tuple)
            and len(schema) == 2
            and all(type(v) is int and v >= 0 for v in schema)
        ):
            raise ValueError(f"envelope schema must be a (major, minor) pair of ints >= 0, got {schema!r}")
        if not isinstance(self.producer, str) or not self.producer:
            raise ValueError(f"envelope producer must be a non-empty string, got {self.producer!r}")
        if not isinstance(self.inputs, dict):
            raise ValueError("envelope inputs must be a dict of name -> 'sha256:<hex>'")
        for name, digest in self.inputs.items():
            if not isinstance(name, str) or not name:
                raise ValueError(f"envelope input name must be a non-empty string, got {name!r}")
            if not isinstance(digest, str) or not _DIGEST.fullmatch(digest):
                raise ValueError(f"envelope input {name!r} must be 'sha256:<64 hex>', got {digest!r}")
        for field in ("inputs", "config", "summary"):
            value = getattr(self, field)
            if not isinstance(value, dict):
                raise ValueError(f"envelope {field} must be a dict, got {type(value).__name__}")
            object.__setattr__(self, field, _plain(value, field))

    @classmethod
    def new(
        cls, kind: str, schema: tuple[int, int], inputs: dict[str, str], config: dict, summary: dict
    ) -> "Envelope":
        """Envelope for an artefact written now by this fpcell version."""
        return cls(kind, tuple(schema), producer(), inputs, config, summary)

    def to_dict(self) -> dict:
        """Plain-data form; schema as "major.minor"."""
        return {
            "kind": self.kind,
            "schema": f"{self.schema[0]}.{self.schema[1]}",
            "producer": self.producer,
            "inputs": dict(self.inputs),
            "config": self.config,
            "summary": self.summary,
        }

    @classmethod
    def from_dict(cls, data: Any) -> "Envelope":
        """Inverse of to_dict; ValueError if a field is missing, unknown or malformed."""
        if not isinstance(data, dict):
            raise ValueError(f"envelope must be a JSON object, got {type(data).__name__}")
        missing = [k for k in _FIELDS if k not in data]
        unknown = sorted(set(data) - set(_FIELDS))
        if missing or unknown:
            raise ValueError(f"envelope fields missing {missing} or unknown {unknown}")
        return cls(
            data["kind"], _parse_schema(data["schema"]), data["producer"],
            data["inputs"], data["config"], data["summary"],
        )


def expect(envelope: Envelope, kind: str, major: int, path) -> None:
    """Refuse an envelope of another kind or another major schema version (ArtefactError)."""
    _check(envelope.kind, envelope.schema, kind, major, path)


def dump_envelope(envelope: Envelope) -> str:
    """Canonical JSON text of an envelope (the form stored in artefact files)."""
    return canonical_json(envelope.to_dict())


def load_envelope(text: str | bytes, kind: str, major: int, path) -> Envelope:
    """Parse envelope JSON read from `path` and check it with :func:`expect`.

    Kind and version are checked first, so a newer file gets the "upgrade fpcell" message
    even if its envelope layout changed. Every problem is a one-line ArtefactError.
    """
    try:
        data = json.loads(text)
    except (ValueError, UnicodeDecodeError) as exc:
        raise ArtefactError(f"{path}: envelope is not valid JSON: {exc}") from None
    if isinstance(data, dict) and isinstance(data.get("kind"), str):
        try:
            schema = _parse_schema(data.get("schema"))
        except ValueError:
            schema = None
        if schema is not None:
            _check(data["kind"], schema, kind, major, path)
    try:
        return Envelope.from_dict(data)
    except ValueError as exc:
        raise ArtefactError(f"{path}: bad envelope: {exc}") from None


def _check(found_kind: str, schema: tuple[int, int], kind: str, major: int, path) -> None:
    if found_kind != kind:
        raise ArtefactError(f"{path}: is a {found_kind!r} artefact, expected {kind!r}")
    found = f"{schema[0]}.{schema[1]}"
    if schema[0] > major:
        raise ArtefactError(
            f"{path}: schema {found} is newer than this fpcell reads ({major}.x); upgrade fpcell"
        )
    if schema[0] < major:
        raise ArtefactError(
            f"{path}: schema {found} is older than this fpcell reads ({major}.x); "
            "re-run the stage that made it"
        )


def _parse_schema(value: Any) -> tuple[int, int]:
    match = _SCHEMA.fullmatch(value) if isinstance(value, str) else None
    if match is None:
        raise ValueError(f"envelope schema must be 'major.minor', got {value!r}")
    return int(match.group(1)), int(match.group(2))


def _plain(value: Any, where: str) -> Any:
    """Copy of `value` as plain JSON data; ValueError naming the offending entry."""
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            if not isinstance(key, str):
                raise ValueError(f"{where}: key {key!r} is not a string")
            out[key] = _plain(item, f"{where}.{key}")
        return out
    if isinstance(value, (list, tuple)):
        return [_plain(item, f"{where}[{i}]") for i, item in enumerate(value)]
    if value is None or isinstance(value, (str, bool)):
        return value
    if type(value) is int:
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{where}: {value!r} is not a finite number")
        return float(value)
    raise ValueError(f"{where}: {type(value).__module__}.{type(value).__name__} is not plain data")
