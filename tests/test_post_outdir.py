"""fp-post's OUTDIR: the manifest, a switch that leaves the old or the new complete program
whenever the process dies, user files kept, foreign folders refused without --force."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fpcell.core.digest import digest_bytes
from fpcell.post import outdir
from fpcell.post.outdir import differences, install, manifest_bytes, read_manifest, sweep
from post_cases import run_post, write_input

BIN = Path(sys.executable).parent
MANIFEST = "fpcell.manifest.json"
ONE_PART = ["fpcell.dat", "fpcell.src", "fpcell_01.dat", "fpcell_01.src"]  # the default program


@pytest.fixture(scope="module")
def traj(tmp_path_factory):
    return write_input("kr210-liner", tmp_path_factory.mktemp("outdir") / "traj.mcap")


def post(traj, out, *args):
    return run_post(traj, out, "krl", "joint", *args)


def program(folder: Path) -> dict:
    """The manifest of ``folder``'s program, asserting that the folder holds exactly that program."""
    manifest = read_manifest(folder / MANIFEST)
    assert manifest is not None, f"{folder}: no manifest"
    assert differences(folder, manifest) == {}, "the files are not the ones the manifest lists"
    return manifest


def user_files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and not p.name.startswith("fpcell")}


def test_the_manifest_lists_every_program_file_with_its_digest(traj, tmp_path):
    out = tmp_path / "out"
    r = post(traj, out, "--json")
    assert r.exit_code == 0, r.output
    report = json.loads(r.output)
    manifest = program(out)
    assert report["manifest"] == MANIFEST
    assert sorted(manifest["files"]) == sorted(f["name"] for f in report["files"]) == ONE_PART
    assert (manifest["program"], manifest["dialect"]) == ("fpcell", "krl")
    assert manifest["trajectory"] == digest_bytes(traj.read_bytes())
    assert sorted(os.listdir(tmp_path)) == ["out"]  # nothing left beside it


def test_a_new_program_replaces_only_the_old_one(traj, tmp_path):
    out = tmp_path / "out"
    assert post(traj, out, "--set", "post.max_motions_per_module=40").exit_code == 0
    assert len(program(out)["files"]) == 10  # fpcell + 4 parts, .src and .dat each
    (out / "notes.txt").write_text("mine")
    (out / "fpcell_notes.src").write_text("mine too")  # named like a part, but not in the manifest
    (out / "cad").mkdir()
    (out / "cad" / "liner.step").write_text("a folder of the user's")
    os.chmod(out, 0o750)
    before = user_files(out)
    r = post(traj, out)
    assert r.exit_code == 0, r.output
    assert sorted(program(out)["files"]) == ONE_PART
    assert sorted(os.listdir(out)) == sorted(["cad", *ONE_PART, "fpcell_notes.src", MANIFEST, "notes.txt"])
    assert user_files(out) == before
    assert out.stat().st_mode & 0o777 == 0o750
    assert sorted(os.listdir(tmp_path)) == ["out"]


def test_a_foreign_folder_is_refused_without_force(traj, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "fpcell.src").write_text("someone else's program")
    (out / "other.txt").write_text("theirs")
    r = post(traj, out)
    assert r.exit_code == 2 and r.output.count("\n") == 1 and "without any fp-post manifest" in r.output
    assert sorted(os.listdir(out)) == ["fpcell.src", "other.txt"]
    assert (out / "fpcell.src").read_text() == "someone else's program"
    r = post(traj, out, "--force")
    assert r.exit_code == 0, r.output
    program(out)
    assert (out / "other.txt").read_text() == "theirs"


def test_changed_and_clashing_files_are_refused_without_force(traj, tmp_path):
    out = tmp_path / "out"
    assert post(traj, out).exit_code == 0
    (out / "fpcell.src").write_text("edited on the controller")
    r = post(traj, out)
    assert r.exit_code == 2 and "fpcell.src: changed since fp-post wrote it" in r.output
    assert (out / "fpcell.src").read_text() == "edited on the controller"
    assert post(traj, out, "--force").exit_code == 0
    (out / "fpcell_02.src").write_text("the user's")  # in the way of a part of the next program
    r = post(traj, out, "--set", "post.max_motions_per_module=40")
    assert r.exit_code == 2 and "fpcell_02.src: not written by fp-post" in r.output
    assert (out / "fpcell_02.src").read_text() == "the user's"
    assert post(traj, out, "--set", "post.max_motions_per_module=40", "--force").exit_code == 0
    assert len(program(out)["files"]) == 10


def folder(path: Path, files: dict[str, bytes], extra: dict[str, bytes] = {}) -> Path:
    path.mkdir()
    (path / MANIFEST).write_bytes(manifest_bytes("fpcell", "krl", "sha256:" + "0" * 64, files))
    for name, blob in {**files, **extra}.items():
        (path / name).parent.mkdir(exist_ok=True)
        (path / name).write_bytes(blob)
    return path


OLD = {"fpcell.src": b"old main", "fpcell.dat": b"old data", "fpcell_01.src": b"old part", "fpcell_01.dat": b"old"}
NEW = {"fpcell.src": b"new main", "fpcell.dat": b"new data"}
USER = {"notes.txt": b"mine", "cad/liner.step": b"a folder of the user's"}
STEPS = ("link", "rename", "unlink", "rmdir", "_exchange")


def crash_at(step: int, staging: Path, target: Path, exchange: bool) -> bool:
    """Run `install` in a forked child that dies (os._exit) at its ``step``-th file system change;
    whether it got through without reaching that step."""
    pid = os.fork()
    if pid == 0:
        calls = [0]

        def counted(f):
            def run(*args, **kwargs):
                calls[0] += 1
                if calls[0] == step:
                    os._exit(9)
                return f(*args, **kwargs)
            return run

        for name in STEPS[:-1]:
            setattr(os, name, counted(getattr(os, name)))
        outdir._exchange = counted(outdir._exchange if exchange else lambda a, b: False)
        try:
            install(staging, target)
            code = 0
        except BaseException:
            code = 3
        os._exit(code)
    code = os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])
    assert code in (0, 9), "install raised"
    return code == 0


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2-exchange", "two-renames"])
def test_a_crash_at_any_step_leaves_the_old_or_the_new_program(tmp_path, exchange):
    step, versions = 0, set()
    while True:
        step += 1
        d = tmp_path / str(step)
        d.mkdir()
        target = folder(d / "out", OLD, USER)
        staging = folder(d / ".out.999999999.0123abcd.new", NEW)  # the pid of no process
        done = crash_at(step, staging, target, exchange)
        # right after the crash: a complete program, old or new; the user's files where they were
        # hard-linked (a folder may wait beside OUTDIR for the sweep)
        if exchange or os.path.exists(target):
            files = {n: (target / n).read_bytes() for n in program(target)["files"]}
            assert files in (OLD, NEW)
            assert set(os.listdir(target)) - set(files) - {MANIFEST} <= {"notes.txt", "cad"}
            assert (target / "notes.txt").read_bytes() == USER["notes.txt"]
        sweep(target)
        files = {n: (target / n).read_bytes() for n in program(target)["files"]}
        assert files in (OLD, NEW)
        versions.add("new" if files == NEW else "old")
        assert sorted(os.listdir(target)) == sorted({*files, MANIFEST, "notes.txt", "cad"})
        assert user_files(target) == USER
        assert os.listdir(d) == ["out"], "the sweep left something beside OUTDIR"
        if done:
            break
        assert step < 40
    assert versions == {"old", "new"} and step > 5


def test_sigterm_during_the_gate_leaves_the_old_program_and_no_temporary_folder(traj, tmp_path):
    out = tmp_path / "out"
    assert post(traj, out, "--set", "post.max_motions_per_module=40").exit_code == 0
    before = program(out)
    p = subprocess.Popen([BIN / "fp-post", traj, "--dialect", "krl", "-o", out],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    end = time.monotonic() + 60
    while not list(tmp_path.glob(".out.*.new")) and p.poll() is None and time.monotonic() < end:
        time.sleep(0.01)
    assert p.poll() is None, "fp-post ended before its new folder appeared"
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=30)
    assert p.returncode == 143
    assert err.decode() == "fp-post: interrupted by SIGTERM; no partial output left\n"
    assert program(out) == before
    assert sorted(os.listdir(tmp_path)) == ["out"]


def test_a_killed_run_is_swept_by_the_next(traj, tmp_path):
    out = tmp_path / "out"
    assert post(traj, out).exit_code == 0
    p = subprocess.Popen([BIN / "fp-post", traj, "--dialect", "krl", "-o", out, "--set", "post.max_motions_per_module=40"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    end = time.monotonic() + 60
    while not list(tmp_path.glob(".out.*.new/fpcell.src")) and p.poll() is None and time.monotonic() < end:
        time.sleep(0.01)
    p.kill()
    p.wait()
    assert len(list(tmp_path.glob(".out.*.new"))) == 1, "the killed run left no folder to sweep"
    assert sorted(program(out)["files"]) == ONE_PART
    assert post(traj, out, "--set", "post.max_motions_per_module=40").exit_code == 0
    assert len(program(out)["files"]) == 10
    assert sorted(os.listdir(tmp_path)) == ["out"]


def test_without_the_exchange_the_switch_is_two_renames(traj, tmp_path, monkeypatch):
    out = tmp_path / "out"
    assert post(traj, out, "--set", "post.max_motions_per_module=40").exit_code == 0
    (out / "notes.txt").write_text("mine")
    monkeypatch.setattr(outdir, "_exchange", lambda a, b: False)
    assert post(traj, out).exit_code == 0
    assert sorted(program(out)["files"]) == ONE_PART
    assert (out / "notes.txt").read_text() == "mine"
    assert sorted(os.listdir(tmp_path)) == ["out"]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="renameat2 is Linux's")
def test_the_exchange_swaps_two_folders_in_one_step(tmp_path):
    a, b = folder(tmp_path / "a", OLD), folder(tmp_path / "b", NEW)
    assert outdir._exchange(a, b)
    assert program(a)["files"].keys() == NEW.keys() and program(b)["files"].keys() == OLD.keys()
