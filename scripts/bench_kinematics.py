"""Benchmark of the batched kinematics on one core: OPW IK (all 8 branches; numba kernel after
warm-up and the numpy reference) and chain FK. Prints the best of several repeats.

    .venv/bin/python scripts/bench_kinematics.py [--n 100000] [--repeats 5]
"""

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402  (thread limits must be set before numpy loads)

from fpcell.cell.urdf import UrdfJoint  # noqa: E402
from fpcell.core import se3  # noqa: E402
from fpcell.kinematics import opw  # noqa: E402
from fpcell.kinematics.chain import Chain  # noqa: E402

KR210 = opw.OPWParams(0.330, -0.115, 0.0, 0.645, 1.150, 1.220, 0.215,
                      np.deg2rad([0, -90, 0, 0, 0, 0]), (-1, 1, 1, -1, 1, -1))
JOINTS = [((0, 0, 0.645), (0, 0, -1)), ((0.33, 0, 0), (0, 1, 0)), ((1.15, 0, 0), (0, 1, 0)),
          ((0, 0, 0.115), (-1, 0, 0)), ((1.22, 0, 0), (0, 1, 0)), ((0, 0, 0), (-1, 0, 0))]  # §4g KUKA template


def best_rate(fn, n: int, repeats: int) -> float:
    """Items per second of the fastest of ``repeats`` calls of fn (which handles n items)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return n / min(times)


def kr210_chain() -> Chain:
    """The KR 210 R2700-2 chain base_link → tool0 (flange folded in as a fixed joint)."""
    links = ["base_link"] + [f"link_{i}" for i in range(1, 7)] + ["tool0"]
    joints = [UrdfJoint(f"joint_a{i + 1}", "revolute", links[i], links[i + 1], se3.from_xyz_rpy(xyz, (0, 0, 0)),
                        np.array(axis, dtype=float), -3.0, 3.0, 2.0) for i, (xyz, axis) in enumerate(JOINTS)]
    joints.append(UrdfJoint("tool0", "fixed", "link_6", "tool0", se3.from_xyz_rpy((0.215, 0, 0), (0, np.pi / 2, 0)),
                            np.array([1.0, 0, 0]), None, None, None))
    return Chain.from_urdf_joints(joints)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000, help="batch size (poses / configurations)")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (args.n, 6))
    T = opw.fk(KR210, q)
    opw.ik(KR210, T[:8])  # compile or load the cached kernel
    chain = kr210_chain()
    err = np.abs(chain.fk(q[:1000]) - T[:1000]).max()

    rows = [
        ("OPW IK, 8 branches, numba (1 core)", "poses/s", best_rate(lambda: opw.ik(KR210, T), args.n, args.repeats)),
        ("OPW IK, 8 branches, numpy reference", "poses/s",
         best_rate(lambda: opw.ik_numpy(KR210, T), args.n, max(1, args.repeats // 2))),
        ("OPW FK, numpy", "configs/s", best_rate(lambda: opw.fk(KR210, q), args.n, args.repeats)),
        ("Chain FK (6R URDF), numpy", "configs/s", best_rate(lambda: chain.fk(q), args.n, args.repeats)),
        ("Chain link frames (7 frames)", "configs/s", best_rate(lambda: chain.link_frames(q), args.n, args.repeats)),
        ("Chain Jacobian (6x6)", "configs/s", best_rate(lambda: chain.jacobian(q), args.n, args.repeats)),
    ]
    print(f"KUKA KR 210 R2700-2, batch {args.n}, best of {args.repeats} (chain vs OPW FK max error {err:.1e})")
    for name, unit, rate in rows:
        print(f"  {name:<38} {rate:>14,.0f} {unit}")


if __name__ == "__main__":
    main()
