"""Training throughput: the real training loop against bare forward+backward, one process.

Bare: one fixed batch already on the device, ``model(x_t, t, c)`` + MSE + backward +
clip + AdamW step, nothing else. Loop: ``ikgeo.diffusion.train.train`` on the robot's
real training set (stratified sampling by indexing in-memory tensors, noise, condition
dropout, EMA, logging), timed by the loop's own step clock. Both at the same preset's
model and batch size, same thread count.

    python benchmarks/bench_train.py [--robot ur5] [--preset cpu] [--steps 200] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import torch

import ikgeo
from ikgeo.diffusion.schedule import Schedule
from ikgeo.diffusion.train import train
from ikgeo.paths import write_json


def bare_steps_per_s(robot: str, preset, steps: int) -> float:
    model = ikgeo.build_denoiser(robot, preset)
    opt = torch.optim.AdamW(model.parameters(), lr=1e-4)
    s = Schedule()
    n = 2 * ikgeo.load_robot(robot).n
    B = ikgeo.get_preset(preset).train.batch
    x0, c = torch.randn(B, n), torch.randn(B, 15)
    t, noise = torch.randint(100, (B,)), torch.randn(B, n)
    xt = s.q_sample(x0, t, noise)

    def step():
        loss = torch.nn.functional.mse_loss(model(xt, t, c), noise)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()

    for _ in range(5):
        step()
    t0 = time.perf_counter()
    for _ in range(steps):
        step()
    return steps / (time.perf_counter() - t0)


def loop_steps_per_s(robot: str, preset, steps: int) -> float:
    with tempfile.TemporaryDirectory() as d:
        run = train(robot, preset, steps=steps, out_dir=Path(d), progress=False, device="cpu")
        meta = json.loads((run / "meta.json").read_text())
    return steps / meta["wall_seconds"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", default="ur5", choices=["ur5", "panda"])
    ap.add_argument("--preset", default="cpu", choices=["smoke", "cpu", "paper"])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", type=Path, default=None, help="also write the figures to this JSON file")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    bare = bare_steps_per_s(args.robot, args.preset, args.steps)
    loop = loop_steps_per_s(args.robot, args.preset, args.steps)
    params = sum(p.numel() for p in ikgeo.build_denoiser(args.robot, args.preset).parameters())
    out = {
        "robot": args.robot,
        "preset": args.preset,
        "parameters": params,
        "threads": args.threads,
        "bare_steps_per_s": bare,
        "loop_steps_per_s": loop,
        "loop_over_bare": loop / bare,
    }
    print(
        f"{args.robot} {args.preset} ({params / 1e6:.2f}M params, {args.threads} threads): bare "
        f"{bare:.2f} steps/s, training loop {loop:.2f} steps/s = {100 * loop / bare:.0f} % of bare"
    )
    if args.json:
        write_json(args.json, out, indent=2)


if __name__ == "__main__":
    main()
