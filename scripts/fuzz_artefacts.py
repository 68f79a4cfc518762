"""Fixed-seed fuzzer of the artefact readers: real artefacts of every kind (planar-2r path, graph
and plan; the synthetic kr210-liner trajectory for fp-post) mutated — truncations, byte flips,
member deletions, dtype and shape changes, out-of-range indices, NaN/inf, non-orthonormal frames,
summary and config edits, cross-cell swaps — and the stage that reads each kind run on every
mutant, and fp-info too.

    .venv/bin/python scripts/fuzz_artefacts.py [--seed 1] [--tries 8] [--timeout 60]

Prints the table category × tries × outcome (exit code counts of the stage and of fp-info) and
exits 1 on any failure: an exit 1 or an unknown code, an uncaught exception, a hang (past --timeout), an error that is not
one line, an output (or a temporary file) left by a refused run, an accepted run whose output the
next stage cannot read, or a program that differs from the one of the unforged trajectory.
"""

import argparse
import dataclasses
import io
import signal
import sys
import tempfile
import time
import zipfile
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from forge import (KINDS, PROGRAMS, Run, edit_npz, edit_trajectory, invoke, make_inputs, run_stage, with_point_data,  # noqa: E402
                   with_summary)
from fpcell.cell.model import artefact_cell  # noqa: E402
from fpcell.cli.info import main as fp_info  # noqa: E402
from fpcell.graph.artefact import graph_cell, read_graph  # noqa: E402
from fpcell.io import JointSeries, read_trajectory  # noqa: E402
from fpcell.io.trajectory_checks import check_trajectory  # noqa: E402
from fpcell.motion.pipeline import read_plan  # noqa: E402
from post_cases import files_of, without_trajectory_digest  # noqa: E402

CATEGORIES = ("truncate", "byte flip", "delete member", "dtype", "shape", "index", "NaN/inf", "frames",
              "summary/config", "cross-cell")
OTHER_CELL = {"path": "kr210-liner", "graph": "kr210-liner", "plan": "irb6700-mold", "traj": "irb6700-mold"}
INDEX_MEMBERS = {"path": ("course_start", "course_ply"), "graph": ("c000.path_index", "c000.status", "c000.pair",
                                                                   "grid_shape"),
                 "plan": ("task_index", "branch", "node", "bottleneck"), "traj": ("task_index", "branch")}
FRAME_MEMBERS = {"path": "frames", "graph": "c000.frames", "plan": "T_part_task", "traj": None}


class Hang(BaseException):
    """A run past the timeout (a BaseException, so that no stage's error handling catches it)."""


@dataclass
class Row:
    """One category: tries, exit code counts of the stage and of fp-info on the same mutants, the
    mutants the stage accepted and the failures (one line each)."""

    category: str
    tries: int = 0
    exits: Counter = field(default_factory=Counter)
    info: Counter = field(default_factory=Counter)
    accepted: list = field(default_factory=list)
    failures: list = field(default_factory=list)


def _npz(kind: str):
    """Whether artefacts of `kind` are .npz files (else MCAP)."""
    return KINDS[kind][0].endswith(".npz")


def _mutate_bytes(rng, data: bytes, category: str) -> bytes:
    """`data` cut at a random length (truncate) or with 1–4 random bytes flipped."""
    if category == "truncate":
        return data[: int(rng.integers(0, len(data)))]
    out = bytearray(data)
    for i in rng.integers(0, len(out), int(rng.integers(1, 5))):
        out[i] ^= int(rng.integers(1, 256))
    return bytes(out)


def _pick(rng, names):
    """One of `names` (sorted first, so the draw depends on the seed only), None if empty."""
    names = sorted(names)
    return names[int(rng.integers(len(names)))] if names else None


def _dtype(rng, a: np.ndarray) -> np.ndarray:
    """`a` as another dtype (float32, int8, int64, uint8, bool, complex, str)."""
    target = [np.float32, np.int8, np.int64, np.uint8, bool, np.complex128, str][int(rng.integers(7))]
    try:
        with np.errstate(invalid="ignore"):
            return a.astype(target)
    except (TypeError, ValueError):
        return np.zeros(a.shape, target)


def _shape(rng, a: np.ndarray) -> np.ndarray:
    """`a` as 0-d, flattened, one row short, with an axis more, transposed (or doubled) or empty."""
    choice = int(rng.integers(6))
    if choice == 0:
        return np.array(a.flat[0] if a.size else 0)
    if choice == 1:
        return a.ravel()
    if choice == 2:
        return a[:-1] if a.ndim else a[None]
    if choice == 3:
        return a[None]
    if choice == 4:
        return a.T if a.ndim > 1 else np.concatenate([a, a]) if a.ndim else a[None]
    return a[:0] if a.ndim else a[None][:0]


def _index(rng, a: np.ndarray) -> np.ndarray:
    """`a` with one value set to −1, −2, n, n + 1, 10⁶ or 2³¹ − 1 (n: its length; clipped to the dtype)."""
    a = a.copy()
    if a.size:
        n = max(a.shape[0], 1)
        value = [-1, -2, n, n + 1, 10**6, 2**31 - 1][int(rng.integers(6))]
        info = np.iinfo(a.dtype) if a.dtype.kind in "iu" else None
        a.flat[int(rng.integers(a.size))] = value if info is None else np.clip(value, info.min, info.max)
    return a


def _nonfinite(rng, a: np.ndarray) -> np.ndarray | None:
    """`a` (float) with one value NaN, inf or −inf; None if it holds no floats."""
    if a.dtype.kind != "f" or not a.size:
        return None
    a = a.copy()
    a.flat[int(rng.integers(a.size))] = [np.nan, np.inf, -np.inf][int(rng.integers(3))]
    return a


def _frames(rng, f: np.ndarray) -> np.ndarray:
    """Frames (n, 4, 4) with one sheared, scaled, reflected, off in its bottom row or with two axes swapped."""
    f = f.copy()
    eps = [1e-8, 1e-6, 1e-3][int(rng.integers(3))]
    i = int(rng.integers(len(f)))
    choice = int(rng.integers(5))
    if choice == 0:
        f[i, 0, 1] += eps  # shear
    elif choice == 1:
        f[i, :3, :3] *= 1 + eps  # scale
    elif choice == 2:
        f[i, :3, 2] *= -1  # reflection
    elif choice == 3:
        f[i, 3, int(rng.integers(3))] = eps  # bottom row
    else:
        f[i, :3, [0, 1]] = f[i, :3, [1, 0]]  # swapped axes
    return f


def _summary(rng, env):
    """(envelope, note) with one summary, config or inputs entry dropped or changed."""
    choice = int(rng.integers(6))
    if choice == 0:
        return with_summary(env, ("cell",)), "summary.cell dropped"
    if choice == 1:
        cell = [123, None, "", "no-such-cell", "../../..", ["planar-2r"], True][int(rng.integers(7))]
        return with_summary(env, cell=cell), f"summary.cell = {cell!r}"
    if choice == 2:
        return dataclasses.replace(env, config={}), "config emptied"
    if choice == 3:
        key = _pick(rng, env.config)
        return dataclasses.replace(env, config={**env.config, key: {"nonsense_key": 1}}), f"config.{key} replaced"
    if choice == 4:
        value = [-1, "x", 3, 2.5][int(rng.integers(4))]
        return with_summary(env, violations=value), f"summary.violations = {value!r}"
    key = _pick(rng, env.inputs)
    return dataclasses.replace(env, inputs={k: v for k, v in env.inputs.items() if k != key}), f"inputs.{key} dropped"


def _describe(name: str, old: np.ndarray, new: np.ndarray) -> str:
    """What changed in a member: dtype and shape, or how many values."""
    if old.dtype == new.dtype and old.shape == new.shape:
        with np.errstate(invalid="ignore"):
            changed = np.flatnonzero((old != new).ravel() & ~(np.isnan(old) & np.isnan(new)).ravel()
                                     if old.dtype.kind == "f" else (old != new).ravel())
        return f"{name}: {changed.size} values changed, first [{changed[0] if changed.size else '-'}]" + (
            f" {old.flat[changed[0]]!r} → {new.flat[changed[0]]!r}" if changed.size else "")
    return f"{name}: {old.dtype} {old.shape} → {new.dtype} {new.shape}"


def mutant(rng, category: str, kind: str, src: Path, dst: Path) -> tuple[Path, tuple, str] | None:
    """One mutant of `src` in `category` written to `dst`: (file, the stage's extra arguments, what
    was changed); None if the category does not apply to this kind (or the draw)."""
    if category in ("truncate", "byte flip"):
        data = src.read_bytes()
        dst.write_bytes(_mutate_bytes(rng, data, category))
        return dst, (), f"{len(dst.read_bytes())} of {len(data)} bytes" if category == "truncate" else "bytes flipped"
    if category == "cross-cell":
        other = OTHER_CELL[kind]
        if kind == "path":  # a path of planar-2r given to another cell's fp-graph
            return src, ("--cell", other), f"--cell {other}"
        if _npz(kind):
            return edit_npz(src, dst, kind, lambda env, arrays: (with_summary(env, cell=other), arrays)), (), \
                f"summary.cell = {other}"
        return edit_trajectory(src, dst, kind, lambda art: dataclasses.replace(
            art, envelope=with_summary(art.envelope, cell=other))), (), f"summary.cell = {other}"
    if _npz(kind):
        return _npz_mutant(rng, category, kind, src, dst)
    return _trajectory_mutant(rng, category, kind, src, dst)


def _npz_mutant(rng, category, kind, src, dst):
    if category == "delete member":  # any zip member, the envelope too
        with zipfile.ZipFile(src) as zf:
            names = zf.namelist()
            drop = _pick(rng, names)
            out = io.BytesIO()
            with zipfile.ZipFile(out, "w") as zw:
                for name in names:
                    if name != drop:
                        zw.writestr(name, zf.read(name))
        dst.write_bytes(out.getvalue())
        return dst, (), f"{drop} deleted"
    note = {}

    def edit(env, arrays):
        if category == "summary/config":
            env, note["what"] = _summary(rng, env)
            return env, arrays
        if category == "index":
            name = _pick(rng, INDEX_MEMBERS[kind])
        elif category == "frames":
            name = FRAME_MEMBERS[kind]
        else:
            name = _pick(rng, [k for k, v in arrays.items() if category != "NaN/inf" or v.dtype.kind == "f"])
        change = {"dtype": _dtype, "shape": _shape, "index": _index, "NaN/inf": _nonfinite, "frames": _frames}[category]
        value = change(rng, arrays[name])
        if value is not None:
            note["what"] = _describe(name, arrays[name], value)
            arrays[name] = value
        return env, arrays

    edit_npz(src, dst, kind, edit)
    return (dst, (), note["what"]) if "what" in note else None


def _trajectory_mutant(rng, category, kind, src, dst):
    def edit(art):
        """(mutated artefact, note) or None."""
        if category == "summary/config":
            env, what = _summary(rng, art.envelope)
            return dataclasses.replace(art, envelope=env), what
        if category == "delete member":
            name = _pick(rng, list(art.point_data) + ["samples"])
            return (dataclasses.replace(art, samples=None) if name == "samples"
                    else with_point_data(art, **{name: None})), f"{name} deleted"
        if category == "index":
            name = _pick(rng, INDEX_MEMBERS[kind])
            if name == "task_index":
                value = _index(rng, art.task_index)
                return dataclasses.replace(art, task_index=value), _describe(name, art.task_index, value)
            value = _index(rng, art.point_data[name])
            return with_point_data(art, **{name: value}), _describe(name, art.point_data[name], value)
        if category == "frames":
            name = FRAME_MEMBERS[kind]
            if name is None:
                return None
            value = _frames(rng, art.point_data[name])
            return with_point_data(art, **{name: value}), _describe(name, art.point_data[name], value)
        if category == "shape" and rng.integers(2):  # fewer knots, every per-knot array cut alike
            k, n = art.knots, int(rng.integers(1, 3))
            return dataclasses.replace(
                art, knots=JointSeries(k.t[:n], k.q[:n], None if k.qd is None else k.qd[:n],
                                       None if k.qdd is None else k.qdd[:n]),
                course=art.course[:n], task_index=art.task_index[:n],
                point_data={m: v[:n] if len(v) == k.n else v for m, v in art.point_data.items()}), f"{n} knots"
        name = _pick(rng, [m for m, v in art.point_data.items() if category != "NaN/inf" or v.dtype.kind == "f"])
        change = {"dtype": _dtype, "shape": _shape, "NaN/inf": _nonfinite}[category]
        value = change(rng, art.point_data[name]) if name else None
        if value is None:
            return None
        return with_point_data(art, **{name: value}), _describe(name, art.point_data[name], value)

    try:
        made = edit(read_trajectory(src, kind, 1))
    except ValueError:  # a mutant the data model refuses to hold (it is refused on reading too)
        return None
    if made is None:
        return None
    art, what = made
    edit_trajectory(src, dst, kind, lambda _: art)
    return dst, (), what


def _readable(kind: str, out: Path, honest: dict | None) -> str | None:
    """Why an accepted run's output is not what the next stage reads (None if it is): its reader's
    checks fail, or fp-post wrote another program than of the unforged trajectory (`honest`)."""
    try:
        if kind == "path":
            graph_cell(read_graph(out / "output"), out / "output")
        elif kind == "graph":
            read_plan(out / "output")
        elif kind == "plan":
            art = read_trajectory(out / "output", "traj", 1)
            check_trajectory(art, "output", artefact_cell("output", art.envelope, "fp-smooth"), "fp-smooth", "plan")
        elif without_trajectory_digest(files_of(out / "program")) != honest:
            return "unsafe program: differs from the unforged trajectory's"
    except Exception as e:  # any failure to read back is a mixed output
        return f"mixed output: {type(e).__name__}: {e}"
    return None


def _alarm(signum, frame):
    """SIGALRM handler of the per-run timeout."""
    raise Hang()


def fuzz(inputs: dict[str, Path], work: Path, seed: int = 1, tries: int = 8, timeout: float = 60.0) -> list[Row]:
    """Run `tries` mutants per category and kind of the real artefacts `inputs` (kind -> file,
    `forge.make_inputs`), in `work`; the table rows."""
    rng = np.random.default_rng(seed)
    honest_run = run_stage("traj", inputs["traj"], work / "honest")
    if honest_run.exit_code != 0:
        raise RuntimeError(f"fp-post fails on the unforged trajectory: {honest_run.lines}")
    honest = without_trajectory_digest(files_of(work / "honest" / "program"))
    rows, count = [], 0
    previous = signal.signal(signal.SIGALRM, _alarm)
    try:
        for category in CATEGORIES:
            row = Row(category)
            rows.append(row)
            for kind in KINDS:
                for _ in range(tries):
                    count += 1
                    case = work / f"{count:04d}"
                    case.mkdir()
                    made = None
                    for _draw in range(5):
                        made = mutant(rng, category, kind, inputs[kind], case / KINDS[kind][0])
                        if made is not None:
                            break
                    if made is None:
                        continue
                    file, extra, what = made
                    row.tries += 1
                    label = f"{category} {kind} #{count} ({what})"
                    for name, run_one in ((PROGRAMS[KINDS[kind][2]], lambda: run_stage(kind, file, case / "out", extra)),
                                          ("fp-info", lambda: _info(file))):
                        signal.setitimer(signal.ITIMER_REAL, timeout)
                        try:
                            run = run_one()
                        except Hang:
                            row.exits[f"{name} hang"] += 1
                            row.failures.append(f"{label}: {name} hangs (> {timeout} s)")
                            continue
                        finally:
                            signal.setitimer(signal.ITIMER_REAL, 0)
                        if name == "fp-info":
                            row.info[run.exit_code] += 1
                            problem = _problem(run, "info", None, honest)
                        else:
                            row.exits[run.exit_code] += 1
                            problem = _problem(run, kind, case / "out", honest)
                            if run.exit_code == 0:
                                row.accepted.append(label)
                        if problem:
                            row.failures.append(f"{label}: {problem}")
    finally:
        signal.signal(signal.SIGALRM, previous)
    return rows


def _info(file: Path) -> Run:
    """fp-info on a mutant: it summarises any artefact (exit 0) or refuses it (exit 4)."""
    r = invoke(fp_info, file)
    exception = None if isinstance(r.exception, SystemExit) or r.exception is None else r.exception
    return Run(r.exit_code, [line for line in r.output.splitlines() if line.strip()], exception, False)


def _problem(run, kind: str, out: Path | None, honest: dict) -> str | None:
    """Why a run is a failure (None if it is not); `kind` "info" for fp-info."""
    if run.exception is not None:
        return f"uncaught {type(run.exception).__name__}: {run.exception}"
    if run.exit_code not in (0, 2, 3, 4, 5):
        return f"exit {run.exit_code}: {' | '.join(run.lines)[:300]}"
    if any("Traceback" in line for line in run.lines):
        return "traceback"
    if kind == "info":
        return None if run.exit_code == 0 or len(run.lines) == 1 else f"{len(run.lines)} lines: {run.lines[:3]}"
    if run.exit_code == 0:
        return _readable(kind, out, honest)
    if len(run.lines) != 1:
        return f"{len(run.lines)} lines: {' | '.join(run.lines)[:300]}"
    if run.wrote:
        return f"partial output: {sorted(p.name for p in out.iterdir())}"
    return None


def table(rows: list[Row]) -> str:
    """The rows as a text table: category, tries, count per exit code of the stage, of fp-info, failures."""
    total = Row("total", sum(r.tries for r in rows), sum((r.exits for r in rows), Counter()),
                sum((r.info for r in rows), Counter()), [], [f for r in rows for f in r.failures])
    codes = sorted(total.exits, key=str)
    info = sorted(total.info, key=str)
    head = (f"{'category':<16}{'tries':>6}" + "".join(f"{'exit ' + str(c):>9}" for c in codes)
            + "".join(f"{'info ' + str(c):>9}" for c in info) + f"{'failures':>10}")
    lines = [head, "-" * len(head)]
    for r in rows + [total]:
        lines.append(f"{r.category:<16}{r.tries:>6}" + "".join(f"{r.exits.get(c, 0):>9}" for c in codes)
                     + "".join(f"{r.info.get(c, 0):>9}" for c in info) + f"{len(r.failures):>10}")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--tries", type=int, default=8, help="mutants per category and artefact kind")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per stage run")
    parser.add_argument("--accepted", action="store_true", help="also list the mutants a stage accepted (exit 0)")
    args = parser.parse_args()
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as d:
        inputs = make_inputs(Path(d) / "real")
        rows = fuzz(inputs, Path(d), args.seed, args.tries, args.timeout)
    print(table(rows))
    failures = [f for r in rows for f in r.failures]
    for f in failures:
        print("FAIL", f)
    if args.accepted:
        for r in rows:
            for label in r.accepted:
                print("accepted", label)
    print(f"seed {args.seed}, {sum(r.tries for r in rows)} tries, {len(failures)} failures, "
          f"{time.perf_counter() - t0:.0f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
