"""fp-path speed: a ply of about 10,000 task points on a part of about 100,000 triangles.

    .venv/bin/python scripts/bench_path.py

The part is the irb6700-mold block subdivided to ~86k (×16) triangles, then ~350k (×64) for
scale; the ply is a plane ply (and an offset ply) whose spacing gives ~10,000 task points.
Budget (issue 3): ≤ 5 s for the whole stage on this machine.
"""

import tempfile
import time
from pathlib import Path

import trimesh

from fpcell.cam.pipeline import build_path
from fpcell.cell.model import CELLS_DIR
from fpcell.config import load_stage_config


def main() -> None:
    base = trimesh.load(CELLS_DIR / "irb6700-mold" / "mold.stl", force="mesh")
    with tempfile.TemporaryDirectory() as d:
        for rounds in (2, 3):
            mesh = base
            for _ in range(rounds):
                mesh = mesh.subdivide()
            part = Path(d) / f"mold_{rounds}.stl"
            mesh.export(part)
            for method in ("plane", "offset"):
                section = load_stage_config("path", overrides=[
                    "path.region.max_angle_deg=60", "path.point_spacing_mm=1.85",
                    f"path.plies=[{{name: bench, method: {method}, angle_deg: 30}}]"])
                t0 = time.perf_counter()
                art, _ = build_path(part, 1.0, section, "bench")
                dt = time.perf_counter() - t0
                print(f"{method:<7} {len(mesh.faces):>7} triangles: {art.n_courses:>3} courses, "
                      f"{len(art.frames):>6} task points in {dt:5.2f} s "
                      f"({len(art.frames) / dt:,.0f} points/s)")


if __name__ == "__main__":
    main()
