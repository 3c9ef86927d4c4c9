"""IK throughput: in-limit solutions per second on one core, against the bare EAIK calls.

For each robot, 10,000 reachable poses (FK of random in-limit configurations) are solved
twice in the same process on one thread: once with the bare EAIK batched call(s) that
ikgeo makes (UR5: one call per pose; Panda: one call per pose and q7 grid value), and
once through ``robot.ik_batch`` (the same calls plus extraction, least-squares drop,
wrapping and joint-limit filtering). Reported: in-limit solutions/s/core, bare calls/s,
and the slowdown ratio ikgeo/bare. Best of ``--repeat`` runs.

    python benchmarks/bench_ik.py [--poses 10000] [--repeat 3] [--json benchmarks/results/ik.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

import ikgeo


def bench(robot, poses: int, repeat: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(poses, rng)
    p, R = robot.fk(q)
    T = np.zeros((poses, 4, 4))
    T[:, :3, :3], T[:, :3, 3], T[:, 3, 3] = R, p, 1.0
    Tl = list(T)
    solver = robot.solver
    bare_solvers = [solver._base] if solver.q7_grid is None else [solver._locked(float(v)) for v in solver.q7_grid]

    def run_bare():
        for s in bare_solvers:
            s.calculate_IK_batched(Tl, 1)

    bare, full = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run_bare()
        bare.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        Q, _ = robot.ik_batch(p, R, threads=1)
        full.append(time.perf_counter() - t0)
    calls = poses * len(bare_solvers)
    return {
        "poses": poses,
        "solver_calls": calls,
        "in_limit_solutions": int(len(Q)),
        "solutions_per_pose": len(Q) / poses,
        "ikgeo_solutions_per_s_per_core": len(Q) / min(full),
        "bare_calls_per_s_per_core": calls / min(bare),
        "slowdown_vs_bare": min(full) / min(bare),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--poses", type=int, default=10_000, help="reachable poses per robot (default 10000)")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions, best taken (default 3)")
    ap.add_argument("--json", type=Path, default=None, help="also write the figures to this JSON file")
    args = ap.parse_args()
    out = {"machine": f"{platform.processor() or platform.machine()}, {platform.python_implementation()} "
                      f"{platform.python_version()}", "robots": {}}
    for name in ikgeo.ROBOTS:
        r = bench(ikgeo.load_robot(name), args.poses, args.repeat)
        out["robots"][name] = r
        print(f"{name:6s} {r['ikgeo_solutions_per_s_per_core']:>10,.0f} in-limit solutions/s/core "
              f"({r['solutions_per_pose']:.2f} per pose); bare EAIK {r['bare_calls_per_s_per_core']:>10,.0f} calls/s; "
              f"ikgeo / bare time = {r['slowdown_vs_bare']:.2f}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
