"""Where a denoiser forward pass spends its time, what the package's two evaluation shortcuts save, and what
the intrinsic-dimension and interpolation pages cost in forward passes: one process.

Those two pages are bound by network evaluations (DDIM chains, Score-SVD's perturbations and the
interpolation's forward-mode derivatives), so their run time is the forward pass's. This benchmark times,
on one batch of the size the DDIM sampler uses (``--batch``, default 4096) whose rows share
``--conditions`` distinct conditions and one step t (as in a DDIM step of the ID page's baseline samples:
15 targets), with the committed checkpoint of ``--robot``:

* ``row_by_row``: ``trunk(x, embed(t, c))``, the FiLM input computed for every row (the baseline: how
  the denoiser was evaluated until the sharing below), also as rows per second and multiply-adds per second
  (the linear layers' weights are the multiply-adds per row);
* ``forward``: ``denoiser(x, t, c)`` as the studies call it, which computes the embeddings and FiLM
  scale and shift once per distinct (t, c) row (:func:`ikgeo.diffusion.model.shared_rows`); checked
  bit-identical to the baseline;
* ``exp_mish``: the forward with every Mish computed as x·n/(n+2), n = eˣ(eˣ+2) (eˣ with x
  clipped at 20, where the ratio is 1 in float32), which equals x·tanh(softplus(x)) in exact
  arithmetic; it changes the output by rounding, so adopting it means re-measuring every page and the
  training history (not adopted);
* ``func_jvp``: ``torch.func.jvp`` of the forward in x, what each step of the interpolation's derivative
  pass costs (value and tangent), and ``jvp``: :func:`manual_jvp`, the same derivative written out layer
  by layer (its value is bit-identical to the forward; the largest relative difference of its tangent from
  ``torch.func.jvp``'s is reported). Adopting it changes ρ, ν and τ by rounding, so it would re-measure the
  interpolation study of every kept training-history checkpoint (not adopted);
* the share of ``aten::mish`` and ``aten::addmm`` in the forward's self time (torch profiler);
* ``pages``: the forward rows each of the two pages evaluates at the preset's parameters (counted
  from the studies' defaults and, for interpolation, the t̄ its results file chose), in forward
  equivalents (a derivative row counts ``func_jvp`` / ``forward``), and the network time that predicts at the
  measured rate.

Ratios are to ``row_by_row`` unless named otherwise.

    python benchmarks/bench_forward.py [--robot panda] [--batch 4096] [--conditions 15] [--repeat 20] [--threads 2]
"""

from __future__ import annotations

import argparse
import copy
import inspect
import json
import time
from pathlib import Path

import torch
import torch.nn.functional as F
from torch import nn
from torch.func import jvp

import ikgeo
from ikgeo.diffusion.model import shared_rows
from ikgeo.paths import write_json


class ExpMish(nn.Module):
    """Mish as x·n/(n+2), n = eˣ(eˣ+2): one exp and a division instead of exp, log1p and tanh."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        e = torch.exp(x.clamp(max=20.0))
        n = e * (e + 2)
        return x * n / (n + 2)


def _layer_norm_jvp(norm: nn.LayerNorm, h: torch.Tensor, dh: torch.Tensor):
    """(norm(h), its derivative along dh): with n = (h − μ)/σ and g = dh − mean(dh), dn = (g − n·mean(n·g))/σ,
    times the affine weight, if any (the value is the module's own, bit for bit)."""
    out = norm(h)
    n = out if norm.weight is None else F.layer_norm(h, norm.normalized_shape, eps=norm.eps)
    inv_sigma = torch.rsqrt(h.var(dim=-1, unbiased=False, keepdim=True) + norm.eps)
    g = dh - dh.mean(dim=-1, keepdim=True)
    dn = (g - n * (n * g).mean(dim=-1, keepdim=True)) * inv_sigma
    return out, (dn if norm.weight is None else dn * norm.weight)


def manual_jvp(net, x: torch.Tensor, dx: torch.Tensor, t: torch.Tensor, c: torch.Tensor):
    """(ε̂ (B,d), Dε̂/Dx · dx (B,d)) of ``net`` (a :class:`Denoiser` in eval mode), layer by layer."""
    shared = shared_rows(t, c)
    t_u, c_u, index = (t, c, None) if shared is None else shared
    mod = net.embed(t_u, c_u, x.dtype)
    h, dh = net.inp(x), F.linear(dx, net.inp.weight)
    for block in net.blocks:
        scale, shift = block.film(mod).chunk(2, dim=1)
        gain = 1 + scale  # as FiLMBlock.forward: on the distinct rows, then gathered
        if index is not None:
            gain, shift = gain[index], shift[index]
        n, dn = _layer_norm_jvp(block.norm, h, dh)
        lin1, act, lin2 = block.mlp
        a = lin1(n * gain + shift)
        tsp = torch.tanh(F.softplus(a))  # mish'(a) = tanh(softplus(a)) + a·sigmoid(a)·(1 − tanh²(softplus(a)))
        da = (tsp + a * torch.sigmoid(a) * (1 - tsp * tsp)) * F.linear(dn * gain, lin1.weight)
        h, dh = h + lin2(act(a)), dh + F.linear(da, lin2.weight)
    n, dn = _layer_norm_jvp(net.out_norm, h, dh)
    return net.out(n), F.linear(dn, net.out.weight)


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
    ap.add_argument("--conditions", type=int, default=15, help="distinct conditions among the batch's rows")
    ap.add_argument("--repeat", type=int, default=20, help="timed calls per variant (the median is reported)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", type=Path, default=None, help="also write the figures to this JSON file")
    args = ap.parse_args()
    for name in ("batch", "conditions", "repeat", "threads"):
        if getattr(args, name) < 1:
            ap.error(f"--{name} must be a positive integer, got {getattr(args, name)}")
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)

    tm = ikgeo.load_model(args.robot, args.preset)
    net = tm.denoiser.eval()
    B, d = args.batch, net.dim
    x, v = torch.randn(B, d), torch.randn(B, d)
    c = torch.randn(args.conditions, 15)[torch.randint(0, args.conditions, (B,))]
    t = torch.full((B,), 50, dtype=torch.long)

    with torch.no_grad():
        mod = net.embed(t, c, x.dtype)
        base_out = net.trunk(x, mod)

        def row_by_row():
            return net.trunk(x, net.embed(t, c, x.dtype))

        baseline = _time(row_by_row, args.repeat)
        forward = _time(lambda: net(x, t, c), args.repeat)
        shared_equal = bool(torch.equal(net(x, t, c), base_out))
        with torch.profiler.profile() as prof:
            for _ in range(3):
                net(x, t, c)
        self_us = {e.key: e.self_cpu_time_total for e in prof.key_averages()}
        total_us = sum(self_us.values())
        swapped = _swap_mish(copy.deepcopy(net))
        exp_mish = _time(lambda: swapped(x, t, c), args.repeat)
        exp_diff = float((swapped(x, t, c) - base_out).abs().max())
        jvp_s = _time(lambda: manual_jvp(net, x, v, t, c), args.repeat)
        mine = manual_jvp(net, x, v, t, c)
    func_jvp_s = _time(lambda: jvp(lambda z: net(z, t, c), (x,), (v,)), args.repeat)
    ref = jvp(lambda z: net(z, t, c), (x,), (v,))
    jvp_rel = float(((mine[1] - ref[1]).norm(dim=1) / ref[1].norm(dim=1)).max())
    macs = sum(m.in_features * m.out_features for m in net.modules() if isinstance(m, nn.Linear))
    rows = page_rows(args.robot, args.preset, func_jvp_s / forward)
    rate = B / forward

    params = sum(p.numel() for p in net.parameters())
    out = {"robot": args.robot, "preset": args.preset, "parameters": params, "batch": B,
           "conditions": args.conditions, "threads": args.threads,
           "row_by_row_s": baseline, "forward_s": forward, "forward_over_row_by_row": forward / baseline,
           "shared_rows_bit_identical": shared_equal,
           "exp_mish_s": exp_mish, "exp_mish_over_forward": exp_mish / forward, "exp_mish_max_abs_diff": exp_diff,
           "mish_share": self_us.get("aten::mish", 0) / total_us, "addmm_share": self_us.get("aten::addmm", 0) / total_us,
           "func_jvp_s": func_jvp_s, "jvp_s": jvp_s, "func_jvp_over_forward": func_jvp_s / forward,
           "jvp_over_forward": jvp_s / forward, "jvp_over_func_jvp": jvp_s / func_jvp_s,
           "jvp_primal_bit_identical": bool(torch.equal(mine[0], base_out)), "jvp_max_rel_diff": jvp_rel,
           "rows_per_s": rate, "row_by_row_rows_per_s": B / baseline, "macs_per_row": macs,
           "row_by_row_gmacs_per_s": B / baseline * macs / 1e9,
           "pages": {name: {"forward_rows": r, "network_s": r / rate} for name, r in rows.items()}}
    print(f"{args.robot} {args.preset} ({params / 1e6:.2f}M params, batch {B} of {args.conditions} conditions, "
          f"{args.threads} threads): row by row {1e3 * baseline:.1f} ms ({B / baseline:,.0f} rows/s, "
          f"{out['row_by_row_gmacs_per_s']:.1f} GMAC/s); shared FiLM input {forward / baseline:.2f}× of it "
          f"(bit-identical: {shared_equal}; addmm {100 * out['addmm_share']:.0f} %, mish "
          f"{100 * out['mish_share']:.0f} % of its self time); exp-form Mish "
          f"{exp_mish / forward:.2f}× the forward (max |Δ| {exp_diff:.1e}); torch.func.jvp "
          f"{func_jvp_s / forward:.2f}× and the hand-written jvp {jvp_s / forward:.2f}× the forward "
          f"(tangents differ by ≤ {jvp_rel:.1e} relative)")
    for name, r in out["pages"].items():
        print(f"  {name} page: {r['forward_rows'] / 1e6:.2f}M forward rows → {r['network_s']:.0f} s of network time")
    if args.json:
        write_json(args.json, out, indent=2)


if __name__ == "__main__":
    main()
