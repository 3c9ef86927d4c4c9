"""The latent-interpolation study of one robot; writes ``results/<preset>/<robot>/interpolation.json``.

Keys:

* ``params``: robot, preset, ``t_bar`` (``"divergence"`` or the level given), t̄ grid, n_alpha, targets,
  sweep_targets, percentiles, seed, refine, ``lowest_error``, checkpoint step, and with the divergence rule
  ``t_bar_levels`` (family → the level read off the ID study, :func:`ikgeo.analysis.t_bar_rule.divergence_levels`;
  null where Score-SVD† never leaves n − k) and ``id_checkpoint_step`` / ``id_t`` (the ID study it was read from);
* ``families.<family>``: ``t_bar`` (the level of the table), ``divergence`` (the ID study's level, null where it
  has none), ``lin`` / ``sph`` → ``pos_mm`` / ``orn_deg`` → {``median``, ``ci_low``, ``ci_high``} (over every
  decoded configuration of every target, a 95 % bootstrap CI of the median that resamples targets:
  :func:`ikgeo.analysis.stats.median_ci`) or null where the family does not constrain it; ``rho_med``,
  ``nu_med``, ``latent_distance_med`` (median ‖x_b − x_a‖ of the endpoint pairs), ``tau_med``, ``tau_p5``,
  ``tau_rand``, ``delta_rel`` (null for k = n); ``by_percentile`` (lin and sph median errors per separation
  percentile); ``sweep`` (over the t̄ grid on the first ``sweep_targets`` targets: median lin error per t̄ and
  percentile, ``all`` the median per t̄, ``latent_distance`` the median ‖x_b − x_a‖ per t̄); ``example`` (one
  target's five decoded straight-line paths: joint angles ``q`` (P,A,n) rad, end-effector positions, errors);
  ``rho_alpha`` (median, 2.5 and 97.5 percentiles of ρ over pairs at each α); and with ``lowest_error``,
  ``lowest_error`` (below).

t̄ per condition: by default the paper's rule (:mod:`ikgeo.analysis.t_bar_rule`), the level at which this
checkpoint's Score-SVD† estimate leaves the analytic ID on the ID study's t sweep, read from the ID study's result
(``id_result``, by default ``intrinsic_dim.json`` of the same checkpoint). It is chosen without looking at an
interpolation error, so the table reports every target.

``lowest_error``: the level with the lowest median straight-line error (endpoints included) on the t̄ grid, which
is how a user without the paper's rule might choose. It is selected on the first ``sweep_targets`` targets and
reported on the others only, so that no number is reported on the targets that chose it: ``t_bar``,
``selection_targets``, ``report_targets``, ``lin`` (CIs as above), ``rho_med``, ``nu_med``,
``latent_distance_med``, and ``at_table_t_bar`` (the same quantities of the table's level on the same reported
targets, to compare like with like).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ikgeo import data
from ikgeo._checks import check_int
from ikgeo.analysis.interpolation import PERCENTILES, diagnostics, select_pairs
from ikgeo.analysis.stats import median_ci
from ikgeo.analysis.t_bar_rule import divergence_levels, table_levels
from ikgeo.config import Preset
from ikgeo.constraints import FAMILY_NAMES, Family, get_family
from ikgeo.diffusion import TrainedModel, model_for
from ikgeo.paths import read_results, write_results
from ikgeo.presets import get_preset
from ikgeo.robots import Robot, load_robot

__all__ = ["run_interpolation_study", "T_BAR_GRID"]

T_BAR_GRID = (5, 10, 20, 35, 50, 70, 99)


def _primary(fam: Family) -> str:
    """The error the t̄ choice and the sweep figure use: position, unless the family fixes none."""
    return "orn_deg" if not fam.position_axes else "pos_mm"


def _check_parameters(
    t_bar: int | str,
    T: int,
    n_alpha: int,
    targets: int | None,
    sweep_targets: int | None,
    sweep_alpha: int,
    seed: int,
    lowest_error: bool,
) -> None:
    """One ValueError naming the parameter and its valid values for any bad argument of the study."""
    if t_bar != "divergence":
        if isinstance(t_bar, str):
            raise ValueError(f"t_bar must be 'divergence' or an integer in 1…{T - 1}, got {t_bar!r}")
        check_int(t_bar, "t_bar", 1, T - 1)
    check_int(n_alpha, "n_alpha", 2)
    check_int(sweep_alpha, "sweep_alpha", 2)
    check_int(targets, "targets", 1, none=True)
    check_int(sweep_targets, "sweep_targets", 1, none=True)
    check_int(seed, "seed", 0)
    if lowest_error and targets is not None and (sweep_targets is None or sweep_targets >= targets):
        raise ValueError(
            f"sweep_targets must be smaller than targets ({targets}) when lowest_error is on: the lowest-error t̄ "
            f"is chosen on the first sweep_targets targets and reported on the others, got {sweep_targets!r}"
        )


def _id_result(preset: Preset, robot: Robot, step: int, id_result: dict | None) -> dict:
    """The ID study the divergence rule reads: ``id_result``, or this checkpoint's ``intrinsic_dim.json``."""
    if id_result is None:
        id_result = read_results(preset.name, robot.name, "intrinsic_dim")
        if id_result is None:
            raise FileNotFoundError(
                f"t_bar='divergence' reads the ID study, and results/{preset.name}/{robot.name}/intrinsic_dim.json "
                f"is missing: run it first (python -m ikgeo run --only intrinsic_dimension --robot {robot.name} "
                f"--preset {preset.name} --no-build), or give t_bar an integer level"
            )
    if id_result["params"]["checkpoint_step"] != step:
        raise ValueError(
            f"the ID study was measured at checkpoint step {id_result['params']['checkpoint_step']}, the model is at "
            f"step {step}: measure the ID study of this checkpoint first, or give t_bar an integer level"
        )
    return id_result


def _summary(runs: dict, seed: int) -> dict:
    """The table entries of one set of decoded straight-line paths (arrays over targets, pairs, α)."""
    G = runs["pos_mm"].shape[0]
    out = {"lin": {k: median_ci(runs[k].reshape(G, -1), seed) for k in ("pos_mm", "orn_deg")}}
    out["rho_med"], out["nu_med"] = float(np.median(runs["rho"])), float(np.median(runs["nu"]))
    out["latent_distance_med"] = float(np.median(runs["latent_distance"]))
    return out


def run_interpolation_study(
    robot: str | Robot,
    preset: str | Preset = "cpu",
    t_bar: int | str = "divergence",
    n_alpha: int = 21,
    targets: int | None = None,
    seed: int = 0,
    t_bar_grid: Sequence[int] = T_BAR_GRID,
    sweep_alpha: int = 7,
    sweep_targets: int | None = 10,
    refine: int = 0,
    lowest_error: bool = True,
    id_result: dict | None = None,
    model: TrainedModel | None = None,
    write: bool = True,
    progress: bool = True,
) -> dict:
    """Every number of the interpolation section for one robot (see the module docstring).

    ``t_bar``: ``"divergence"`` (the paper's rule, read off ``id_result``: an ID study's result of the same
    checkpoint, by default ``intrinsic_dim.json``) or one level 1…T−1 for every family. ``lowest_error``: add the
    lowest-error comparison (its level chosen on the first ``sweep_targets`` targets, reported on the others).
    ``model``: a :class:`ikgeo.diffusion.TrainedModel` to analyse instead of the preset's checkpoint
    (:func:`ikgeo.diffusion.model_for`; pass ``write=False`` to leave the preset's results file alone).
    """
    from tqdm.auto import tqdm

    robot = load_robot(robot) if isinstance(robot, str) else robot
    preset = get_preset(preset)
    T = preset.diffusion.T
    targets = preset.data.eval_targets if targets is None else targets
    _check_parameters(t_bar, T, n_alpha, targets, sweep_targets, sweep_alpha, seed, lowest_error)
    tm = model_for(robot, preset, model)
    rule = t_bar == "divergence"
    if rule:
        id_res = _id_result(preset, robot, tm.step, id_result)
        levels, t_table = divergence_levels(id_res), table_levels(id_res, T)
    ev = data.build(robot, preset, "eval", progress=progress)
    rng = np.random.default_rng(seed)
    grid = [g for g in t_bar_grid if g <= T - 1]
    result = {
        "params": {
            "robot": robot.name,
            "preset": preset.name,
            "t_bar": t_bar,
            "t_bar_grid": list(grid),
            "n_alpha": n_alpha,
            "targets": targets,
            "sweep_targets": sweep_targets,
            "percentiles": list(PERCENTILES),
            "seed": seed,
            "refine": refine,
            "lowest_error": lowest_error,
            "checkpoint_step": tm.step,
        },
        "families": {},
    }
    if rule:
        result["params"].update(
            t_bar_levels=levels, id_checkpoint_step=id_res["params"]["checkpoint_step"], id_t=id_res["params"]["t"]
        )
    for fam_name in tqdm(FAMILY_NAMES, desc=f"interpolation {robot.name}", disable=not progress):
        fam = get_family(fam_name)
        key = _primary(fam)
        tids = [t for t in ev.family_targets(fam_name)[:targets] if len(ev.solutions_of(t)) >= 2]
        chosen = {t: select_pairs(ev.solutions_of(t), rng=rng) for t in tids}
        constraints = [ev.constraint(t) for t in tids]
        pairs = np.stack([chosen[t][0] for t in tids])  # (G,P,2,n)
        conds = ev.target_condition[tids]  # (G,15)

        def run(tb: int, g: slice = slice(None), **kw) -> dict:  # this family's paths of targets g at t̄ = tb
            return diagnostics(tm, robot, constraints[g], pairs[g], conds[g], tb, refine=refine, **kw)  # noqa: B023

        # t̄ sweep (no derivatives, coarser α grid, the first sweep_targets targets in one batch per t̄)
        selection = slice(None, sweep_targets)
        sweep = {tb: run(tb, selection, n_alpha=sweep_alpha, derivatives=False) for tb in grid}
        medians = {tb: float(np.nanmedian(r[key])) for tb, r in sweep.items()}
        tb = t_table[fam_name] if rule else t_bar
        lin = run(tb, n_alpha=n_alpha)
        sph = run(tb, n_alpha=n_alpha, mode="slerp", derivatives=False)
        entry = {"t_bar": int(tb), "divergence": levels[fam_name] if rule else None, "analytic_id": robot.n - fam.k}
        for name, runs in (("lin", lin), ("sph", sph)):
            entry[name] = {k: median_ci(runs[k].reshape(len(tids), -1), seed) for k in ("pos_mm", "orn_deg")}
        rho, nu, tau = lin["rho"], lin["nu"], lin["tau"]
        entry["rho_med"], entry["nu_med"] = float(np.median(rho)), float(np.median(nu))
        entry["latent_distance_med"] = float(np.median(lin["latent_distance"]))
        if fam.k < robot.n:
            tau_rand = float(np.sqrt((robot.n - fam.k) / robot.n))
            entry.update(tau_med=float(np.nanmedian(tau)), tau_p5=float(np.nanpercentile(tau, 5)), tau_rand=tau_rand)
            entry["delta_rel"] = (entry["tau_med"] - tau_rand) / tau_rand
        else:
            entry.update(tau_med=None, tau_p5=None, tau_rand=0.0, delta_rel=None)
        entry["by_percentile"] = {
            name: {
                k: [
                    None if np.isnan(runs[k][:, i]).all() else float(np.nanmedian(runs[k][:, i]))
                    for i in range(len(PERCENTILES))
                ]
                for k in ("pos_mm", "orn_deg")
            }
            for name, runs in (("lin", lin), ("sph", sph))
        }
        entry["sweep"] = {
            "metric": key,
            "t_bar": list(grid),
            "median": [[float(np.nanmedian(sweep[g][key][:, i])) for i in range(len(PERCENTILES))] for g in grid],
            "all": medians,
            "latent_distance": [float(np.median(sweep[g]["latent_distance"])) for g in grid],
        }
        p_path, _ = robot.fk(lin["q"][0].reshape(-1, robot.n))
        entry["example"] = {
            "target": int(tids[0]),
            "q": lin["q"][0].tolist(),
            "ee_positions": p_path.reshape(len(PERCENTILES), n_alpha, 3).tolist(),
            "pos_mm": lin["pos_mm"][0].tolist(),
        }
        r = rho.reshape(-1, n_alpha)
        entry["rho_alpha"] = {
            "median": np.median(r, 0).tolist(),
            "p2_5": np.percentile(r, 2.5, 0).tolist(),
            "p97_5": np.percentile(r, 97.5, 0).tolist(),
        }
        if fam_name == "se3":
            widest = lin["q"][:, -1]  # the 100th-percentile pair of each target (targets, A, n)
            entry["widest_paths"] = widest[:4].tolist()
        held = slice(sweep_targets, None)
        if lowest_error and len(tids) > sweep_targets:
            best = min(medians, key=medians.get)
            at_table = {k: v[held] for k, v in lin.items()}
            chosen_runs = at_table if best == tb else run(best, held, n_alpha=n_alpha)
            entry["lowest_error"] = {
                "t_bar": int(best),
                "selection_targets": min(sweep_targets, len(tids)),
                "report_targets": len(tids) - sweep_targets,
                **_summary(chosen_runs, seed),
                "at_table_t_bar": _summary(at_table, seed),
            }
        result["families"][fam_name] = entry
    if write:
        write_results(preset.name, robot.name, "interpolation", result)
    return result
