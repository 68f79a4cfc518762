"""fp-graph speed and size on the kr210-liner reference course: ~1,000 task points (one helix
circuit), 1° positioner step over one turn, all 8 IK branches, exact collision checks.

    .venv/bin/python scripts/bench_graph.py [--jobs 2]

Budget (issue 4): ≤ 20 s on this machine (2 cores), ≤ 2 GB peak memory, file ≤ 100 MB.
Prints nodes/s per phase (IK, limits, singularity, collision) and the lazy-mode time.
"""

import argparse
import resource
import tempfile
import time
from pathlib import Path

from fpcell.cam.pipeline import build_path
from fpcell.cell.collision import CollisionWorld
from fpcell.cell.model import load_cell
from fpcell.config import load_stage_config
from fpcell.graph.artefact import write_graph
from fpcell.graph.build import new_timings
from fpcell.graph.pipeline import build_graph
from fpcell.graph.status import STATUS_NAMES


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--jobs", type=int, default=1)
    args = ap.parse_args()
    cell = load_cell("kr210-liner")
    section = load_stage_config("path", cell_process_file=cell.process_file, overrides=[
        "path.point_spacing_mm=5.3", "path.plies=[{name: h, method: helix, angle_deg: 45, circuits: 1}]"])
    path, _ = build_path(cell.part.mesh_file, cell.part.scale, section, "bench", cell.digest)
    t0 = time.perf_counter()
    world = CollisionWorld(cell)
    t_world = time.perf_counter() - t0
    for mode in ("lazy", "exact"):
        gsec = load_stage_config("graph", cell_process_file=cell.process_file, overrides=[
            f"graph.collision={mode}", "graph.positioner=[{step_deg: 1}]"])
        timings = new_timings()
        t0 = time.perf_counter()
        art, infeasible, _ = build_graph(path, "sha256:" + "0" * 64, cell, gsec, "bench",
                                         world=world if mode == "exact" else None, timings=timings,
                                         jobs=args.jobs)
        dt = time.perf_counter() - t0
        c = art.courses[0]
        nodes = c.status.size
        with tempfile.TemporaryDirectory() as d:
            write_graph(Path(d) / "g.npz", art)
            size = (Path(d) / "g.npz").stat().st_size
        counts = dict(zip(STATUS_NAMES, c.counts.sum(axis=0).tolist()))
        print(f"{mode}: {len(c.path_index)} points × {len(art.grid)} samples × {c.status.shape[2]} branches = "
              f"{nodes:,} nodes in {dt:.2f} s ({nodes / dt:,.0f} nodes/s); file {size / 1e6:.1f} MB; {counts}")
        for phase, seconds in timings.items():
            print(f"    {phase:<12} {seconds:6.2f} s  ({nodes / max(seconds, 1e-9):,.0f} nodes/s)")
    print(f"collision world build: {t_world:.2f} s; peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6:.2f} GB")


if __name__ == "__main__":
    main()
