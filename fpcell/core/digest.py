"""Content digests (sha256, hex) for provenance in artefact envelopes."""

import hashlib
import json
from pathlib import Path
from typing import Any


def digest_bytes(data: bytes) -> str:
    """Return "sha256:<hex>" of raw bytes."""
    return "sha256:" + hashlib.sha256(data).hexdigest()


def digest_file(path: str | Path) -> str:
    """Return "sha256:<hex>" of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return "sha256:" + h.hexdigest()


def canonical_json(obj: Any) -> str:
    """JSON text with sorted keys and no insignificant whitespace (stable across runs)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)


def digest_json(obj: Any) -> str:
    """Digest of the canonical JSON form of a plain-data object (dicts, lists, numbers, strings)."""
    return digest_bytes(canonical_json(obj).encode())
