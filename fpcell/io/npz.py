"""Deterministic .npz artefacts: named numpy arrays plus the envelope.

The archive is an ordinary zip that ``numpy.load`` opens: one ``<name>.npy`` member per array
and a ``__envelope__.json`` member holding the envelope as canonical JSON. It is written
byte-for-byte reproducibly (sorted members, fixed timestamps, attributes and deflate level,
C-order array data; a member that deflate cannot shrink is stored, decided from its bytes), so
identical inputs give identical files and digests. Object arrays are refused on write and never
unpickled on read.
"""

import io
import os
import re
import zipfile
import zlib

import numpy as np

from fpcell.core.digest import digest_bytes
from fpcell.core.errors import ArtefactError
from fpcell.io.atomic import display_name, read_input_bytes, write_bytes_atomic
from fpcell.io.envelope import Envelope, dump_envelope, load_envelope

ENVELOPE_MEMBER = "__envelope__.json"
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")
_DATE = (1980, 1, 1, 0, 0, 0)
_LEVEL = 6
PROBE = 1 << 20  # bytes of a member deflated to decide whether deflating it pays


def pack_npz(arrays: dict[str, np.ndarray], extra: dict[str, bytes] | None = None) -> bytes:
    """Deterministic zip bytes of `arrays` (as ``<name>.npy``) and raw `extra` members.

    Array names are ``[A-Za-z0-9_][A-Za-z0-9_.-]*``; ValueError for a bad name, a value that
    is not an ndarray, or an array holding Python objects.
    """
    members = dict(extra or {})
    for name, array in arrays.items():
        if not isinstance(name, str) or not _NAME.fullmatch(name):
            raise ValueError(f"array name {name!r} must match {_NAME.pattern}")
        if not isinstance(array, np.ndarray):
            raise ValueError(f"array {name!r} is a {type(array).__name__}, expected numpy.ndarray")
        if array.dtype.hasobject:
            raise ValueError(f"array {name!r} has dtype {array.dtype} holding Python objects; not storable")
        buf = io.BytesIO()
        np.lib.format.write_array(buf, np.asarray(array, order="C"), allow_pickle=False)
        members[name + ".npy"] = buf.getvalue()
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as zf:
        for member in sorted(members):
            info = zipfile.ZipInfo(member, date_time=_DATE)
            info.create_system = 3  # fixed, else it depends on the writing OS
            info.external_attr = 0o644 << 16
            info.compress_type = _compression(members[member])
            zf.writestr(info, members[member], compresslevel=_LEVEL)
    return out.getvalue()


def _compression(data: bytes) -> int:
    """ZIP_DEFLATED, or ZIP_STORED for a member whose first PROBE bytes deflate by less than
    10 % (dense float samples: deflating them takes seconds and saves next to nothing)."""
    probe = data[:PROBE]
    if len(data) > PROBE and len(zlib.compress(probe, 1)) > 0.9 * len(probe):
        return zipfile.ZIP_STORED
    return zipfile.ZIP_DEFLATED


def unpack_npz(data: bytes, path) -> tuple[dict[str, np.ndarray], dict[str, bytes]]:
    """Inverse of :func:`pack_npz`: (arrays, raw non-.npy members) of zip bytes read from `path`.

    Arrays are loaded with allow_pickle=False. ArtefactError (one line naming `path`) if the
    bytes are not a readable zip of .npy members.
    """
    arrays: dict[str, np.ndarray] = {}
    extra: dict[str, bytes] = {}
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as zf:
            names = zf.namelist()
            if len(set(names)) != len(names):
                raise ValueError("duplicate member names")
            for member in names:
                raw = zf.read(member)  # checks the member's CRC
                if member.endswith(".npy"):
                    arrays[member[:-4]] = np.lib.format.read_array(io.BytesIO(raw), allow_pickle=False)
                else:
                    extra[member] = raw
    except Exception as exc:  # zip, zlib and numpy parsers raise many types on bad bytes
        reason = str(exc) or type(exc).__name__
        raise ArtefactError(f"{path}: not a valid fpcell .npz (truncated or corrupt): {reason}") from None
    return arrays, extra


def write_npz(path: str | os.PathLike, envelope: Envelope, arrays: dict[str, np.ndarray]) -> None:
    """Atomically write `arrays` and `envelope` to a deterministic .npz at `path` ("-" = stdout)."""
    data = pack_npz(arrays, {ENVELOPE_MEMBER: dump_envelope(envelope).encode()})
    write_bytes_atomic(path, data)


def read_npz(path: str | os.PathLike, kind: str, major: int) -> tuple[Envelope, dict[str, np.ndarray]]:
    """Read an .npz artefact ("-" = stdin), checking its envelope against `kind` and `major`.

    ArtefactError (one line naming the file) for another kind, another major schema version,
    or a truncated, corrupt or foreign file; UsageError if the file cannot be read.
    """
    envelope, arrays, _ = read_npz_digested(path, kind, major)
    return envelope, arrays


def read_npz_digested(path: str | os.PathLike, kind: str, major: int) -> tuple[Envelope, dict[str, np.ndarray], str]:
    """``read_npz`` plus the digest of the bytes read (the input's provenance for the next
    artefact), from one read — so stdin works the same as a file."""
    name = display_name(path)
    data = read_input_bytes(path)
    arrays, extra = unpack_npz(data, name)
    if ENVELOPE_MEMBER not in extra:
        raise ArtefactError(
            f"{name}: not a valid fpcell .npz (truncated or corrupt): no {ENVELOPE_MEMBER} member"
        )
    envelope = load_envelope(extra.pop(ENVELOPE_MEMBER), kind, major, name)
    if extra:
        raise ArtefactError(
            f"{name}: not a valid fpcell .npz (truncated or corrupt): unexpected members {sorted(extra)}"
        )
    return envelope, arrays, digest_bytes(data)
