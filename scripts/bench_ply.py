"""A whole ply from path to program on the kr210-liner cell: 20 courses of helix+45 (about
10,000 task points), wall time of each stage as a user runs it (the fp-* commands).

    .venv/bin/python scripts/bench_ply.py [--courses 20] [--jobs 2] [--directions forward|both] [--out build/bench-ply]

The graph is built with lazy collision checking (fp-plan checks the chosen path, its segment
midpoints and the transits); graph, plan and smooth use --jobs worker processes. With
``--directions both`` the graph holds every course both ways and fp-plan chooses directions.
"""

import argparse
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

BIN = Path(sys.executable).parent


def run(label: str, *args: str) -> float:
    t0 = time.perf_counter()
    subprocess.run([str(BIN / args[0]), *args[1:]], check=True, stdout=subprocess.DEVNULL)
    dt = time.perf_counter() - t0
    print(f"  {label:<10} {dt:7.2f} s")
    return dt


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--courses", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--directions", choices=("forward", "both"), default="forward")
    ap.add_argument("--out", default="build/bench-ply")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    ids = ", ".join(f"helix+45/{k:03d}" for k in range(a.courses))
    print(f"kr210-liner, {a.courses} courses of helix+45, --jobs {a.jobs}, directions {a.directions}:")
    total = run("fp-path", "fp-path", "--cell", "kr210-liner", "-o", str(out / "path.npz"),
                "--set", "path.plies=[{name: helix+45, method: helix, angle_deg: 45.0}]")
    total += run("fp-graph", "fp-graph", str(out / "path.npz"), "--cell", "kr210-liner", "-o", str(out / "graph.npz"),
                 "--set", f"graph.courses=[{ids}]", "--set", "graph.collision=lazy",
                 "--set", f"graph.directions={a.directions}", "--jobs", str(a.jobs))
    total += run("fp-plan", "fp-plan", str(out / "graph.npz"), "-o", str(out / "plan.mcap"), "--jobs", str(a.jobs))
    total += run("fp-smooth", "fp-smooth", str(out / "plan.mcap"), "-o", str(out / "traj.mcap"), "--jobs", str(a.jobs))
    shutil.rmtree(out / "krl", ignore_errors=True)  # fp-post from scratch (and no folder of an older run to refuse)
    total += run("fp-post", "fp-post", str(out / "traj.mcap"), "--dialect", "krl", "-o", str(out / "krl"))
    info = subprocess.run([str(BIN / "fp-info"), str(out / "traj.mcap"), "--json"], check=True,
                          capture_output=True, text=True).stdout
    s = json.loads(info)["summary"]
    plan = json.loads(subprocess.run([str(BIN / "fp-info"), str(out / "plan.mcap"), "--json"], check=True,
                                     capture_output=True, text=True).stdout)["summary"]["sequence"]
    points = sum(c["knots"] - c.get("added_knots", 0) for c in s["courses"])
    print(f"  total      {total:7.2f} s for {len(s['courses'])} courses, {points} task points, "
          f"{len(s['transits'])} transits; cycle time {s['total_time_s']:.1f} s "
          f"(courses {s['course_time_s']:.1f} s, transits {s['transit_time_s']:.1f} s)")
    print(f"  sequence ({plan['mode']}, {plan['method']}): {sum(plan['reversed'])} courses reversed, estimated "
          f"non-productive {plan['estimate_s']:.2f} s vs {plan['given_order_estimate_s']:.2f} s in the path's "
          f"order and directions (saved {plan['saved_s']:.2f} s)")


if __name__ == "__main__":
    main()
