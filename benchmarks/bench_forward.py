"""Where a denoiser forward pass spends its time, what two candidate speed-ups would save, and what the
intrinsic-dimension and interpolation pages cost in forward passes: one process.

Those two pages are bound by network evaluations (DDIM chains, Score-SVD's perturbations and the
interpolation's forward-mode derivatives), so their run time is the forward pass's. This benchmark times,
on one batch of the size the DDIM sampler uses (``--batch``, default 4096) and the committed checkpoint
of ``--robot``:

* ``forward``: ``denoiser(x, t, c)`` as the studies call it (the baseline), also as rows per second
  and multiply-adds per second (the linear layers' weights are the multiply-adds per row);
* ``cached_condition``: the forward with the condition embedding ``cond_mlp(c)`` computed beforehand,
  what a DDIM step would cost if that embedding, constant along a chain, were computed once per chain
  (the same operations on the same tensors, so the output must be bit-identical; checked);
* ``blocks_only``: :meth:`Denoiser.trunk`, the residual blocks and output head, given a precomputed
  FiLM input ``mod`` (:meth:`Denoiser.embed`): the floor if both embeddings were free (the time
  embedding changes every step, so a chain cannot reuse it);
* ``exp_mish``: the forward with every Mish computed as x·n/(n+2), n = eˣ(eˣ+2) (eˣ with x
  clipped at 20, where the ratio is 1 in float32), which equals x·tanh(softplus(x)) in exact
  arithmetic; it changes the output by rounding, so adopting it means re-running every page;
* ``jvp``: ``torch.func.jvp`` of the forward in x, what each step of the interpolation's
  derivative pass costs (value and tangent);
* the share of ``aten::mish`` and ``aten::addmm`` in the baseline's self time (torch profiler);
* ``pages``: the forward rows each of the two pages evaluates at the preset's parameters (counted
  from the studies' defaults and, for interpolation, the t̄ its results file chose), in forward
  equivalents (a jvp row counts ``jvp`` / ``forward``), and the network time that predicts at the
  measured rate.

Ratios are to ``forward``. Nothing here is adopted by the package.

    python benchmarks/bench_forward.py [--robot panda] [--batch 4096] [--repeat 20] [--threads 2]
"""

from __future__ import annotations

import argparse
import copy
import inspect
import json
import time
from pathlib import Path

import torch
from torch import nn
from torch.func import jvp

import ikgeo
from ikgeo.diffusion.model import sinusoidal_embedding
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


def page_rows(robot: str, preset: str, jvp_ratio: float) -> dict:
    """Forward rows (in forward equivalents) of the ID and interpolation studies at their default parameters."""
    from ikgeo.analysis.id_study import K_SWEEP, SPREAD_DRAWS, T_SWEEP, run_id_study
    from ikgeo.analysis.interp_study import run_interpolation_study
    from ikgeo.analysis.interpolation import PERCENTILES
    from ikgeo.constraints import FAMILY_NAMES
    from ikgeo.paths import results_dir

    p = ikgeo.get_preset(preset)
    T = p.diffusion.T
    defaults = {name: v.default for name, v in inspect.signature(run_id_study).parameters.items()}
    S, K = p.data.id_targets * p.data.id_samples_per_target, defaults["K"]
    id_rows = len(FAMILY_NAMES) * (S * K * (1 + SPREAD_DRAWS + len(T_SWEEP)) + S * sum(K_SWEEP)
                                   + p.data.id_targets * defaults["baseline_samples"] * T)
    d = {name: v.default for name, v in inspect.signature(run_interpolation_study).parameters.items()}
    G, G_sweep, P, A, A_sweep = p.data.eval_targets, d["sweep_targets"], len(PERCENTILES), d["n_alpha"], d["sweep_alpha"]
    chosen = json.loads((results_dir(preset, robot) / "interpolation.json").read_text())["families"]
    interp_rows = 0.0
    for fam in FAMILY_NAMES:
        tb = chosen[fam]["t_bar"]
        interp_rows += sum(2 * G_sweep * P * (g + 1) + G_sweep * P * A_sweep * (g + 1) for g in d["t_bar_grid"])
        interp_rows += 2 * (2 * G * P * (tb + 1)) + G * P * A * (tb + 1) * (1 + jvp_ratio)  # lin (jvp), sph
    return {"intrinsic_dimension": id_rows, "interpolation": interp_rows}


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

        cond = net.cond_mlp(c)

        def cached_condition():
            mod_t = net.act(net.time_mlp(sinusoidal_embedding(t, net.config.emb).to(x.dtype)) + cond)
            return net.trunk(x, mod_t)

        forward = _time(lambda: net(x, t, c), args.repeat)
        cached = _time(cached_condition, args.repeat)
        cached_equal = bool(torch.equal(cached_condition(), base_out))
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
    v = torch.randn(B, d)
    jvp_s = _time(lambda: jvp(lambda z: net(z, t, c), (x,), (v,)), args.repeat)
    macs = sum(m.in_features * m.out_features for m in net.modules() if isinstance(m, nn.Linear))
    rows = page_rows(args.robot, args.preset, jvp_s / forward)
    rate = B / forward

    params = sum(p.numel() for p in net.parameters())
    out = {"robot": args.robot, "preset": args.preset, "parameters": params, "batch": B, "threads": args.threads,
           "forward_s": forward, "blocks_only_s": blocks, "exp_mish_s": exp_mish,
           "blocks_only_over_forward": blocks / forward, "exp_mish_over_forward": exp_mish / forward,
           "mish_share": self_us.get("aten::mish", 0) / total_us, "addmm_share": self_us.get("aten::addmm", 0) / total_us,
           "blocks_only_max_abs_diff": blocks_diff, "exp_mish_max_abs_diff": exp_diff,
           "cached_condition_s": cached, "cached_condition_over_forward": cached / forward,
           "cached_condition_bit_identical": cached_equal, "jvp_s": jvp_s, "jvp_over_forward": jvp_s / forward,
           "rows_per_s": rate, "macs_per_row": macs, "gmacs_per_s": rate * macs / 1e9,
           "pages": {name: {"forward_rows": r, "network_s": r / rate} for name, r in rows.items()}}
    print(f"{args.robot} {args.preset} ({params / 1e6:.2f}M params, batch {B}, {args.threads} threads): "
          f"forward {1e3 * forward:.1f} ms (addmm {100 * out['addmm_share']:.0f} %, mish "
          f"{100 * out['mish_share']:.0f} % of self time), {rate:,.0f} rows/s, {out['gmacs_per_s']:.1f} GMAC/s; "
          f"condition embedding once per chain {100 * cached / forward:.0f} % of it (bit-identical: {cached_equal}); "
          f"blocks only {100 * out['blocks_only_over_forward']:.0f} %; exp-form Mish "
          f"{100 * out['exp_mish_over_forward']:.0f} % (max |Δ| {exp_diff:.1e}); jvp {jvp_s / forward:.2f}×")
    for name, r in out["pages"].items():
        print(f"  {name} page: {r['forward_rows'] / 1e6:.2f}M forward rows → {r['network_s']:.0f} s of network time")
    if args.json:
        write_json(args.json, out, indent=2)


if __name__ == "__main__":
    main()
