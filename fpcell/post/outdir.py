"""The program folder (OUTDIR): a manifest of what fp-post wrote, and a switch in one rename.

Every program comes with ``<program>.manifest.json`` (`manifest_bytes`): the program's name,
dialect and trajectory digest and the sha256 of each of its files. fp-post only replaces or
removes files that the previous manifest of the same program lists, and only as fp-post wrote
them (`claim`); it refuses a non-empty folder without any manifest (not fp-post's) and a user's
file in the way of a program file, unless ``--force``.

The switch (`install`): the complete new folder is built beside OUTDIR
(``.<OUTDIR>.<pid>.<hex>.new``: the checked program, its manifest, and hard links to every entry
of OUTDIR that is not the old program), then exchanged with OUTDIR by one
renameat2(RENAME_EXCHANGE). A crash at any point leaves OUTDIR with the old or the new complete
program, as its manifest says. The old folder, now at the temporary name, is emptied: the old
program goes, entries that could not be hard-linked (folders) move into OUTDIR. Where the
exchange is not available (not Linux, or a file system without it) OUTDIR is renamed aside
(``….old``) and the new folder renamed in; a crash between the two renames leaves no OUTDIR,
and the next run renames the old one back. Each run first sweeps what killed runs left beside
OUTDIR (`sweep`), whatever their state, by the same rule.
"""

import ctypes
import errno
import json
import os
import stat
import sys
from pathlib import Path
from typing import Iterable

from fpcell.core.digest import digest_bytes, digest_file
from fpcell.core.errors import UsageError
from fpcell.core.signals import deferred_signals, release, remove_path
from fpcell.io.atomic import stale_temps

MANIFEST_SUFFIX = ".manifest.json"
FORMAT = "fpcell.program/1"
_AT_FDCWD = -100
_RENAME_EXCHANGE = 2


def manifest_name(program: str) -> str:
    return program + MANIFEST_SUFFIX


def manifest_bytes(program: str, dialect: str, trajectory: str, files: dict[str, bytes]) -> bytes:
    """The manifest of a program: its files' names and sha256 digests (sorted JSON)."""
    data = {"format": FORMAT, "program": program, "dialect": dialect, "trajectory": trajectory,
            "files": {name: digest_bytes(blob) for name, blob in sorted(files.items())}}
    return (json.dumps(data, indent=2, sort_keys=True) + "\n").encode("ascii")


def read_manifest(path: Path) -> dict | None:
    """The manifest in ``path``, or None if it is missing or not an fp-post manifest."""
    try:
        data = json.loads(path.read_bytes())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != FORMAT or not isinstance(data.get("files"), dict):
        return None
    plain = all(os.path.basename(n) == n and n not in ("", ".", "..") and isinstance(d, str)
                for n, d in data["files"].items())
    return data if plain else None  # a name with a path in it is nothing fp-post wrote


def program_files(folder: Path, name: str) -> set[str]:
    """The files the manifest ``name`` in ``folder`` lists, and the manifest itself (none if
    there is no such manifest)."""
    manifest = read_manifest(folder / name)
    return set(manifest["files"]) | {name} if manifest else set()


def differences(folder: Path, manifest: dict) -> dict[str, str]:
    """The files of ``manifest`` that ``folder`` lacks ("missing") or holds otherwise ("changed")."""
    found = {}
    for name, digest in manifest["files"].items():
        path = folder / name
        if not path.is_file():
            found[name] = "missing"
        elif digest_file(path) != digest:
            found[name] = "changed"
    return found


def claim(target: Path, shown: str, program: str, names: Iterable[str], force: bool) -> None:
    """Check that the program ``names`` (its files and manifest) may go into ``target`` (``shown``
    in messages), after sweeping what killed runs left; UsageError (one line) if not: ``target``
    is not a folder; or, unless ``force``, it is a non-empty folder without any fp-post manifest,
    a file the previous manifest lists was changed, or a file that no manifest lists is in the way
    of a program file."""
    sweep(target)
    if not os.path.lexists(target):
        return
    if not target.is_dir():
        raise UsageError(f"{shown}: exists and is not a directory; give a directory for the program files")
    entries = set(os.listdir(target))
    if force or not entries:
        return
    manifests = {n: read_manifest(target / n) for n in entries if n.endswith(MANIFEST_SUFFIX)}
    if not any(manifests.values()):
        raise UsageError(f"{shown}: not empty and without any fp-post manifest (*{MANIFEST_SUFFIX}), so its files "
                         "are not fp-post's; give an empty or new folder, or --force to write the program among them")
    old = manifests.get(manifest_name(program))
    changed = [n for n, why in differences(target, old).items() if why == "changed"] if old else []
    if changed:
        raise UsageError(f"{shown}/{changed[0]}: changed since fp-post wrote it (see {manifest_name(program)}); "
                         "move it away, or --force to replace it")
    clash = sorted(set(names) & entries - program_files(target, manifest_name(program)))
    if clash:
        raise UsageError(f"{shown}/{clash[0]}: not written by fp-post (not in {manifest_name(program)}); "
                         "move it away, or --force to replace it")


def install(staging: Path, target: Path) -> None:
    """Make the complete folder ``staging`` (program and manifest) the folder ``target``, keeping
    every entry of ``target`` that is not the program it replaces. Signals wait until it is
    done; on an error nothing has changed (``staging`` is the caller's to remove)."""
    with deferred_signals():
        aside = _switch(staging, target)
        release(staging)  # from here on it is the old folder, or gone
        if aside is not None:
            _dispose(aside, target)


def _switch(staging: Path, target: Path) -> Path | None:
    """Put ``staging`` in the place of ``target``; returns where the old folder went (None if
    there was none). Raises with nothing changed."""
    if not os.path.lexists(target):
        os.rename(staging, target)
        return None
    os.chmod(staging, stat.S_IMODE(target.stat().st_mode))
    old = set().union(*(program_files(target, m.name) for m in staging.glob("*" + MANIFEST_SUFFIX)))
    for entry in os.scandir(target):  # hard links keep the user's files in OUTDIR throughout
        if entry.name not in old and not os.path.lexists(staging / entry.name):
            try:
                os.link(entry.path, staging / entry.name, follow_symlinks=False)
            except OSError:  # a folder, or a file system without hard links: moved after the switch
                pass
    if _exchange(staging, target):
        return staging
    aside = staging.with_suffix(".old")
    os.rename(target, aside)
    try:
        os.rename(staging, target)
    except BaseException:
        os.rename(aside, target)
        raise
    return aside


def _exchange(a: Path, b: Path) -> bool:
    """Swap two folders in one step (Linux renameat2 RENAME_EXCHANGE); False, with nothing
    changed, where that is not available."""
    renameat2 = getattr(ctypes.CDLL(None, use_errno=True), "renameat2", None) if sys.platform.startswith("linux") else None
    if renameat2 is None:
        return False
    renameat2.argtypes = (ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint)
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _dispose(folder: Path, target: Path) -> None:
    """Empty and remove ``folder``, a new or old program folder beside ``target``. A program
    whose manifest here differs from ``target``'s is the replaced (or never installed) one: its
    files and manifest go; so does every entry ``target`` has too (a hard link, or a file the new
    program replaced); the rest (the user's) moves into ``target``. Best effort: what cannot be
    removed is left for the next sweep."""
    replaced = set().union(*(program_files(folder, m.name) for m in folder.glob("*" + MANIFEST_SUFFIX)
                             if _bytes(target / m.name) != _bytes(m)))
    for entry in os.scandir(folder):
        try:
            if entry.name in replaced or os.path.lexists(target / entry.name):
                remove_path(Path(entry.path))
            else:
                os.rename(entry.path, target / entry.name)
        except OSError:
            pass
    try:
        folder.rmdir()
    except OSError:
        pass


def _bytes(path: Path) -> bytes | None:
    try:
        return path.read_bytes()
    except OSError:
        return None


def sweep(target: Path) -> None:
    """Clean up what killed fp-post runs left beside ``target``: an old folder renamed aside
    goes back when ``target`` is missing; every other leftover is emptied as `_dispose` does."""
    for old in stale_temps(target, "old"):
        if os.path.lexists(target):
            _dispose(old, target)
        else:
            try:
                os.rename(old, target)
            except OSError:
                pass
    for new in stale_temps(target, "new"):
        if os.path.lexists(target):
            _dispose(new, target)
        else:
            remove_path(new)
