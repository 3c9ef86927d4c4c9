"""The trained model's sample quality and what limits it; written to ``results/<preset>/<robot>/diffusion.json``.

Four measurements, each per family, on DDIM samples decoded with atan2:

* ``heldout``: the paper's procedure (the sample-error table, ``python -m ikgeo samples``):
  ``samples_per_target`` chains per held-out target, each started from x_{T−1} ~ N(0, I).
  Same seed, same numbers as ``samples.json``.
* ``train``: the same on ``train_targets`` targets drawn from the training split. A model
  that errs as much on the targets it was trained on as on new ones is limited by its fit
  (size, steps), not by how much data it saw.
* ``exact_start``: the held-out chains again, each started from the exact marginal of
  x_{T−1} for its target, √ᾱ_{T−1}·x_0 + √(1−ᾱ_{T−1})·ε with x_0 one of the target's
  analytic solutions drawn at random and the *same* ε as the N(0, I) chain. The schedule
  ends at ᾱ_{T−1} ≈ 0.363, so N(0, I) is not that marginal; the difference between
  ``heldout`` and ``exact_start`` is what this prior mismatch costs the trained model.
  (It uses the answer, so it is a diagnostic, never a sampler.)
* ``renoised``: a start that uses no answer. The held-out samples are mapped to the torus
  (atan2, re-encoded), noised back to x_{T−1} with the forward kernel and fresh ε, and
  decoded again, ``renoise_passes`` times. Each pass starts from the forward marginal of
  the model's own previous samples, which is closer to the exact marginal than N(0, I)
  when those samples are close to the data. Not the paper's sampler.

Each entry holds ``pos_mm`` and ``orn_deg``, each ``{median, ci_low, ci_high, mean, p90}``
(:func:`error_summary`: median over all samples with its 95 % bootstrap CI resampling
*targets*, since the samples of one target are not independent, and the mean and 90th
percentile of the same errors, since the paper's table does not say which statistic it
holds) or null where the family leaves that quantity free, and ``rows``: the
median error along each residual row of h_c by its label (``p_y``, ``rot z*``, …; mm or
degrees). The file also holds
``learning_curve`` (``steps`` and per family ``pos_mm`` / ``orn_deg`` lists, the held-out
errors logged during training in ``eval.csv``, null where not logged), ``cycles`` (the
step and peak learning rate where each cosine cycle of the preset starts) and ``params``
(robot, preset, samples_per_target, train_targets, renoise_passes, seed, checkpoint_step,
alpha_bar_last).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import torch

from ikgeo import data
from ikgeo.analysis.stats import median_ci
from ikgeo.config import Preset
from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.diffusion import Normalizer, TrainedModel, model_for
from ikgeo.diffusion.evaluate import sample_targets, start_noise, target_errors, target_row_errors
from ikgeo.paths import run_dir, write_results
from ikgeo.presets import get_preset
from ikgeo.robots import Robot, load_robot

__all__ = ["START_KINDS", "error_summary", "exact_start_latents", "learning_curve", "run_diffusion_study"]

START_KINDS = ("heldout", "train", "exact_start", "renoised")


def error_summary(errors: np.ndarray, seed: int = 0) -> dict | None:
    """Errors (T,S) of one family's samples, S per target: :func:`ikgeo.analysis.stats.median_ci` (median with
    its 95 % CI over targets) with the ``mean`` and 90th percentile ``p90`` of the same errors, NaN ignored as
    by the median; None if all NaN (a quantity the family leaves free)."""
    ci = median_ci(errors, seed)
    if ci is None:
        return None
    e = np.asarray(errors, dtype=float)
    return {**ci, "mean": float(np.nanmean(e)), "p90": float(np.nanpercentile(e, 90))}


def learning_curve(robot: str, preset: str | Preset, path: Path | str | None = None) -> dict:
    """Held-out errors logged during training (``path``, default the ``eval.csv`` of the preset's checkpoint):
    ``steps`` and per family ``pos_mm`` / ``orn_deg`` lists (None where a value is free or missing); empty lists
    when nothing was logged."""
    path = Path(path) if path is not None else run_dir(robot, get_preset(preset)) / "eval.csv"
    out = {"steps": [], "families": {f: {"pos_mm": [], "orn_deg": []} for f in FAMILY_NAMES}}
    if not path.exists():
        return out
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            out["steps"].append(int(row["step"]))
            for fam in FAMILY_NAMES:
                for k in ("pos_mm", "orn_deg"):
                    v = row.get(f"{fam}:{k}", "")
                    out["families"][fam][k].append(float(v) if v else None)
    return out


def exact_start_latents(
    solution_sets: list[np.ndarray],
    normalizer: Normalizer,
    alpha_bar_last: float,
    eps: torch.Tensor,
    rng: np.random.Generator,
) -> torch.Tensor:
    """x_{T−1} (T·S,d) from the exact marginal: √ᾱ·x_0 + √(1−ᾱ)·ε, x_0 the standardised φ of a solution drawn
    uniformly from each target's set (``solution_sets``: T arrays (m_i,n) rad); ``eps`` (T·S,d), S per target."""
    S = len(eps) // len(solution_sets)
    q0 = np.concatenate([sol[rng.integers(0, len(sol), S)] for sol in solution_sets])
    x0 = normalizer.encode(q0).to(eps.dtype)
    return alpha_bar_last**0.5 * x0 + (1 - alpha_bar_last) ** 0.5 * eps


def _family_entries(robot: Robot, ds: data.Dataset, targets: np.ndarray, q: np.ndarray, seed: int) -> dict:
    """Per family: ``pos_mm`` / ``orn_deg`` :func:`error_summary` of samples q (T,S,n) at dataset targets (T,), and
    ``rows``: the median error along each residual row by its label (mm / deg, ``Constraint.row_errors``)."""

    S = q.shape[1]
    out = {}
    for fi, fam in enumerate(FAMILY_NAMES):
        sel = np.flatnonzero(ds.target_family[targets] == fi)
        pos, orn = target_errors(robot, ds, targets[sel], q[sel])
        rows = np.median(target_row_errors(robot, ds, targets[sel], q[sel]), axis=0)
        out[fam] = {
            "pos_mm": error_summary(pos.reshape(-1, S), seed),
            "orn_deg": error_summary(orn.reshape(-1, S), seed),
            "rows": dict(zip(FAMILIES[fam].residual_labels, map(float, rows))),
        }
    return out


def run_diffusion_study(
    robot: str | Robot,
    preset: str | Preset = "cpu",
    samples_per_target: int = 10,
    train_targets: int = 30,
    seed: int = 0,
    renoise_passes: int = 2,
    model: TrainedModel | None = None,
    write: bool = True,
    progress: bool = True,
) -> dict:
    """Every number of the trained-model page for one robot (see the module docstring).

    ``model``: a :class:`ikgeo.diffusion.TrainedModel` to analyse instead of the preset's checkpoint
    (:func:`ikgeo.diffusion.model_for`; pass ``write=False`` to leave the preset's results file alone).
    """
    from tqdm.auto import tqdm

    for name, v in (
        ("samples_per_target", samples_per_target),
        ("train_targets", train_targets),
        ("renoise_passes", renoise_passes),
        ("seed", seed),
    ):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < (0 if name == "seed" else 1):
            raise ValueError(f"{name} must be a {'non-negative' if name == 'seed' else 'positive'} integer, got {v!r}")
    robot = load_robot(robot) if isinstance(robot, str) else robot
    preset = get_preset(preset)
    tm = model_for(robot, preset, model)
    ev = data.build(robot, preset, "eval", progress=progress)
    tr = data.build(robot, preset, "train", progress=progress)
    ab = float(tm.schedule.alpha_bar_at(torch.tensor([tm.schedule.T - 1]), torch.float64)[0])
    S = samples_per_target
    bar = tqdm(total=3 + renoise_passes, desc=f"samples {robot.name}", disable=not progress)

    held = np.arange(len(ev.target_family))

    def sample_held(start: torch.Tensor | None = None):  # (T,S,n): chains of every held-out target, S each
        return sample_targets(tm.denoiser, tm.normalizer, tm.schedule, ev.target_condition[held], S, seed, start=start)

    q_held = sample_held()
    bar.update()

    rng = np.random.default_rng(seed)
    picked = np.concatenate(
        [
            rng.choice(tids, size=min(train_targets, len(tids)), replace=False)
            for tids in (tr.family_targets(f) for f in FAMILY_NAMES)
        ]
    )
    q_train = sample_targets(tm.denoiser, tm.normalizer, tm.schedule, tr.target_condition[picked], S, seed)
    bar.update()

    chains = len(held) * S
    eps = start_noise(chains, tm.denoiser.dim, seed)  # the very noise of the N(0, I) chains above
    q_exact = sample_held(exact_start_latents([ev.solutions_of(t) for t in held], tm.normalizer, ab, eps, rng))
    bar.update()

    gen = torch.Generator().manual_seed(seed)
    torch.randn(eps.shape, generator=gen)  # skip the chains' own draw: each pass gets fresh ε
    q_renoised = q_held
    for _ in range(renoise_passes):
        x0 = tm.normalizer.encode(q_renoised.reshape(chains, -1))
        q_renoised = sample_held(ab**0.5 * x0 + (1 - ab) ** 0.5 * torch.randn(x0.shape, generator=gen))
        bar.update()
    bar.close()

    per_kind = {
        "heldout": _family_entries(robot, ev, held, q_held, seed),
        "train": _family_entries(robot, tr, picked, q_train, seed),
        "exact_start": _family_entries(robot, ev, held, q_exact, seed),
        "renoised": _family_entries(robot, ev, held, q_renoised, seed),
    }
    train_cfg = preset.for_robot(robot.name).train
    result = {
        "params": {
            "robot": robot.name,
            "preset": preset.name,
            "samples_per_target": S,
            "train_targets": train_targets,
            "renoise_passes": renoise_passes,
            "seed": seed,
            "checkpoint_step": tm.step,
            "alpha_bar_last": ab,
        },
        "families": {
            fam: {"k": FAMILIES[fam].k, **{kind: per_kind[kind][fam] for kind in START_KINDS}} for fam in FAMILY_NAMES
        },
        "learning_curve": learning_curve(robot.name, preset, tm.path.parent / "eval.csv"),
        "cycles": [[0, train_cfg.lr], *[list(r) for r in train_cfg.restarts]]
        if train_cfg.lr_schedule == "cosine"
        else [],
    }
    if write:
        write_results(preset.name, robot.name, "diffusion", result)
    return result
