"""Find any installed distribution's name or version string inside fpcell's output bytes, looking
through the containers fpcell writes: zip members (.npz), MCAP records (zstd chunks
decompressed, attachments and metadata opened) and plain text (programs)."""

import io
import re
import zipfile
from importlib import metadata
from pathlib import Path

import zstandard
from mcap.records import Attachment, Chunk, Header, Metadata
from mcap.stream_reader import StreamReader

_MCAP_MAGIC = b"\x89MCAP0\r\n"
_MIN_NAME = 5  # shorter names ("six", "idna", "pip") are ordinary words or parts of them
_WORD = re.compile(rb"[\w-]")
_NPY_MAGIC = b"\x93NUMPY"  # the .npy format's magic: a format name, no library version


def _needles() -> dict[bytes, tuple[bytes, bool]]:
    """Lower-case spellings of every installed distribution's name but fpcell's -> (its version,
    whether the name alone counts: at least _MIN_NAME characters, as a whole word)."""
    out = {}
    for dist in metadata.distributions():
        name = dist.metadata["Name"].lower()
        if name != "fpcell":
            for spelled in {name, name.replace("-", "_")}:
                out[spelled.encode()] = (dist.version.encode(), len(name) >= _MIN_NAME)
    return out


def _hits(data: bytes, needles: dict[bytes, tuple[bytes, bool]]) -> list[str]:
    """Each place in `data` where a name stands as a whole word (if long enough) or is followed
    within 16 characters by its version (e.g. "mcap-python/1.6.0")."""
    lower = data.replace(_NPY_MAGIC, b"\x93" + bytes(5)).lower()
    found = []
    for name, (version, alone) in needles.items():
        start = lower.find(name)
        while start >= 0:
            end = start + len(name)
            context = lower[end : end + 16 + len(version)]
            word = not _WORD.fullmatch(lower[start - 1 : start] or b" ") and not _WORD.fullmatch(lower[end : end + 1] or b" ")
            if (alone and word) or version in context:
                found.append(data[start : end + 16].decode(errors="replace"))
            start = lower.find(name, end)
    return found


def payloads(data: bytes, where: str):
    """(where, bytes) of `data`, or for a container (zip, MCAP) of everything packed inside it."""
    if data.startswith(b"PK"):
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            yield f"{where}:names", "\n".join(z.namelist()).encode()
            for member in z.namelist():
                yield from payloads(z.read(member), f"{where}:{member}")
    elif not data.startswith(_MCAP_MAGIC):
        yield where, data
    else:
        for record in StreamReader(io.BytesIO(data), emit_chunks=True).records:
            if isinstance(record, Header):
                yield f"{where}:header", f"{record.profile} {record.library}".encode()
            elif isinstance(record, Metadata):
                yield f"{where}:metadata {record.name}", repr(record.metadata).encode()
            elif isinstance(record, Attachment):
                yield from payloads(record.data, f"{where}:attachment {record.name}")
            elif isinstance(record, Chunk):  # schemas, channels and messages, scanned whole
                zstd = record.compression == "zstd"
                yield f"{where}:chunk", zstandard.decompress(record.data, record.uncompressed_size) if zstd else record.data


def dependency_strings(paths: list[Path]) -> list[str]:
    """"file:part: match" for every dependency string found in the files `paths` (folders: their files)."""
    files = [f for p in paths for f in (sorted(p.rglob("*")) if p.is_dir() else [p]) if f.is_file()]
    needles = _needles()
    return [f"{where}: {hit!r}" for f in files for where, data in payloads(f.read_bytes(), f.name) for hit in _hits(data, needles)]
