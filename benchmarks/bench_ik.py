"""IK throughput: in-limit solutions per second on one core, against the bare solver.

For each robot, 10,000 reachable poses (FK of random in-limit configurations) are solved
in one process on one thread, best of ``--repeat`` runs:

* ikgeo — ``robot.ik_batch``: every in-limit solution (Panda: over the 50-value q7 sweep);
* bare — ``robot.solver._candidates``: the underlying solver's raw branches as arrays,
  before wrapping, limit filtering and sorting (UR5: EAIK's batched call and the copy of
  its results into arrays; Panda: the vectorised closed form of ``ikgeo.ik_panda`` over
  every (pose, q7) pair);
* EAIK call only — the batched C++ call alone (UR5: one per pose; Panda: the chain with
  q7 locked at each of the 50 values), the external reference.

    python benchmarks/bench_ik.py [--poses 10000] [--repeat 3] [--json benchmarks/results/ik.json]
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

import ikgeo
from ikgeo.paths import write_json


def bench(robot, poses: int, repeat: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(poses, rng)
    p, R = robot.fk(q)
    T = np.zeros((poses, 4, 4))
    T[:, :3, :3], T[:, :3, 3], T[:, 3, 3] = R, p, 1.0
    Tl = list(T)
    solver = robot.solver
    if solver.q7_grid is None:
        eaik = [solver._eaik]
    else:
        from ikgeo.ik import eaik_solver

        eaik = [eaik_solver(robot, (robot.spec.redundant_joint, float(v))) for v in solver.q7_grid]

    def best(fn):
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            out = fn()
            times.append(time.perf_counter() - t0)
        return min(times), out

    t_eaik, _ = best(lambda: [s.calculate_IK_batched(Tl, 1) for s in eaik])
    t_bare, _ = best(lambda: solver._candidates(p, R, None, 1))
    t_full, (Q, _) = best(lambda: robot.ik_batch(p, R, threads=1))
    calls = poses * len(eaik)
    return {
        "poses": poses,
        "solver_calls": calls,
        "in_limit_solutions": int(len(Q)),
        "solutions_per_pose": len(Q) / poses,
        "ikgeo_solutions_per_s_per_core": len(Q) / t_full,
        "bare_seconds": t_bare,
        "ikgeo_seconds": t_full,
        "slowdown_vs_bare": t_full / t_bare,
        "eaik_call_only_calls_per_s_per_core": calls / t_eaik,
        "eaik_call_only_seconds": t_eaik,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--poses", type=int, default=10_000, help="reachable poses per robot (default 10000)")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions, best taken (default 3)")
    ap.add_argument("--json", type=Path, default=None, help="also write the figures to this JSON file")
    args = ap.parse_args()
    out = {
        "machine": f"{platform.processor() or platform.machine()}, {platform.python_implementation()} "
        f"{platform.python_version()}",
        "robots": {},
    }
    for name in ikgeo.ROBOTS:
        r = bench(ikgeo.load_robot(name), args.poses, args.repeat)
        out["robots"][name] = r
        print(
            f"{name:6s} {r['ikgeo_solutions_per_s_per_core']:>10,.0f} in-limit solutions/s/core "
            f"({r['solutions_per_pose']:.2f} per pose); ikgeo / bare time = {r['slowdown_vs_bare']:.2f}; "
            f"EAIK call alone {r['eaik_call_only_seconds']:.3f} s vs ikgeo {r['ikgeo_seconds']:.3f} s"
        )
    if args.json:
        write_json(args.json, out, indent=2)


if __name__ == "__main__":
    main()
