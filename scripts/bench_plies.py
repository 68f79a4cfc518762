"""Whole plies from path to a verified program, one ply per run (issue 16's target): by default
the irb6700-mold plane plies at 0, 15, …, 90°, each through fp-path, fp-graph (lazy collision),
fp-plan, fp-smooth and fp-post (RAPID, with its safety gate), as a user runs them; with
``--configured``, each ply of the cell's process.yaml instead.

    .venv/bin/python scripts/bench_plies.py [--cell irb6700-mold] [--angles 0,15,30,45,60,75,90]
        [--method plane] [--configured] [--dialect rapid] [--jobs 2] [--out build/bench-plies] [--json FILE]

Per ply: the exit code and last message of a stage that fails, else the cycle time of the
program (the trajectory's total time), the number of courses and transits, and the wall time of
each stage (time to plan = fp-graph + fp-plan). One line per ply, then a table.
"""

import argparse
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import yaml

BIN = Path(sys.executable).parent


def stage(*args: str) -> tuple[int, float, str]:
    """Run one fp-* command: exit code, wall time (s), last line of its error output."""
    t0 = time.perf_counter()
    r = subprocess.run([str(BIN / args[0]), *args[1:]], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    return r.returncode, time.perf_counter() - t0, lines[-1] if lines else ""


def ply(cell: str, name: str, spec: str, dialect: str, jobs: int, out: Path) -> dict:
    """One ply, ``spec`` its path.plies item in YAML flow style."""
    out.mkdir(parents=True, exist_ok=True)
    shutil.rmtree(out / "program", ignore_errors=True)
    p, g, pl, tr = (str(out / f) for f in ("path.npz", "graph.npz", "plan.mcap", "traj.mcap"))
    j = ("--jobs", str(jobs))
    stages = {
        "fp-path": ("fp-path", "--cell", cell, "-o", p,
                    "--set", f"path.plies=[{spec}]"),
        "fp-graph": ("fp-graph", p, "--cell", cell, "-o", g, "--set", "graph.collision=lazy", *j),
        "fp-plan": ("fp-plan", g, "-o", pl, *j),
        "fp-smooth": ("fp-smooth", pl, "-o", tr, *j),
        "fp-post": ("fp-post", tr, "--dialect", dialect, "-o", str(out / "program")),
    }
    row = {"ply": name, "spec": spec, "times_s": {}}
    for label, args in stages.items():
        code, dt, last = stage(*args)
        row["times_s"][label] = round(dt, 1)
        if code:
            row.update(failed=label, exit=code, message=last)
            return row
    info = subprocess.run([str(BIN / "fp-info"), tr, "--json"], check=True, capture_output=True, text=True).stdout
    s = json.loads(info)["summary"]
    row.update(cycle_s=round(s["total_time_s"], 1), courses=len(s["courses"]), transits=len(s["transits"]))
    return row


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cell", default="irb6700-mold")
    ap.add_argument("--angles", default="0,15,30,45,60,75,90")
    ap.add_argument("--method", default="plane")
    ap.add_argument("--configured", action="store_true", help="the plies of the cell's process.yaml")
    ap.add_argument("--dialect", default="rapid", choices=("rapid", "krl"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="build/bench-plies")
    ap.add_argument("--json")
    a = ap.parse_args()
    if a.configured:
        from fpcell.cell.model import load_cell
        from fpcell.config import stage_section
        plies = stage_section("path", None, load_cell(a.cell))[0]["plies"]
        specs = [(p["name"], yaml.safe_dump(p, default_flow_style=True, width=1000).strip()) for p in plies]
    else:
        specs = [(f"p{angle:g}", f"{{name: p{angle:g}, method: {a.method}, angle_deg: {angle:g}}}")
                 for angle in (float(x) for x in a.angles.split(","))]
    rows = []
    for name, spec in specs:
        row = ply(a.cell, name, spec, a.dialect, a.jobs, Path(a.out) / name.replace("/", "_"))
        rows.append(row)
        t = row["times_s"]
        plan = t.get("fp-graph", 0) + t.get("fp-plan", 0)
        if "failed" in row:
            print(f"{name}: {row['failed']} exit {row['exit']}: {row['message']}", flush=True)
        else:
            print(f"{name}: {row['courses']} courses, {row['transits']} transits, cycle {row['cycle_s']} s, "
                  f"time to plan {plan:.0f} s, stages {t}", flush=True)
    ok = sum("failed" not in r for r in rows)
    kind = "configured" if a.configured else a.method
    print(f"\n{a.cell}, {kind} plies: {ok} of {len(rows)} reach a verified {a.dialect} program")
    print("| ply | result | cycle s | courses | time to plan s | path | graph | plan | smooth | post |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        t = r["times_s"]
        res = f"{r['failed']} exit {r['exit']}" if "failed" in r else "program"
        print(f"| {r['ply']} | {res} | {r.get('cycle_s', '—')} | {r.get('courses', '—')} | "
              f"{t.get('fp-graph', 0) + t.get('fp-plan', 0):.0f} | "
              + " | ".join(str(t.get(s, "—")) for s in ("fp-path", "fp-graph", "fp-plan", "fp-smooth", "fp-post")) + " |")
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
