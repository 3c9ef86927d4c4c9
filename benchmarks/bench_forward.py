"""Where a denoiser forward pass spends its time, what the package's two evaluation shortcuts save, and what
the intrinsic-dimension and interpolation pages cost in forward passes: one process.

Those two pages are bound by network evaluations (DDIM chains, Score-SVD's perturbations and the
interpolation's forward-mode derivatives), so their run time is the forward pass's. This benchmark times,
on one batch of the size the DDIM sampler uses (``--batch``, default 4096) whose rows share
``--conditions`` distinct conditions and one step t (as in a DDIM step of the ID page's baseline samples:
15 targets), with the committed checkpoint of ``--robot``:

* ``row_by_row``: ``trunk(x, embed(t, c))``, the FiLM input computed for every row (the baseline: the
  denoiser evaluated without the sharing below), also as rows per second and multiply-adds per second
  (the linear layers' weights are the multiply-adds per row);
* ``forward``: ``denoiser(x, t, c)`` as the studies call it, which computes the embeddings and FiLM
  scale and shift once per distinct (t, c) row (:func:`ikgeo.diffusion.model.shared_rows`); checked
  bit-identical to the baseline;
* ``exp_mish``: the forward with every Mish computed as x·n/(n+2), n = eˣ(eˣ+2) (eˣ with x
  clipped at 20, where the ratio is 1 in float32), which equals x·tanh(softplus(x)) in exact
  arithmetic; it changes the output by rounding, so adopting it means re-measuring every page and the
  training history (not adopted);
* ``func_jvp``: ``torch.func.jvp`` of the forward in x with grad mode on, the plain way to take
  each step of the interpolation's derivative pass (value and tangent); ``func_jvp_no_grad``: the same
  under ``torch.no_grad()`` (Mish's forward-mode rule becomes one fused kernel); ``jvp``: what
  :func:`ikgeo.analysis.interpolation.directional_derivative` does, torch.func.jvp under no_grad of
  :func:`ikgeo.diffusion.forward_mode.constant_weight_copy` (linear layers with the weights held constant).
  Its value is checked bit-identical to the forward and its tangent to ``func_jvp_no_grad``'s; the largest
  relative difference of its tangent from ``func_jvp``'s is reported;
* the share of ``aten::mish`` and ``aten::addmm`` in the forward's self time (torch profiler);
* ``pages``: the forward rows each of the two pages evaluates at the preset's parameters (counted
  from the studies' defaults and, for interpolation, the t̄ its results file chose), in forward
  equivalents (a derivative row counts ``jvp`` / ``forward``), and the network time that predicts at the
  measured rate.

Ratios are to ``row_by_row`` unless named otherwise. The variants are timed round-robin (one call of each in
turn, ``--repeat`` rounds, the median per variant), so a drift in the machine's speed during the run (up to 1.6×
between runs on the shared development machine) hits all of them alike.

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
from torch import nn
from torch.func import jvp

import ikgeo
from ikgeo.diffusion.forward_mode import constant_weight_copy, jvp_in_input
from ikgeo.paths import write_json


class ExpMish(nn.Module):
    """Mish as x·n/(n+2), n = eˣ(eˣ+2): one exp and a division instead of exp, log1p and tanh."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        e = torch.exp(x.clamp(max=20.0))
        n = e * (e + 2)
        return x * n / (n + 2)


def _time_round_robin(fns: dict, repeat: int) -> dict:
    """Median seconds per call of each of ``fns`` (name -> callable), calls interleaved round-robin after two
    warm-up rounds."""
    times = {name: [] for name in fns}
    for r in range(repeat + 2):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            if r >= 2:
                times[name].append(time.perf_counter() - t0)
    return {name: sorted(ts)[len(ts) // 2] for name, ts in times.items()}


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
    id_rows = len(FAMILY_NAMES) * (
        S * K * (1 + SPREAD_DRAWS + len(T_SWEEP))
        + S * sum(K_SWEEP)
        + p.data.id_targets * defaults["baseline_samples"] * T
    )
    d = {name: v.default for name, v in inspect.signature(run_interpolation_study).parameters.items()}
    G, G_sweep, P, A, A_sweep = (
        p.data.eval_targets,
        d["sweep_targets"],
        len(PERCENTILES),
        d["n_alpha"],
        d["sweep_alpha"],
    )
    chosen = json.loads((results_dir(preset, robot) / "interpolation.json").read_text())["families"]
    interp_rows = 0.0
    for fam in FAMILY_NAMES:
        tb = chosen[fam]["t_bar"]
        interp_rows += sum(2 * G_sweep * P * (g + 1) + G_sweep * P * A_sweep * (g + 1) for g in d["t_bar_grid"])
        interp_rows += 2 * (2 * G * P * (tb + 1)) + G * P * A * (tb + 1) * (1 + jvp_ratio)  # lin (jvp), sph
        low = chosen[fam].get("lowest_error")
        if low is not None and low["t_bar"] != tb:  # the lowest-error level's lin paths (jvp) on the held-out targets
            lb, held = low["t_bar"], low["report_targets"]
            interp_rows += 2 * held * P * (lb + 1) + held * P * A * (lb + 1) * jvp_ratio
    return {"intrinsic_dimension": id_rows, "interpolation": interp_rows}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", default="panda", choices=["ur5", "panda"])
    ap.add_argument("--preset", default="cpu", choices=["smoke", "cpu", "paper"])
    ap.add_argument("--batch", type=int, default=4096, help="rows per forward pass (the DDIM sampler's chunk)")
    ap.add_argument("--conditions", type=int, default=15, help="distinct conditions among the batch's rows")
    ap.add_argument(
        "--repeat",
        type=int,
        default=20,
        help="timed rounds, one call of each variant per round (the median is reported)",
    )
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

    constant = constant_weight_copy(net)
    swapped = _swap_mish(copy.deepcopy(net))
    no_grad = torch.no_grad()

    def row_by_row():
        return net.trunk(x, net.embed(t, c, x.dtype))

    variants = {
        "row_by_row": no_grad(row_by_row),
        "forward": no_grad(lambda: net(x, t, c)),
        "exp_mish": no_grad(lambda: swapped(x, t, c)),
        "func_jvp": lambda: jvp(lambda z: net(z, t, c), (x,), (v,)),
        "func_jvp_no_grad": lambda: jvp_in_input(lambda z: net(z, t, c), x, v),
        "jvp": lambda: jvp_in_input(lambda z: constant(z, t, c), x, v),
    }
    med = _time_round_robin(variants, args.repeat)
    baseline, forward = med["row_by_row"], med["forward"]
    with torch.no_grad():
        base_out = row_by_row()
        shared_equal = bool(torch.equal(net(x, t, c), base_out))
        with torch.profiler.profile() as prof:
            for _ in range(3):
                net(x, t, c)
        exp_diff = float((swapped(x, t, c) - base_out).abs().max())
    self_us = {e.key: e.self_cpu_time_total for e in prof.key_averages()}
    total_us = sum(self_us.values())
    mine, no_grad_ref, ref = variants["jvp"](), variants["func_jvp_no_grad"](), variants["func_jvp"]()
    jvp_rel = float(((mine[1] - ref[1]).norm(dim=1) / ref[1].norm(dim=1)).max())
    macs = sum(m.in_features * m.out_features for m in net.modules() if isinstance(m, nn.Linear))
    rows = page_rows(args.robot, args.preset, med["jvp"] / forward)
    rate = B / forward

    params = sum(p.numel() for p in net.parameters())
    out = {
        "robot": args.robot,
        "preset": args.preset,
        "parameters": params,
        "batch": B,
        "conditions": args.conditions,
        "threads": args.threads,
        "row_by_row_s": baseline,
        "forward_s": forward,
        "forward_over_row_by_row": forward / baseline,
        "shared_rows_bit_identical": shared_equal,
        "exp_mish_s": med["exp_mish"],
        "exp_mish_over_forward": med["exp_mish"] / forward,
        "exp_mish_max_abs_diff": exp_diff,
        "mish_share": self_us.get("aten::mish", 0) / total_us,
        "addmm_share": self_us.get("aten::addmm", 0) / total_us,
        "func_jvp_s": med["func_jvp"],
        "func_jvp_no_grad_s": med["func_jvp_no_grad"],
        "jvp_s": med["jvp"],
        "func_jvp_over_forward": med["func_jvp"] / forward,
        "func_jvp_no_grad_over_forward": med["func_jvp_no_grad"] / forward,
        "jvp_over_forward": med["jvp"] / forward,
        "jvp_over_func_jvp": med["jvp"] / med["func_jvp"],
        "jvp_primal_bit_identical": bool(torch.equal(mine[0], base_out)),
        "jvp_tangent_equals_no_grad": bool(torch.equal(mine[1], no_grad_ref[1])),
        "jvp_max_rel_diff": jvp_rel,
        "rows_per_s": rate,
        "row_by_row_rows_per_s": B / baseline,
        "macs_per_row": macs,
        "row_by_row_gmacs_per_s": B / baseline * macs / 1e9,
        "pages": {name: {"forward_rows": r, "network_s": r / rate} for name, r in rows.items()},
    }
    print(
        f"{args.robot} {args.preset} ({params / 1e6:.2f}M params, batch {B} of {args.conditions} conditions, "
        f"{args.threads} threads): row by row {1e3 * baseline:.1f} ms ({B / baseline:,.0f} rows/s, "
        f"{out['row_by_row_gmacs_per_s']:.1f} GMAC/s); shared FiLM input {forward / baseline:.2f}× of it "
        f"(bit-identical: {shared_equal}; addmm {100 * out['addmm_share']:.0f} %, mish "
        f"{100 * out['mish_share']:.0f} % of its self time); exp-form Mish "
        f"{med['exp_mish'] / forward:.2f}× the forward (max |Δ| {exp_diff:.1e}); torch.func.jvp "
        f"{med['func_jvp'] / forward:.2f}×, under no_grad {med['func_jvp_no_grad'] / forward:.2f}×, and with the "
        f"weights held constant (the package's) {med['jvp'] / forward:.2f}× the forward (tangent within "
        f"{jvp_rel:.1e} relative of the grad-mode one)"
    )
    for name, r in out["pages"].items():
        print(f"  {name} page: {r['forward_rows'] / 1e6:.2f}M forward rows → {r['network_s']:.0f} s of network time")
    if args.json:
        write_json(args.json, out, indent=2)


if __name__ == "__main__":
    main()
