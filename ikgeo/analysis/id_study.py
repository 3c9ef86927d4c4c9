"""The intrinsic-dimension study of one robot (paper Section "Recovering ID", Appendix
"Intrinsic Dimension Estimation"): Score-SVD / Score-SVD† on analytic solution sets,
neighbourhood baselines on valid model samples, and the t and K sweeps.

Results are written to ``results/<preset>/<robot>/intrinsic_dim.json``; keys:

* ``params``: robot, preset, t, K, seed, targets and samples per target, checkpoint step;
* ``families.<family>``: ``analytic_id`` (n − rank Dh_c), ``score_svd``,
  ``score_svd_dagger``, ``mle_nn2``, ``mle_nn10``, ``pca90``, ``pca99``, ``twonn``
  (medians over targets), ``per_target`` (the per-target medians of every estimator),
  ``exact_fraction`` (share of single samples, not target medians, whose Score-SVD† equals
  ``analytic_id``), ``score_anatomy`` (medians over samples of the score's RMS strength
  along each analytic direction, :func:`ikgeo.analysis.score_anatomy.score_anatomy`:
  ``constraint_rows`` (k,), ``off_torus`` (n,), ``tangent`` (n−k,), ``contrast`` (weakest
  normal / strongest tangent; null where there is no tangent direction), and
  ``ideal_normal`` = 1/√(1−ᾱ_t), the RMS of an exact score along a normal direction),
  ``ci`` (95 % bootstrap CIs of the median over targets), ``spectrum_mean`` /
  ``spectrum_sd`` (n,), ``valid_fraction`` (of model samples used by the baselines);
  ``seed_spread``: the estimate redrawn ``spread_draws`` times (new analytic samples and new perturbations,
  the same t and K): ``score_svd`` and ``score_svd_dagger`` (the median over targets of each draw) and
  ``exact_draws`` (draws whose Score-SVD† median equals ``analytic_id``);
* ``t_sweep`` / ``K_sweep``: ``values`` and, per family, ``score_svd`` / ``score_svd_dagger``
  {median, q25, q75} over targets at each value.

Random draws: every draw has its own stream, seeded by (``seed``, family, what is drawn, which draw, and for
perturbations t and K; :func:`draw_streams`), so no family's estimate depends on which families or sweep values
were computed before it, and the sweeps at the study's own t (or K) repeat its estimate exactly.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

from ikgeo import data
from ikgeo._checks import check_int
from ikgeo.analysis.neighbourhood import MIN_POINTS, baselines
from ikgeo.analysis.score_anatomy import score_anatomy
from ikgeo.analysis.score_svd import score_svd
from ikgeo.analysis.stats import median_ci
from ikgeo.config import Preset
from ikgeo.constraints import FAMILY_NAMES, Constraint
from ikgeo.diffusion import TrainedModel, model_for
from ikgeo.diffusion.evaluate import sample_targets
from ikgeo.paths import write_results
from ikgeo.presets import get_preset
from ikgeo.robots import Robot, load_robot

__all__ = [
    "select_samples",
    "run_id_study",
    "valid_samples",
    "draw_streams",
    "SPREAD_DRAWS",
    "BASELINE_MIN_SAMPLES",
    "T_SWEEP",
    "K_SWEEP",
    "VALID_POS_MM",
    "VALID_ORN_DEG",
    "ESTIMATOR_LABELS",
]

# the estimators of intrinsic_dim.json (its keys) and how figures and tables name them
ESTIMATOR_LABELS = {
    "score_svd_dagger": "Score-SVD†",
    "score_svd": "Score-SVD",
    "mle_nn10": "MLE (NN=10)",
    "pca90": "PCA (90 %)",
    "mle_nn2": "MLE (NN=2)",
    "pca99": "PCA (99 %)",
    "twonn": "TwoNN",
}

T_SWEEP = (1, 2, 3, 5, 8, 10, 15, 20, 25, 30, 40, 50, 60, 70, 80, 90, 99)
K_SWEEP = (2, 4, 6, 8, 12, 16, 24, 32, 50, 64, 100)
# a model sample is "valid" for the baselines when it satisfies its constraint to within these
VALID_POS_MM = 20.0
VALID_ORN_DEG = 5.0
# how many times the Score-SVD estimate is redrawn (samples and perturbations) to show its spread
SPREAD_DRAWS = 20
# the fewest model samples per target drawn for the neighbourhood baselines (they need MIN_POINTS valid ones)
BASELINE_MIN_SAMPLES = MIN_POINTS
# what a stream draws (the second entry of its seed)
_SAMPLES, _PERTURBATIONS = 0, 1


def draw_streams(seed: int, family: str, draw: int, t: int, K: int) -> tuple[np.random.Generator, torch.Generator]:
    """The two random streams of one Score-SVD estimate: the numpy generator that picks the analytic samples
    (seeded by ``seed``, the family and ``draw``: 0 is the study's own draw, 1 … the spread's) and the torch
    generator of the perturbations (seeded by those and ``t``, ``K``), both from ``numpy.random.SeedSequence``."""
    fi = FAMILY_NAMES.index(family)
    samples = np.random.default_rng(np.random.SeedSequence([seed, fi, _SAMPLES, draw]))
    state = np.random.SeedSequence([seed, fi, _PERTURBATIONS, draw, t, K]).generate_state(2, np.uint32)
    return samples, torch.Generator().manual_seed(int(state[0]) << 32 | int(state[1]))


def select_samples(
    ev: data.Dataset, family: str, targets: int, per_target: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Up to ``targets`` held-out targets of ``family`` × ``per_target`` analytic solutions each.

    Returns target indices (T,), configurations (T,S,n) drawn uniformly without replacement
    from each target's solution set (targets with fewer than S solutions use all of theirs,
    padded by repetition).
    """
    fi = FAMILY_NAMES.index(family)
    tids = np.flatnonzero(ev.target_family == fi)[:targets]
    qs = []
    for t in tids:
        sols = ev.solutions_of(t)
        pick = rng.choice(len(sols), size=per_target, replace=len(sols) < per_target)
        qs.append(sols[pick])
    return tids, np.stack(qs)


def _ci_bounds(values: np.ndarray, seed: int) -> list[float]:
    """[low, high] of the 95 % interval of :func:`ikgeo.analysis.stats.median_ci` over the finite per-target
    values (one value per target, so resampling values resamples targets); [NaN, NaN] without any."""
    values = np.asarray(values, dtype=float)
    ci = median_ci(values[np.isfinite(values)], seed)
    return [float("nan")] * 2 if ci is None else [ci["ci_low"], ci["ci_high"]]


def valid_samples(robot: Robot, constraint: Constraint, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which model samples the neighbourhood baselines see: ``q`` (N,n) rad wrapped to (−π, π], and the mask
    (N,) of those within ``VALID_POS_MM`` and ``VALID_ORN_DEG`` of ``constraint`` (a NaN error, that of a part
    the family leaves free, passes)."""
    q = robot.wrap(q)
    pos, orn = constraint.errors(robot, q)
    return q, (np.nan_to_num(pos) <= VALID_POS_MM) & (np.nan_to_num(orn) <= VALID_ORN_DEG)


def _sweep(
    tm: TrainedModel,
    x0: torch.Tensor,
    c: torch.Tensor,
    values: Sequence[int],
    t: int,
    K: int,
    which: str,
    seed: int,
    family: str,
) -> dict:
    """Score-SVD estimates (per target median over samples) at each t or K value, each with the perturbations
    of its own (t, K) (:func:`draw_streams`, draw 0)."""
    T, S, d = x0.shape
    out = {"score_svd": [], "score_svd_dagger": []}
    for v in values:
        tv, Kv = (v, K) if which == "t" else (t, v)
        res = score_svd(
            tm.denoiser,
            tm.schedule,
            x0.reshape(-1, d),
            c.reshape(-1, c.shape[-1]),
            t=tv,
            K=Kv,
            generator=draw_streams(seed, family, 0, tv, Kv)[1],
        )
        for name, per_target in _target_medians(res, T).items():
            q25, med, q75 = np.percentile(per_target, [25, 50, 75])
            out[name].append({"median": float(med), "q25": float(q25), "q75": float(q75)})
    return out


def _estimate(
    tm: TrainedModel, ev: data.Dataset, family: str, targets: int, per_target: int, t: int, K: int, seed: int, draw: int
):
    """One Score-SVD estimate of ``family`` on its first ``targets`` held-out targets: the target indices
    (T,), analytic samples q (T,S,n) rad, their encodings x0 (T,S,2n), conditions c (T,S,15) and
    :func:`ikgeo.analysis.score_svd.score_svd`'s result, from the streams of ``draw`` (:func:`draw_streams`)."""
    picks, perturbations = draw_streams(seed, family, draw, t, K)
    tids, q = select_samples(ev, family, targets, per_target, picks)
    T, S, n = q.shape
    x0 = tm.normalizer.encode(q.reshape(-1, n)).reshape(T, S, -1)
    c = torch.as_tensor(ev.target_condition[tids], dtype=torch.float32)[:, None].expand(T, S, 15)
    res = score_svd(
        tm.denoiser, tm.schedule, x0.reshape(T * S, -1), c.reshape(T * S, 15), t=t, K=K, generator=perturbations
    )
    return tids, q, x0, c, res


def _target_medians(res: dict, T: int) -> dict[str, np.ndarray]:
    """Per-target medians (T,) over samples of both Score-SVD estimates."""
    return {name: np.median(res[f"d_{name}"].reshape(T, -1), axis=1) for name in ("score_svd", "score_svd_dagger")}


def run_id_study(
    robot: str | Robot,
    preset: str | Preset = "cpu",
    t: int = 15,
    K: int = 50,
    seed: int = 0,
    t_sweep: Sequence[int] = T_SWEEP,
    K_sweep: Sequence[int] = K_SWEEP,
    baseline_samples: int = 400,
    spread_draws: int = SPREAD_DRAWS,
    model: TrainedModel | None = None,
    write: bool = True,
    progress: bool = True,
) -> dict:
    """Every number of the ID section for one robot; written to results/<preset>/<robot>/intrinsic_dim.json.

    ``model``: a :class:`ikgeo.diffusion.TrainedModel` to analyse instead of the preset's checkpoint
    (:func:`ikgeo.diffusion.model_for`; pass ``write=False`` to leave the preset's results file alone).
    """
    from tqdm.auto import tqdm

    robot = load_robot(robot) if isinstance(robot, str) else robot
    preset = get_preset(preset)
    check_int(K, "K", 1)
    check_int(seed, "seed", 0)
    check_int(baseline_samples, "baseline_samples", BASELINE_MIN_SAMPLES)
    check_int(spread_draws, "spread_draws", 0)
    tm = model_for(robot, preset, model)
    check_int(t, "t", 1, tm.schedule.T - 1)  # the range is the model's schedule
    ev = data.build(robot, preset, "eval", progress=progress)
    dp = preset.data
    result = {
        "params": {
            "robot": robot.name,
            "preset": preset.name,
            "t": int(t),
            "K": int(K),
            "seed": seed,
            "targets_per_family": dp.id_targets,
            "samples_per_target": dp.id_samples_per_target,
            "baseline_samples_per_target": baseline_samples,
            "spread_draws": spread_draws,
            "checkpoint_step": tm.step,
            "valid_pos_mm": VALID_POS_MM,
            "valid_orn_deg": VALID_ORN_DEG,
        },
        "families": {},
        "t_sweep": {"values": list(t_sweep), "families": {}},
        "K_sweep": {"values": list(K_sweep), "families": {}},
    }
    for fam in tqdm(FAMILY_NAMES, desc=f"ID {robot.name}", disable=not progress):
        tids, q, x0, c, res = _estimate(tm, ev, fam, dp.id_targets, dp.id_samples_per_target, t, K, seed, 0)
        T, S, n = q.shape
        c0 = Constraint(fam, ev.target_p[tids[0]], ev.target_R[tids[0]])
        analytic = robot.n - int(np.linalg.matrix_rank(c0.jacobian(robot, q[0, 0]), tol=1e-6))
        D = np.concatenate(
            [Constraint(fam, ev.target_p[tid], ev.target_R[tid]).jacobian(robot, q[i]) for i, tid in enumerate(tids)]
        )  # (T·S,k,n), one batched call per target
        anatomy = score_anatomy(res["score_matrix"], q.reshape(-1, n), D, tm.normalizer.std)
        per_target = _target_medians(res, T)
        # baselines on valid model samples, per target
        qs = sample_targets(tm.denoiser, tm.normalizer, tm.schedule, ev.target_condition[tids], baseline_samples, seed)
        base = {k: [] for k in ("mle_nn2", "mle_nn10", "pca90", "pca99", "twonn")}
        valid_total = 0
        for i, tid in enumerate(tids):
            qi, ok = valid_samples(robot, Constraint(fam, ev.target_p[tid], ev.target_R[tid]), qs[i])
            valid_total += int(ok.sum())
            for k, v in baselines(qi[ok]).items():
                base[k].append(v)
        per_target.update({k: np.asarray(v) for k, v in base.items()})
        sv = res["singular_values"]
        entry = {"analytic_id": analytic}
        entry.update({k: float(np.nanmedian(v)) if np.isfinite(v).any() else None for k, v in per_target.items()})
        entry["per_target"] = {k: [None if not np.isfinite(x) else float(x) for x in v] for k, v in per_target.items()}
        entry["ci"] = {k: _ci_bounds(v, seed) for k, v in per_target.items()}
        entry["spectrum_mean"] = sv.mean(axis=0).tolist()
        entry["spectrum_sd"] = sv.std(axis=0).tolist()
        entry["valid_fraction"] = valid_total / (len(tids) * baseline_samples)
        entry["exact_fraction"] = float(np.mean(res["d_score_svd_dagger"] == analytic))
        contrast = anatomy["contrast"]
        entry["score_anatomy"] = {
            **{key: np.median(anatomy[key], axis=0).tolist() for key in ("constraint_rows", "off_torus", "tangent")},
            "contrast": float(np.median(contrast)) if np.isfinite(contrast).all() else None,
            "ideal_normal": float(1 / (1 - tm.schedule.alpha_bar[t]) ** 0.5),
        }
        draws = [
            {
                k: float(np.median(v))
                for k, v in _target_medians(
                    _estimate(tm, ev, fam, dp.id_targets, dp.id_samples_per_target, t, K, seed, draw)[-1], T
                ).items()
            }
            for draw in range(1, spread_draws + 1)
        ]
        entry["seed_spread"] = {
            **{k: [d[k] for d in draws] for k in ("score_svd", "score_svd_dagger")},
            "exact_draws": sum(d["score_svd_dagger"] == analytic for d in draws),
        }
        result["families"][fam] = entry
        result["t_sweep"]["families"][fam] = _sweep(tm, x0, c, t_sweep, t, K, "t", seed, fam)
        result["K_sweep"]["families"][fam] = _sweep(tm, x0, c, K_sweep, t, K, "K", seed, fam)
    if write:
        write_results(preset.name, robot.name, "intrinsic_dim", result)
    return result
