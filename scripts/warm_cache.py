"""Compile fpcell's numba kernels into their on-disk cache, so that a user's first run is as fast
as the second (``make install`` runs this).

    .venv/bin/python scripts/warm_cache.py [--out DIR]

It runs the stages that call numba kernels as a user does (the fp-* commands) on small jobs of
every reference cell — planar 2R with a turntable, OPW robots with a 1-axis and a 2-axis
positioner, each planning algorithm, exact and lazy collision checking, the dense check of
fp-smooth — so every kernel is compiled for the argument types the stages pass it. Numba keeps the cache beside the compiled modules
(``fpcell/*/__pycache__``, i.e. inside the checkout or the venv), or in ``NUMBA_CACHE_DIR``
if that is set.
"""

import argparse
import contextlib
import io
import subprocess
import sys
import tempfile
import time
from importlib import import_module
from pathlib import Path

BIN = Path(sys.executable).parent


def jobs(out: Path) -> list[tuple[str, list[str]]]:
    """(label, command line) of each run, in order, writing under `out`."""
    runs = []
    for cell, ply, graph_set, smooth in (
        ("planar-2r", None, [], False),
        ("kr210-liner", "{name: helix+45, method: helix, angle_deg: 45.0}",
         ["--set", "graph.courses=[helix+45/000]", "--set", "graph.positioner=[{step_deg: 5.0}]"], True),
        ("irb6700-mold", "{name: ply_0, method: plane, angle_deg: 0}", ["--set", "graph.courses=[ply_0/007]"], False),
    ):
        d = out / cell
        d.mkdir(parents=True, exist_ok=True)
        path, graph, plan, traj = (str(d / f) for f in ("path.npz", "graph.npz", "plan.mcap", "traj.mcap"))
        plies = ["--set", f"path.plies=[{ply}]", "--set", "path.point_spacing_mm=20"] if ply else []
        lazy = ["--set", "graph.collision=lazy"] if graph_set else []
        runs += [
            (f"{cell} fp-path", ["fp-path", "--cell", cell, "-o", path, *plies]),
            (f"{cell} fp-graph", ["fp-graph", path, "--cell", cell, "-o", graph, *graph_set, *lazy]),
            (f"{cell} fp-plan", ["fp-plan", graph, "-o", plan]),
        ]
        if smooth:
            runs.append((f"{cell} fp-smooth", ["fp-smooth", plan, "-o", traj]))
    d = out / "planar-2r"
    for algorithm in ("velocity", "exact"):  # exact: the sparse kernel on this graph, 29 % admissible
        runs.append((f"planar-2r fp-plan {algorithm}", ["fp-plan", str(d / "graph.npz"), "-o", str(d / f"{algorithm}.mcap"),
                                                       "--set", f"plan.algorithm={algorithm}"]))
    lazy = str(d / "lazy.npz")  # no collision status: most nodes admissible, the dense exact kernel
    runs += [("planar-2r fp-graph lazy", ["fp-graph", str(d / "path.npz"), "--cell", "planar-2r", "-o", lazy,
                                          "--set", "graph.collision=lazy"]),
             ("planar-2r fp-plan exact lazy", ["fp-plan", lazy, "-o", str(d / "exact-lazy.mcap"),
                                               "--set", "plan.algorithm=exact"])]
    return runs


def run_all(out: Path, env: dict | None = None) -> dict[str, float]:
    """Run every job as a command of its own, as a user does; label -> wall time in s.
    CalledProcessError if one fails."""
    times = {}
    for label, argv in jobs(out):
        t0 = time.perf_counter()
        subprocess.run([str(BIN / argv[0]), *argv[1:]], check=True, stdout=subprocess.DEVNULL, env=env)
        times[label] = time.perf_counter() - t0
    return times


def run_in_process(out: Path) -> None:
    """Run every job in this process (the imports are paid once). SystemExit if one fails."""
    for _, argv in jobs(out):
        command = import_module(f"fpcell.cli.{argv[0].removeprefix('fp-')}").main
        with contextlib.redirect_stdout(io.StringIO()):
            command.main(argv[1:], prog_name=argv[0], standalone_mode=False)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", help="keep the runs' outputs here (default: a temporary folder)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_in_process(Path(a.out or tmp))
    print(f"warm_cache: numba kernels compiled and cached in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
