"""What more training buys: every committed checkpoint of a run, measured the way the sections measure the final
one; written to ``results/<preset>/<robot>/training_history.json``.

The ``cpu`` runs were trained in cosine cycles, and the checkpoint reached at the end of each cycle was committed
under ``models/<robot>-<preset>/`` before the next cycle began, so the git history of that folder holds the run's
learning trajectory. :func:`committed_checkpoints` reads the ``ema.pt`` of every commit whose ``meta.json`` names
the same run (robot, preset, data key, model size) as the current one, checks its sha256 against that
``meta.json``, and caches it under ``$IKGEO_CACHE/history``. :func:`run_history_study` then runs, on each of them,
the sample-error table (``samples.json``), the ID study (``intrinsic_dim.json``) and the interpolation study
(``interpolation.json``) with their default parameters, and the scorecard's tests on each.

Measuring is the expensive part (tens of minutes per checkpoint at ``cpu``), so each checkpoint's three results
are kept, each under a key (the checkpoint's sha256, the seed, that study's parameters and the data version) and
beside a record of the code it ran: the fingerprints of every package function the study executed, taken while
it ran (:class:`ikgeo.code_keys.CodeTrace`). A kept result is reused only while its key matches and the package
still holds every recorded fingerprint, so editing a function a study runs measures that study again, while
editing a comment, a docstring or a function it does not run, or moving a function to another module, does not.
At the default study the kept results are committed, one file per checkpoint, under
``results/<preset>/<robot>/history/<step>-<sha256[:12]>.json`` (keys ``study_keys``, ``study_code``, ``step``,
``sha256``, ``samples``, ``intrinsic_dim``, ``interpolation``: the three sections' results as their pages write
them; ``content_sha256``: the hash of the rest, checked when the file is read, so an edited or damaged file is
measured again); at any other seed or parameters they go to ``$IKGEO_CACHE/history`` (:func:`stored_results_file`). The
final checkpoint's results, read from the sections' results files when they match, are kept the same way, so a
history taken after the run is extended measures only the new checkpoint.

Keys:

* ``params``: robot, preset, seed, ``t`` and ``K`` of the ID study, ``study_parameters`` (those not at
  their defaults), ``steps`` (training steps of the checkpoints, ascending), ``commits`` (the
  commit each was read from; null for the checkpoint of the working tree), ``sha256``, ``wall_seconds`` (the
  run's training time up to each checkpoint, from its ``meta.json``);
* ``samples.<family>.<pos_mm|orn_deg>``: the median sample error at each step (null where the family leaves
  it free), beside ``paper_<metric>``;
* ``intrinsic_dim.<family>``: ``analytic_id``, and per step ``score_svd``, ``score_svd_dagger`` (medians over
  targets), ``exact_fraction`` (share of the individual samples whose Score-SVD† equals n − k),
  ``exact_targets`` (targets whose median Score-SVD† equals it) and ``targets``, ``exact_draws`` (of the ID
  study's ``spread_draws`` redraws of the estimate, those whose median equals it; its ``seed_spread``);
* ``interpolation.<family>``: per step ``t_bar``, ``pos_mm`` and ``orn_deg`` (medians of the linear paths,
  null where free), ``tau_med`` and ``rho_med``;
* ``verdicts``: per step, the scorecard's verdicts (:mod:`ikgeo.analysis.scorecard`) on that step's three
  results;
* ``ratios``: one row per error the paper reports (section "samples" or "interpolation", family, metric,
  ``paper``) with this run ÷ paper at each step (:func:`ikgeo.analysis.scorecard.error_ratios`);
* ``extrapolation``: one row per error (section, family, metric) above ``FACTOR`` × the paper at the last
  step: its ratio at each step, the slope b of log(ratio) against log(step) fitted over all steps, and
  ``steps_to_goal``, the step at which a line of that slope through the last step's ratio reaches ``FACTOR``
  (null when b ≥ 0 or beyond ``HORIZON`` × the last step). A straight line on a log-log plot through a handful of cycle ends is a rough guide, not
  a prediction.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ikgeo.analysis import id_study, interp_study
from ikgeo.analysis.checkpoints import Checkpoint, committed_checkpoints
from ikgeo.analysis.kept_results import (
    STUDIES,
    current_code,
    read_code,
    read_stored,
    stored_results_file,
    study_keys,
    write_stored,
)
from ikgeo.analysis.scorecard import (
    FACTOR,
    error_ratios,
    id_verdicts,
    interp_verdicts,
    sample_verdicts,
)
from ikgeo.analysis.t_bar_rule import divergence_levels
from ikgeo.code_keys import CodeTrace, fingerprint_of, package_index
from ikgeo.config import Preset
from ikgeo.constraints import FAMILY_NAMES
from ikgeo.diffusion import evaluate, load_model
from ikgeo.paths import read_results, write_results
from ikgeo.presets import get_preset
from ikgeo.robots import Robot, load_robot

__all__ = [
    "HORIZON",
    "STUDIES",
    "Checkpoint",
    "committed_checkpoints",
    "exact_targets",
    "extrapolate",
    "run_history_study",
    "stored_results_file",
]

HORIZON = 1000.0  # extrapolations past this multiple of the last step are reported as out of reach (None)


def extrapolate(steps: Sequence[float], ratios: Sequence[float | None], factor: float = FACTOR) -> dict:
    """The slope b of log(ratio) against log(step) (least squares over the finite points) and ``steps_to_goal``,
    the step at which a line of that slope through the last finite point reaches ``factor``:
    ``{"slope": b, "steps_to_goal": s}``. s is None when b ≥ 0, when fewer than two points are finite, or when
    s would exceed ``HORIZON`` × the last step; s ≤ the last step when that point is already within ``factor``."""
    s, r = np.asarray(steps, dtype=float), np.asarray(ratios, dtype=float)
    ok = np.isfinite(r) & (r > 0) & (s > 0)
    if ok.sum() < 2:
        return {"slope": None, "steps_to_goal": None}
    b = float(np.polyfit(np.log(s[ok]), np.log(r[ok]), 1)[0])
    last_s, last_r = s[ok][-1], r[ok][-1]
    log_gain = (np.log(factor) - np.log(last_r)) / b if b < 0 else np.inf
    goal = float(last_s * np.exp(log_gain)) if log_gain <= np.log(HORIZON) else None
    return {"slope": b, "steps_to_goal": goal}


def _defaults(fn: Callable) -> dict:
    import inspect

    return {
        k: v.default for k, v in inspect.signature(fn).parameters.items() if v.default is not inspect.Parameter.empty
    }


def _reuse(preset: Preset, robot: str, step: int, seed: int):
    """The three results files of the sections, when all three were computed at checkpoint ``step`` with the
    studies' default parameters and ``seed`` (else None: a page rerun with, say, t = 25 is not this study's)."""

    out = {name: read_results(preset.name, robot, name) for name in ("samples", "intrinsic_dim", "interpolation")}
    if any(res is None for res in out.values()):
        return None
    sm, idp, inp = out["samples"], out["intrinsic_dim"]["params"], out["interpolation"]["params"]
    d_sm, d_id = _defaults(evaluate.samples_report), _defaults(id_study.run_id_study)
    d_in = _defaults(interp_study.run_interpolation_study)
    grid = [g for g in d_in["t_bar_grid"] if g <= preset.diffusion.T - 1]
    same = [
        sm["checkpoint_step"] == step,
        sm["samples_per_target"] == d_sm["samples_per_target"],
        idp["checkpoint_step"] == step,
        idp["seed"] == seed,
        idp["t"] == d_id["t"],
        idp["K"] == d_id["K"],
        idp["baseline_samples_per_target"] == d_id["baseline_samples"],
        idp.get("spread_draws") == d_id["spread_draws"],
        out["intrinsic_dim"]["t_sweep"]["values"] == list(d_id["t_sweep"]),
        out["intrinsic_dim"]["K_sweep"]["values"] == list(d_id["K_sweep"]),
        inp["checkpoint_step"] == step,
        inp["seed"] == seed,
        inp["t_bar"] == d_in["t_bar"],
        inp["n_alpha"] == d_in["n_alpha"],
        inp["targets"] == preset.data.eval_targets,
        inp["sweep_targets"] == d_in["sweep_targets"],
        inp["refine"] == d_in["refine"],
        inp["t_bar_grid"] == grid,
        not _levels_differ(out["interpolation"], out["intrinsic_dim"]),
    ]
    return out if all(same) else None


def _levels_differ(interpolation: dict, intrinsic_dim: dict) -> bool:
    """Whether an interpolation result read its t̄ off another ID result than ``intrinsic_dim`` (the paper's rule,
    :mod:`ikgeo.analysis.t_bar_rule`): then it must be measured again, even though its own key and code hold."""
    levels = interpolation["params"].get("t_bar_levels")
    return levels is not None and levels != divergence_levels(intrinsic_dim)


def exact_targets(id_family: dict) -> int:
    """How many targets' median Score-SVD† equals the analytic n − k, in one family's entry of an ID study's
    ``families`` (``intrinsic_dim.json``)."""
    return int(sum(v == id_family["analytic_id"] for v in id_family["per_target"]["score_svd_dagger"]))


def run_history_study(
    robot: str | Robot,
    preset: str | Preset = "cpu",
    checkpoints: list[Checkpoint] | None = None,
    seed: int = 0,
    study_parameters: dict | None = None,
    reuse_results: bool = True,
    write: bool = True,
    progress: bool = True,
) -> dict:
    """Measure every checkpoint of the run (default: :func:`committed_checkpoints`) with the sections' own
    studies; see the module docstring for the keys. ``study_parameters``: keyword arguments for the studies
    other than their defaults, ``{"samples": {...}, "intrinsic_dim": {...}, "interpolation": {...}}`` (e.g.
    ``{"intrinsic_dim": {"t": 25}}``). ``reuse_results``: with the default parameters, read the sections' results
    files instead of recomputing the checkpoint they were computed at, when they were computed with those
    defaults and ``seed`` (``python -m ikgeo samples`` and the pages' default parameters)."""
    from tqdm.auto import tqdm

    robot = load_robot(robot) if isinstance(robot, str) else robot
    preset = get_preset(preset)
    cks = (
        committed_checkpoints(robot.name, preset) if checkpoints is None else sorted(checkpoints, key=lambda c: c.step)
    )
    if not cks:
        raise ValueError("checkpoints must hold at least one Checkpoint")
    kw = dict(study_parameters or {})
    unknown = set(kw) - set(STUDIES)
    if unknown:
        raise ValueError(
            f"study_parameters keys must be among 'samples', 'intrinsic_dim', 'interpolation', got {sorted(unknown)}"
        )
    per_step = []
    index = package_index()
    current = index.all_fingerprints()
    bar = tqdm(cks, desc=f"history {robot.name}", disable=not progress)
    for ck in bar:
        bar.set_postfix_str(f"step {ck.step}")
        with CodeTrace() as loading:
            tm = load_model(robot.name, preset, path=ck.path)
        keys = study_keys(ck, seed, kw)
        store = stored_results_file(robot.name, preset.name, ck, seed, kw)
        kept = read_stored(store, keys, current)
        res, code = dict(kept), {k: v for k, v in read_code(store).items() if k in kept}
        if len(kept) < len(STUDIES) and reuse_results and ck.commit is None and not kw:
            reused = _reuse(preset, robot.name, tm.step, seed)
            records = {k: current_code(robot.name, preset.name, k, current) for k in STUDIES if k not in kept}
            if reused is not None and all(records.values()):  # kept below, so that an extended run skips this step
                res, code = {**reused, **res}, {**records, **code}
        for name in STUDIES:  # tens of minutes at cpu: say which study runs
            if name == "interpolation" and name in res and _levels_differ(res[name], res["intrinsic_dim"]):
                del res[name]  # its t̄ was read off another ID result than this checkpoint's
                kept.pop(name, None)
            if name in res:
                continue
            bar.set_postfix_str(f"step {ck.step}: {name.replace('_', ' ')}")
            with CodeTrace() as trace:
                if name == "samples":
                    res[name] = evaluate.samples_report(tm, robot, preset, seed=seed, **kw.get("samples", {}))
                elif name == "intrinsic_dim":
                    res[name] = id_study.run_id_study(
                        robot, preset, seed=seed, model=tm, write=False, progress=False, **kw.get("intrinsic_dim", {})
                    )
                else:
                    res[name] = interp_study.run_interpolation_study(
                        robot,
                        preset,
                        seed=seed,
                        model=tm,
                        id_result=res["intrinsic_dim"],
                        lowest_error=False,
                        write=False,
                        progress=False,
                        **kw.get("interpolation", {}),
                    )
            code[name] = fingerprint_of(loading.executed | trace.executed, index)
        if len(kept) < len(STUDIES):
            write_stored(store, keys, ck, res, code)
            res = read_stored(store, keys, current)  # as a later run reads it back (tuples become lists)
        per_step.append(res)
    steps = [ck.step for ck in cks]
    id_params = per_step[-1]["intrinsic_dim"]["params"]
    out = {
        "params": {
            "robot": robot.name,
            "preset": preset.name,
            "seed": seed,
            "t": id_params["t"],
            "K": id_params["K"],
            "study_parameters": kw,
            "steps": steps,
            "commits": [ck.commit for ck in cks],
            "sha256": [ck.sha256 for ck in cks],
            "wall_seconds": [ck.wall_seconds for ck in cks],
        },
        "samples": {},
        "intrinsic_dim": {},
        "interpolation": {},
        "verdicts": [],
        "ratios": [],
        "extrapolation": [],
    }
    for fam in FAMILY_NAMES:
        first = per_step[0]["samples"]["families"][fam]
        out["samples"][fam] = {
            **{m: [r["samples"]["families"][fam][m] for r in per_step] for m in ("pos_mm", "orn_deg")},
            "paper_pos_mm": first["paper_pos_mm"],
            "paper_orn_deg": first["paper_orn_deg"],
        }
        ids = [r["intrinsic_dim"]["families"][fam] for r in per_step]
        analytic = ids[0]["analytic_id"]
        out["intrinsic_dim"][fam] = {
            "analytic_id": analytic,
            "score_svd": [e["score_svd"] for e in ids],
            "score_svd_dagger": [e["score_svd_dagger"] for e in ids],
            "exact_fraction": [e["exact_fraction"] for e in ids],
            "exact_targets": [exact_targets(e) for e in ids],
            "targets": len(ids[0]["per_target"]["score_svd_dagger"]),
            "exact_draws": [e["seed_spread"]["exact_draws"] for e in ids],
            "spread_draws": per_step[-1]["intrinsic_dim"]["params"]["spread_draws"],
        }
        ins = [r["interpolation"]["families"][fam] for r in per_step]
        out["interpolation"][fam] = {
            "t_bar": [e["t_bar"] for e in ins],
            **{m: [(e["lin"].get(m) or {}).get("median") for e in ins] for m in ("pos_mm", "orn_deg")},
            "tau_med": [e["tau_med"] for e in ins],
            "rho_med": [e["rho_med"] for e in ins],
            "nu_med": [e["nu_med"] for e in ins],
        }
    for res in per_step:
        out["verdicts"].append(
            [
                *sample_verdicts(res["samples"], robot.name),
                *id_verdicts(res["intrinsic_dim"], robot.name),
                *interp_verdicts(res["interpolation"], robot.name),
            ]
        )
    for section in ("samples", "interpolation"):
        rows = [
            {(r["family"], r["metric"]): r for r in error_ratios(section, res[section], robot.name)} for res in per_step
        ]
        for key in dict.fromkeys(k for row in rows for k in row):  # every (family, metric) the paper reports
            ratios = [row[key]["ratio"] if key in row else None for row in rows]
            entry = {
                "section": section,
                "family": key[0],
                "metric": key[1],
                "paper": next(row[key]["paper"] for row in rows if key in row),
                "ratio": ratios,
            }
            out["ratios"].append(entry)
            if ratios[-1] is not None and ratios[-1] > FACTOR:
                out["extrapolation"].append(
                    {**entry, **extrapolate(steps, [np.nan if r is None else r for r in ratios])}
                )
    if write:
        write_results(preset.name, robot.name, "training_history", out)
    return out
