"""Whole-file input and atomic output, with "-" meaning stdin / stdout.

An output file either appears complete or not at all: the bytes go to a temporary file in the
same directory, which is then renamed over the target (os.replace). If anything fails, the
temporary file is removed and an existing older output is left untouched: on an error, on
SIGINT and on SIGTERM (they raise, fpcell.core.signals). The temporary name carries the writer's
pid, `.<name>.<pid>.<hex>.tmp`, so the next write of the same output removes what a killed
process left (`sweep_stale`); a live process's temporary file is never touched.
"""

import os
import re
import secrets
import sys
from pathlib import Path

from fpcell.core.errors import UsageError
from fpcell.core.signals import temporary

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
    sweep_stale(target)
    try:
        with temporary(temp_path(target)) as tmp:  # removed on any exception; the name is this process's own
            write_synced(tmp, data)
            os.replace(tmp, target)
    except OSError as exc:
        raise UsageError(f"{path}: cannot write: {exc.strerror or exc}") from None


def write_synced(path: Path, data: bytes) -> None:
    """Create the file ``path`` (it must not exist) with ``data``, on disk when this returns."""
    # 0o666 lets the umask decide the final permissions, as for a plain open().
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
    with os.fdopen(fd, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())


def temp_path(target: Path, kind: str = "tmp") -> Path:
    """A new temporary name beside ``target``: ``.<name>.<pid>.<hex>.<kind>``."""
    return target.with_name(f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.{kind}")


def stale_temps(target: Path, kind: str = "tmp") -> list[Path]:
    """The `temp_path` names of ``target`` whose process no longer runs, sorted."""
    pattern = re.compile(re.escape(f".{target.name}.") + r"(\d{1,9})\.[0-9a-f]{8}\." + re.escape(kind))
    try:
        names = os.listdir(target.parent)
    except OSError:
        return []
    return sorted(target.parent / n for n in names if (m := pattern.fullmatch(n)) and not _running(int(m.group(1))))


def sweep_stale(target: Path) -> None:
    """Remove the temporary files that killed writers of ``target`` left (best effort)."""
    for stale in stale_temps(target):
        if not stale.is_dir() or stale.is_symlink():
            stale.unlink(missing_ok=True)


def _running(pid: int) -> bool:
    """Whether process ``pid`` exists (this one does; so does one we may not signal)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
