"""Where a denoiser forward pass spends its time, and what two candidate speed-ups would save: one process.

The intrinsic-dimension and interpolation pages are bound by network evaluations (DDIM chains and
Score-SVD's perturbations), so their run time is the forward pass's. This benchmark times, on one
batch of the size the DDIM sampler uses (``--batch``, default 4096) and the committed checkpoint
of ``--robot``:

* ``forward``: ``denoiser(x, t, c)`` as the studies call it (the baseline);
* ``blocks_only``: :meth:`Denoiser.trunk`, the residual blocks and output head, given a precomputed
  FiLM input ``mod`` (:meth:`Denoiser.embed`),
  i.e. what a DDIM step would cost if the time and condition embeddings, constant along a chain,
  were computed once per chain;
* ``exp_mish``: the forward with every Mish computed as x·n/(n+2), n = eˣ(eˣ+2) (eˣ with x
  clipped at 20, where the ratio is 1 in float32), which equals x·tanh(softplus(x)) in exact
  arithmetic;
* the share of ``aten::mish`` and ``aten::addmm`` in the baseline's self time (torch profiler).

Each is reported as a ratio to ``forward``, with the largest absolute difference of its output from
the baseline's (both candidates change the numerics by rounding, so adopting either means
re-running every page). Nothing here is adopted by the package.

    python benchmarks/bench_forward.py [--robot panda] [--batch 4096] [--repeat 20] [--threads 2]
"""

from __future__ import annotations

import argparse
import copy
import time
from pathlib import Path

import torch
from torch import nn

import ikgeo
from ikgeo.paths import write_json


class ExpMish(nn.Module):
    """Mish as x·n/(n+2), n = eˣ(eˣ+2): one exp and a division instead of exp, log1p and tanh."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        e = torch.exp(x.clamp(max=20.0))
        n = e * (e + 2)
        return x * n / (n + 2)


def _time(fn, repeat: int) -> float:
    """Median seconds of ``repeat`` calls of ``fn`` after two warm-up calls."""
    for _ in range(2):
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return sorted(times)[len(times) // 2]


def _swap_mish(module: nn.Module) -> nn.Module:
    for name, child in module.named_children():
        if isinstance(child, nn.Mish):
            setattr(module, name, ExpMish())
        else:
            _swap_mish(child)
    return module


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", default="panda", choices=["ur5", "panda"])
    ap.add_argument("--preset", default="cpu", choices=["smoke", "cpu", "paper"])
    ap.add_argument("--batch", type=int, default=4096, help="rows per forward pass (the DDIM sampler's chunk)")
    ap.add_argument("--repeat", type=int, default=20, help="timed calls per variant (the median is reported)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", type=Path, default=None, help="also write the figures to this JSON file")
    args = ap.parse_args()
    for name in ("batch", "repeat", "threads"):
        if getattr(args, name) < 1:
            ap.error(f"--{name} must be a positive integer, got {getattr(args, name)}")
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)

    tm = ikgeo.load_model(args.robot, args.preset)
    net = tm.denoiser.eval()
    B, d = args.batch, net.dim
    x, c = torch.randn(B, d), torch.randn(B, 15)
    t = torch.full((B,), 50, dtype=torch.long)

    with torch.no_grad():
        base_out = net(x, t, c)
        mod = net.embed(t, c, x.dtype)

        def blocks_only():
            return net.trunk(x, mod)

        forward = _time(lambda: net(x, t, c), args.repeat)
        blocks = _time(blocks_only, args.repeat)
        with torch.profiler.profile() as prof:
            for _ in range(3):
                net(x, t, c)
        self_us = {e.key: e.self_cpu_time_total for e in prof.key_averages()}
        total_us = sum(self_us.values())
        swapped = _swap_mish(copy.deepcopy(net))
        exp_mish = _time(lambda: swapped(x, t, c), args.repeat)
        exp_diff = float((swapped(x, t, c) - base_out).abs().max())
        blocks_diff = float((blocks_only() - base_out).abs().max())

    params = sum(p.numel() for p in net.parameters())
    out = {"robot": args.robot, "preset": args.preset, "parameters": params, "batch": B, "threads": args.threads,
           "forward_s": forward, "blocks_only_s": blocks, "exp_mish_s": exp_mish,
           "blocks_only_over_forward": blocks / forward, "exp_mish_over_forward": exp_mish / forward,
           "mish_share": self_us.get("aten::mish", 0) / total_us, "addmm_share": self_us.get("aten::addmm", 0) / total_us,
           "blocks_only_max_abs_diff": blocks_diff, "exp_mish_max_abs_diff": exp_diff}
    print(f"{args.robot} {args.preset} ({params / 1e6:.2f}M params, batch {B}, {args.threads} threads): "
          f"forward {1e3 * forward:.1f} ms (addmm {100 * out['addmm_share']:.0f} %, mish "
          f"{100 * out['mish_share']:.0f} % of self time); embeddings once per chain "
          f"{100 * out['blocks_only_over_forward']:.0f} % of it (max |Δ| {blocks_diff:.1e}); exp-form Mish "
          f"{100 * out['exp_mish_over_forward']:.0f} % (max |Δ| {exp_diff:.1e})")
    if args.json:
        write_json(args.json, out, indent=2)


if __name__ == "__main__":
    main()
