"""Whole-file input and atomic output, with "-" meaning stdin / stdout.

An output file either appears complete or not at all: the bytes go to a temporary file in the
same directory, which is then renamed over the target (os.replace). If anything fails, the
temporary file is removed and an existing older output is left untouched.
"""

import os
import secrets
import sys
from pathlib import Path

from fpcell.core.errors import UsageError

DASH = "-"


def display_name(path: str | os.PathLike, reading: bool = True) -> str:
    """Name of `path` for messages: the path itself, or <stdin>/<stdout> for "-"."""
    if str(path) == DASH:
        return "<stdin>" if reading else "<stdout>"
    return str(path)


def read_input_bytes(path: str | os.PathLike) -> bytes:
    """All bytes of a file, or of stdin for "-". UsageError (one line) if it cannot be read."""
    if str(path) == DASH:
        return sys.stdin.buffer.read()
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise UsageError(f"{path}: is a directory, expected a file") from None
    except OSError as exc:
        raise UsageError(f"{path}: cannot read: {exc.strerror or exc}") from None


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Write `data` to `path` atomically, or to stdout for "-".

    UsageError (one line) if the file cannot be written; no partial file is ever left.
    """
    if str(path) == DASH:
        sys.stdout.buffer.write(data)
        sys.stdout.buffer.flush()
        return
    target = Path(path)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    try:
        # 0o666 lets the umask decide the final permissions, as for a plain open().
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
    except OSError as exc:
        raise UsageError(f"{path}: cannot write: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise UsageError(f"{path}: cannot write: {exc.strerror or exc}") from None
        raise
