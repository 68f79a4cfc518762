"""SIGINT and SIGTERM: exit 130 / 143 with one line, no temporary file left, no worker left.

A command runs inside `handled_signals` (fpcell.cli.common does). Either signal raises
`Interrupted` in the main thread, so every ``finally`` and ``except BaseException`` runs (a path
registered with `temporary` is removed as on any exception); the command then calls
`exit_on_signal`. Should the main thread not get there within `GRACE_S` (stuck in native code,
or a library that swallows BaseException, as trimesh's optional imports do), a watchdog thread
woken by the signal itself (signal.set_wakeup_fd) exits for it: it removes the `temporary`
paths, kills the workers and exits the same way. A step that must not be cut in two (the switch
of a program folder) runs inside `deferred_signals`: a signal raises at its end, and the
watchdog waits for it.

`worker_pool` forks workers that ignore SIGINT (a Ctrl-C reaches the whole process group; only
the parent reports it), take SIGTERM's default action, and on Linux are killed by the kernel
when their parent dies, even by SIGKILL (prctl PR_SET_PDEATHSIG). On an interrupt the parent
kills them instead of waiting for them.
"""

import contextlib
import ctypes
import multiprocessing
import multiprocessing.pool
import os
import shutil
import signal
import sys
import threading
from pathlib import Path
from typing import Iterator

HANDLED = (signal.SIGINT, signal.SIGTERM)
GRACE_S = 1.0  # how long the watchdog leaves the main thread to exit by itself
_PR_SET_PDEATHSIG = 1

_owner = 0  # pid of the process that installed the handlers; a forked child is not it
_deferred = 0  # depth of deferred_signals blocks
_pending: list[int] = []  # signals received inside them
_raised = False  # an Interrupted was raised: later signals are ignored (the watchdog still exits)
_critical = threading.RLock()  # held by deferred_signals, taken by the watchdog before it cleans up
_exiting = threading.Lock()  # one exit line, whichever thread gets there first
_temporaries: set[Path] = set()


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM received; ``exit_code`` is 128 + the signal number (130, 143)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum
        self.exit_code = 128 + signum


def _raise(signum: int, _frame) -> None:
    global _raised
    if os.getpid() != _owner:  # a freshly forked worker, before its initializer ran
        os._exit(128 + signum)
    if _raised:  # the first one is on its way out: a second must not cut its cleanup short
        return
    if _deferred:
        _pending.append(signum)
        return
    _raised = True
    raise Interrupted(signum)


@contextlib.contextmanager
def handled_signals(prog: str) -> Iterator[None]:
    """Inside the block SIGINT and SIGTERM raise `Interrupted` (main thread only), backed by the
    watchdog; the previous handlers come back after it. Outside the main thread (which alone
    receives signals) it does nothing."""
    global _owner, _raised
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _owner, _raised = os.getpid(), False
    read_end, write_end = os.pipe()
    os.set_blocking(write_end, False)
    done = threading.Event()
    previous = {signum: signal.signal(signum, _raise) for signum in HANDLED}
    previous_fd = signal.set_wakeup_fd(write_end, warn_on_full_buffer=False)
    threading.Thread(target=_watchdog, args=(prog, read_end, done), name="fpcell-signals", daemon=True).start()
    try:
        yield
    finally:
        done.set()
        signal.set_wakeup_fd(previous_fd)
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        os.close(write_end)  # the watchdog reads the end of the pipe and stops


def _watchdog(prog: str, read_end: int, done: threading.Event) -> None:
    received = os.read(read_end, 1)  # the signal number, written by the C-level handler
    os.close(read_end)
    if received and not done.wait(GRACE_S):
        exit_on_signal(prog, received[0])


def exit_on_signal(prog: str, signum: int) -> None:
    """Remove the registered temporary paths, kill the workers, print one line on stderr and
    exit 128 + ``signum`` at once (the interpreter's shutdown would wait for abandoned pools)."""
    if threading.current_thread() is threading.main_thread():
        for handled in HANDLED:
            signal.signal(handled, signal.SIG_IGN)  # a second Ctrl-C must not cut this exit
    with _exiting, _critical:
        for path in list(_temporaries):
            remove_path(path)
        for child in multiprocessing.active_children():
            child.kill()
        try:
            print(f"{prog}: interrupted by {signal.Signals(signum).name}; no partial output left", file=sys.stderr)
            sys.stdout.flush()
            sys.stderr.flush()
        except OSError:  # a reader that went away (a closed pipe) gets no line
            pass
        os._exit(128 + signum)


@contextlib.contextmanager
def temporary(path: Path) -> Iterator[Path]:
    """Register ``path``, a file or folder the block creates: it is removed if the block raises
    (a signal included) or the watchdog exits, unless `release` d first."""
    _temporaries.add(path)
    try:
        yield path
    except BaseException:
        if path in _temporaries:
            remove_path(path)
        raise
    finally:
        _temporaries.discard(path)


def release(path: Path) -> None:
    """``path`` is no longer a `temporary` one (it became the output or its place): keep it."""
    _temporaries.discard(path)


def remove_path(path: Path) -> None:
    """Remove a file, link or folder tree if it exists."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


@contextlib.contextmanager
def deferred_signals() -> Iterator[None]:
    """Run a block that a signal must not cut: a signal received inside raises at its end."""
    global _deferred, _raised
    with _critical:
        _deferred += 1
        try:
            yield
        finally:
            _deferred -= 1
    if not _deferred and _pending:
        signum = _pending[0]
        _pending.clear()
        _raised = True
        raise Interrupted(signum)


def _init_worker(parent: int) -> None:
    signal.set_wakeup_fd(-1)  # the parent's watchdog pipe is not this process's
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)


@contextlib.contextmanager
def worker_pool(jobs: int) -> Iterator[multiprocessing.pool.Pool]:
    """A pool of ``jobs`` forked workers (they inherit the caller's module state). On an
    interrupt the workers are killed at once and the pool is abandoned (the command exits);
    otherwise it is terminated as ``with Pool`` does."""
    pool = multiprocessing.get_context("fork").Pool(jobs, initializer=_init_worker, initargs=(os.getpid(),))
    try:
        yield pool
    except KeyboardInterrupt:
        for child in multiprocessing.active_children():
            child.kill()
        raise
    except BaseException:
        pool.terminate()
        raise
    pool.close()
    pool.join()
