"""SIGINT, SIGTERM and SIGKILL of a running stage: exit 130/143 with one line, no traceback, no
worker left, no temporary file left; stale temporary files of dead writers are swept."""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from fpcell.cli.path import main as fp_path
from fpcell.core.signals import Interrupted
from fpcell.io.atomic import stale_temps, write_bytes_atomic

BIN = Path(sys.executable).parent
pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc; PR_SET_PDEATHSIG")


@pytest.fixture(scope="module")
def path_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("signals") / "path.npz"
    r = CliRunner().invoke(fp_path, ["--cell", "kr210-liner", "-o", str(out), "--set",
                                     "path.plies=[{name: helix+45, method: helix, angle_deg: 45.0}]"])
    assert r.exit_code == 0, r.output
    return out


def children(pid: int) -> list[int]:
    """Live (not zombie) processes whose parent is ``pid``."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            stat = (entry / "stat").read_text()
        except (OSError, ValueError):
            continue
        fields = stat[stat.rindex(")") + 2:].split()  # after "pid (comm) "
        if fields[0] != "Z" and int(fields[1]) == pid:
            found.append(int(entry.name))
    return found


def running(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2] != "Z"


def catches(pid: int, sig: int) -> bool:
    """Whether process ``pid`` has a handler for ``sig`` (SigCgt in /proc/PID/status)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (sig - 1) & 1)
    return False


def poll(condition, timeout_s: float = 60.0) -> bool:
    """Whether ``condition()`` became true within the bound (checked every 50 ms)."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.05)
    return condition()


def start_graph(path_file: Path, out: Path, jobs: int) -> tuple[subprocess.Popen, list[int]]:
    """fp-graph with exact collision checks on ten liner courses (tens of seconds of work), in its
    own session; returns once it handles signals (with ``jobs`` > 1: once its workers run)."""
    p = subprocess.Popen([BIN / "fp-graph", path_file, "--cell", "kr210-liner", "-o", out, "--jobs", str(jobs),
                          "--set", "graph.courses=[helix+45/00*]", "--set", "graph.collision=exact"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    assert poll(lambda: catches(p.pid, signal.SIGTERM)), "the handlers were not installed"
    if jobs > 1:
        assert poll(lambda: len(children(p.pid)) == jobs), "the workers did not start"
    assert p.poll() is None, p.communicate()
    return p, children(p.pid)


@pytest.mark.parametrize("sig,jobs,group", [(signal.SIGINT, 2, False), (signal.SIGINT, 2, True),
                                            (signal.SIGTERM, 2, False), (signal.SIGTERM, 1, False)])
def test_interrupt_exits_with_one_line_and_no_worker(path_file, tmp_path, sig, jobs, group):
    p, workers = start_graph(path_file, tmp_path / "graph.npz", jobs)
    (os.killpg if group else os.kill)(p.pid, sig)  # the group: a Ctrl-C reaches the workers too
    out, err = p.communicate(timeout=30)
    assert p.returncode == 128 + sig
    assert err.decode() == f"fp-graph: interrupted by {signal.Signals(sig).name}; no partial output left\n"
    assert out == b""
    assert poll(lambda: not any(running(w) for w in workers), 10.0), "a worker outlived its parent"
    assert sorted(os.listdir(tmp_path)) == []


def test_workers_die_with_a_killed_parent(path_file, tmp_path):
    p, workers = start_graph(path_file, tmp_path / "graph.npz", 2)
    p.kill()
    assert poll(lambda: not any(running(w) for w in workers), 2.0), "a worker outlived its killed parent"
    out, err = p.communicate(timeout=30)  # until the last writer (any worker) closes the pipes
    assert (out, err) == (b"", b"")  # no worker wrote a BrokenPipe traceback


WRITER = textwrap.dedent("""
    import os, sys, time
    from fpcell.core.signals import handled_signals
    from fpcell.io.atomic import write_bytes_atomic

    def slow_fsync(fd):  # the signal arrives while the temporary file is open
        print("writing", flush=True)
        time.sleep(60)

    os.fsync = slow_fsync
    with handled_signals("writer"):
        try:
            write_bytes_atomic(sys.argv[1], b"new")
        except KeyboardInterrupt as e:
            sys.exit(e.exit_code)
""")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_atomic_writer_removes_its_temporary_file_on_a_signal(tmp_path, sig):
    out = tmp_path / "a.bin"
    out.write_bytes(b"old")
    p = subprocess.Popen([sys.executable, "-c", WRITER, out], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout.readline() == b"writing\n"
    assert len(os.listdir(tmp_path)) == 2  # the output and the temporary file
    p.send_signal(sig)
    _, err = p.communicate(timeout=30)
    assert p.returncode == 128 + sig, err
    assert os.listdir(tmp_path) == ["a.bin"] and out.read_bytes() == b"old"


def test_interrupted_in_process_removes_the_temporary_file(tmp_path, monkeypatch):
    out = tmp_path / "a.bin"

    def interrupted(fd):
        raise Interrupted(signal.SIGTERM)

    monkeypatch.setattr(os, "fsync", interrupted)
    with pytest.raises(Interrupted) as info:
        write_bytes_atomic(out, b"x")
    assert info.value.exit_code == 143
    assert os.listdir(tmp_path) == []


def dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_temporary_files_of_dead_writers_are_swept(tmp_path):
    out = tmp_path / "graph.npz"
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        dead = tmp_path / f".graph.npz.{dead_pid()}.0123abcd.tmp"
        alive = tmp_path / f".graph.npz.{live.pid}.89abcdef.tmp"
        mine = tmp_path / f".graph.npz.{os.getpid()}.00000000.tmp"
        other = tmp_path / f".other.npz.{dead_pid()}.0123abcd.tmp"  # another output's
        for f in (dead, alive, mine, other):
            f.write_bytes(b"partial")
        assert stale_temps(out) == [dead]
        write_bytes_atomic(out, b"new")
        assert sorted(os.listdir(tmp_path)) == sorted(p.name for p in (out, alive, mine, other))
    finally:
        live.kill()
        live.wait()


SWALLOWER = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from fpcell.core.signals import handled_signals, temporary

    with handled_signals("swallower"), temporary(Path(sys.argv[1])) as tmp:
        tmp.write_bytes(b"partial")
        started = False
        while True:  # as a library catching BaseException (trimesh's optional imports) does
            try:
                if not started:
                    started = True
                    print("running", flush=True)
                time.sleep(0.01)
            except BaseException:
                pass
""")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_watchdog_exits_when_the_interrupt_is_swallowed(tmp_path, sig):
    tmp = tmp_path / ".out.tmp"
    p = subprocess.Popen([sys.executable, "-c", SWALLOWER, tmp], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout.readline() == b"running\n" and tmp.exists()
    p.send_signal(sig)
    _, err = p.communicate(timeout=30)
    assert p.returncode == 128 + sig, err.decode()
    assert err.decode() == f"swallower: interrupted by {signal.Signals(sig).name}; no partial output left\n"
    assert not tmp.exists()


DEFERRER = textwrap.dedent("""
    import os, signal, sys
    from fpcell.core.signals import deferred_signals, handled_signals

    with handled_signals("deferrer"):
        try:
            with deferred_signals():
                os.kill(os.getpid(), signal.SIGTERM)
                for _ in range(1000):  # the handler runs in here, and must not raise
                    pass
                print("the block ran to its end", flush=True)
        except KeyboardInterrupt as e:
            os.kill(os.getpid(), signal.SIGINT)  # a second signal must not cut the cleanup
            for _ in range(1000):
                pass
            print("then", type(e).__name__, e.exit_code, flush=True)
            sys.exit(e.exit_code)
""")


def test_a_signal_inside_deferred_signals_raises_at_its_end_and_a_second_is_ignored():
    r = subprocess.run([sys.executable, "-c", DEFERRER], capture_output=True, timeout=60)
    assert r.returncode == 143, r.stderr
    assert r.stdout == b"the block ran to its end\nthen Interrupted 143\n"


POOL = textwrap.dedent("""
    import time
    from fpcell.core.signals import exit_on_signal, handled_signals, worker_pool

    def work(k):
        time.sleep(60)
        return k

    with handled_signals("pooler"):
        try:
            with worker_pool(2) as pool:  # as fp-plan and fp-smooth use it
                print("running", flush=True)
                pool.map(work, range(4), chunksize=1)
        except KeyboardInterrupt as e:
            exit_on_signal("pooler", e.signum)
""")


def ignores(pid: int, sig: int) -> bool:
    """Whether process ``pid`` ignores ``sig`` (SigIgn in /proc/PID/status)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigIgn:"):
            return bool(int(line.split()[1], 16) >> (sig - 1) & 1)
    return False


@pytest.mark.parametrize("sig,group", [(signal.SIGINT, True), (signal.SIGTERM, False), (signal.SIGKILL, False)])
def test_pool_workers_die_with_their_parent(sig, group):
    p = subprocess.Popen([sys.executable, "-c", POOL], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         start_new_session=True)
    assert p.stdout.readline() == b"running\n"
    assert poll(lambda: len(children(p.pid)) == 2 and all(ignores(w, signal.SIGINT) for w in children(p.pid)))
    workers = children(p.pid)
    (os.killpg if group else os.kill)(p.pid, sig)
    assert poll(lambda: not any(running(w) for w in workers), 10.0), "a worker outlived its parent"
    _, err = p.communicate(timeout=30)
    assert p.returncode == (128 + sig if sig != signal.SIGKILL else -sig)
    assert err.decode() == ("" if sig == signal.SIGKILL else
                            f"pooler: interrupted by {signal.Signals(sig).name}; no partial output left\n")
