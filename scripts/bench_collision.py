"""Benchmark of the collision checker on task-like nodes of a reference cell, one core.

Task points are random points on the part mesh with the TCP on the surface, Z into the part and
X at a random angle in the tangent plane (roller touching); every point is combined with evenly
spaced positioner samples and all IK branches, and the in-limit solutions are the nodes. Prints
nodes/s of ``check`` (filters + fcl) and ``check_exact`` (fcl on every pair), the share of nodes
the filters decide without fcl, and the verdicts of both (which must agree).

    .venv/bin/python scripts/bench_collision.py [--cell kr210-liner] [--points 1000] [--samples 36]
"""

import argparse
import os
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402  (thread limits must be set before numpy loads)
import trimesh  # noqa: E402

from fpcell.cam.mesh import load_part_mesh  # noqa: E402
from fpcell.cell.collision import CollisionWorld  # noqa: E402
from fpcell.cell.model import load_cell  # noqa: E402
from fpcell.core import se3  # noqa: E402


def task_flange_poses(cell, n: int, rng: np.random.Generator) -> np.ndarray:
    """n flange poses T_part_flange (n, 4, 4): TCP on random surface points, Z into the part."""
    mesh = load_part_mesh(cell.part.mesh_file, cell.part.scale).mesh
    points, faces = trimesh.sample.sample_surface(mesh, n, seed=rng)
    z = mesh.face_normals[faces]  # outward: the task frame's Z
    helper = np.where(np.abs(z[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    u = np.cross(z, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    angle = rng.uniform(-np.pi, np.pi, n)[:, None]
    x = np.cos(angle) * u + np.sin(angle) * np.cross(z, u)
    T_part_task = se3.make_T(np.stack([x, np.cross(z, x), z], axis=2), points)
    T_task_tcp = se3.make_T(se3.rot_x(np.pi), np.zeros(3))
    return T_part_task @ T_task_tcp @ se3.inv(cell.tool.T_flange_tcp)


def task_nodes(cell, T_part_flange: np.ndarray, samples: int):
    """In-limit IK solutions (q_R (N, J), q_P (N, nP)) of every flange pose at ``samples``
    positioner values per axis (endless axes over one turn)."""
    lim_P = cell.positioner.limits
    lo = np.where(np.isfinite(lim_P.lower), lim_P.lower, -np.pi)
    hi = np.where(np.isfinite(lim_P.upper), lim_P.upper, np.pi)
    grid = np.meshgrid(*[np.linspace(a, b, samples, endpoint=False) for a, b in zip(lo, hi)], indexing="ij")
    q_P = np.stack([g.ravel() for g in grid], axis=1)
    T_world_part = cell.T_world_positioner @ cell.positioner.chain.fk(q_P) @ cell.part.T_pflange_part
    T = se3.inv(cell.T_world_robot) @ T_world_part[None] @ T_part_flange[:, None]
    sols = cell.robot.ik(T.reshape(-1, 4, 4))  # (points·samples, B, J)
    lim = cell.robot.limits
    ok = np.all((sols >= lim.lower) & (sols <= lim.upper), axis=2)  # NaN rows fail
    k = np.nonzero(ok)
    return sols[k], np.tile(q_P, (len(T_part_flange), 1))[k[0]]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cell", default="kr210-liner")
    ap.add_argument("--points", type=int, default=1000, help="task points")
    ap.add_argument("--samples", type=int, default=36, help="positioner samples per axis")
    ap.add_argument("--exact", type=int, default=20_000, help="nodes for the check_exact comparison")
    args = ap.parse_args()
    cell = load_cell(args.cell)
    t0 = time.perf_counter()
    world = CollisionWorld(cell)
    build = time.perf_counter() - t0
    rng = np.random.default_rng(0)
    T_part_flange = task_flange_poses(cell, args.points, rng)
    q_R, q_P = task_nodes(cell, T_part_flange, args.samples)
    n = len(q_R)
    print(f"{args.cell}: world built in {build:.2f} s, {len(world.pair_names)} pairs; {args.points} task points x "
          f"{args.samples ** cell.positioner.chain.n_joints} positioner samples -> {n} in-limit IK nodes")

    t0 = time.perf_counter()
    res = world.check(q_R, q_P)
    t_check = time.perf_counter() - t0
    t0 = time.perf_counter()
    head = world.check_head_vs_part(T_part_flange)
    t_head = time.perf_counter() - t0
    print(f"check:              {n / t_check:10.0f} nodes/s   ({n} nodes in {t_check:.2f} s; collide "
          f"{res.collides.mean():.1%}; decided without fcl {np.mean(res.fcl_tests == 0):.1%}; "
          f"fcl tests/node {res.fcl_tests.mean():.2f})")
    print(f"check_head_vs_part: {len(head) / t_head:10.0f} poses/s   (collide {head.mean():.1%})")

    m = min(n, args.exact)
    pick = rng.choice(n, m, replace=False)
    t0 = time.perf_counter()
    ref = world.check_exact(q_R[pick], q_P[pick])
    t_exact = time.perf_counter() - t0
    full = world.check(q_R[pick], q_P[pick], include_head_part=True, include_positioner=True)
    same = bool(np.array_equal(full.pair, ref.pair))
    print(f"check_exact:        {m / t_exact:10.0f} nodes/s   ({m} nodes; verdicts and pairs equal to "
          f"check(include_head_part=True, include_positioner=True): {same})")
    names, counts = np.unique(res.pair[res.collides], return_counts=True)
    for p, c in sorted(zip(names, counts), key=lambda pc: -pc[1])[:5]:
        print(f"  {c / n:6.1%}  {world.pair_names[p]}")


if __name__ == "__main__":
    main()
