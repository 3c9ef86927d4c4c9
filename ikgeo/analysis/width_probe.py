"""Would a wider network close the misses? A wider denoiser trained through the first cosine cycles of the
preset's schedule, measured at each cycle end the way the training-history pages measure each checkpoint of the
preset's run, and set beside that run; written to ``results/<preset>/<robot>/width_probe.json``.

The probe (:data:`ikgeo.presets.WIDTH_PROBES`) trains on the same training set, with the same seed and, step for
step, the same learning rate as the preset's run up to one of its cycle ends (``WidthProbe.steps``); only the
network is wider. Its checkpoint lives in ``models/<robot>-<preset>-w<width>/``, and like the run's, the
checkpoint of each earlier cycle end is read from that folder's git history.

The base is the run of the preset's own network, ``models/<robot>-<preset>/`` (:func:`base_dir`). A robot whose
run at the preset is the wider network (a :class:`ikgeo.presets.RobotRun`, as the Franka's at ``cpu``: the probe
was promoted) keeps that base: the study then compares the run the probe replaced with the robot's run, and its
checkpoints are trained with ``python -m ikgeo train``, not as a probe.

Keys:

* ``params``: robot, preset, seed and ``study_parameters`` (the history's, used for the probe too), ``base_model``
  and ``probe_model`` (model configs), ``base_parameters`` and ``probe_parameters``, ``base_steps``,
  ``base_sha256`` and ``base_commits`` (the base run's checkpoints: their steps, the sha256 of each ``ema.pt`` and
  the commit it was read from) and ``probe_steps`` (the probe's, ascending), ``base_compute`` and ``probe_compute`` (parameters ×
  steps at each checkpoint, a proxy for training work), ``probe_wall_seconds`` (the probe's training time up to
  each checkpoint, from its ``meta.json``), ``probe_machine`` (where its current checkpoint was trained),
  ``probe_commits`` (the commit each checkpoint was read from; null for the working tree's) and ``probe_sha256``
  (of each ``ema.pt``);
* ``ratios``: per error the paper reports (section, family, metric, ``paper``): ``base`` (this run ÷ paper at each
  of the history's steps) and ``probe`` (the probe's, at each of its steps);
* ``intrinsic_dim.<family>``: ``analytic_id``, ``targets``, ``spread_draws``, and ``exact_targets`` /
  ``score_svd_dagger`` / ``exact_draws`` (of the ID study's redraws, those exact) for ``base`` and ``probe`` (per
  step of each);
* ``verdicts``: ``base`` and ``probe`` (per step of each), the scorecard's verdicts.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ikgeo.analysis.training_history import committed_checkpoints, run_history_study
from ikgeo.diffusion.train import train
from ikgeo.paths import model_dir, read_results, run_dir, write_results
from ikgeo.presets import WIDTH_PROBES, get_preset
from ikgeo.robots import load_robot

__all__ = ["at_work", "base_dir", "is_robot_run", "probe_dir", "probe_train_config", "run_width_probe", "train_probe"]


def _probe(preset):

    if preset.name not in WIDTH_PROBES:
        raise ValueError(f"preset must be one with a width probe: {sorted(WIDTH_PROBES)}, got {preset.name!r}")
    return WIDTH_PROBES[preset.name]


def at_work(work: float, base_compute, values, log_values: bool = True) -> float:
    """The run's ``values`` (one per checkpoint, at training work ``base_compute``) read off at training work
    ``work``: interpolated in log(work), and in log(value) too when ``log_values`` (error ratios; counts: False)."""
    x = np.log(np.asarray(base_compute, dtype=float))
    y = np.asarray(values, dtype=float)
    out = np.interp(np.log(work), x, np.log(y) if log_values else y)
    return float(np.exp(out) if log_values else out)


def probe_dir(robot: str, preset="cpu") -> Path:
    """``models/<robot>-<preset>-w<width>/`` (or under ``$IKGEO_MODELS``): the probe's run directory."""
    preset = get_preset(preset)
    return model_dir(robot, f"{preset.name}-w{_probe(preset).model.width}")


def base_dir(robot: str, preset="cpu") -> Path:
    """``models/<robot>-<preset>/`` (or under ``$IKGEO_MODELS``): the run of the preset's own network, the probe's
    base (for most robots the robot's run; not for one whose :class:`ikgeo.presets.RobotRun` is the probe)."""

    return model_dir(robot, get_preset(preset).name)


def is_robot_run(robot: str, preset="cpu") -> bool:
    """Whether the probe of ``robot`` at ``preset`` is that robot's run (its folder is the run's folder)."""
    preset = get_preset(preset)
    return probe_dir(robot, preset) == run_dir(robot, preset)


def probe_train_config(preset="cpu"):
    """The preset's :class:`~ikgeo.diffusion.train.TrainConfig` cut at the probe's ``steps``: identical learning
    rate at every step before that (the cut must fall at a cycle end, else ValueError)."""

    preset = get_preset(preset)
    return preset.train.cut_at(_probe(preset).steps)


def train_probe(robot, preset="cpu", *, resume: bool = True, device: str = "auto", steps: int | None = None,
                progress: bool = True) -> Path:
    """Train (or continue) the probe of ``robot`` at ``preset``; returns its run directory. ``steps``: overrides
    the probe's total step count, as in :func:`ikgeo.diffusion.train.train` (default: the probe's ``steps``)."""

    preset = get_preset(preset)
    probe = _probe(preset)
    name = robot if isinstance(robot, str) else robot.name
    if is_robot_run(name, preset):
        raise ValueError(f"the {preset.name} width probe of {name} is that robot's run (ikgeo.presets.RobotRun); "
                         f"train it with: python -m ikgeo train --robot {name} --preset {preset.name} --resume")
    return train(robot, preset, resume=resume, device=device, steps=steps, out_dir=probe_dir(name, preset),
                 progress=progress, model_config=probe.model, train_config=probe_train_config(preset),
                 identity_extra={"width_probe": asdict(probe.model)})


def _checkpoints(robot: str, preset):
    """The probe's checkpoints: its current one (which must be finished) and the cycle ends committed before it."""
    run = probe_dir(robot, preset)
    meta_path = run / "meta.json"
    if not meta_path.exists():
        raise FileNotFoundError(f"no width probe at {run}; train it with: python -m ikgeo width-probe --robot "
                                f"{robot} --preset {preset.name}")
    meta = json.loads(meta_path.read_text())
    if meta["steps"] != _probe(preset).steps:
        command = "train" if is_robot_run(robot, preset) else "width-probe"
        raise ValueError(f"the width probe at {run} stopped at step {meta['steps']:,} of {_probe(preset).steps:,}; "
                         f"continue it with: python -m ikgeo {command} --robot {robot} --preset {preset.name}")
    return committed_checkpoints(robot, preset, folder=run), meta


def run_width_probe(robot, preset="cpu", write: bool = True, progress: bool = True) -> dict:
    """Measure every checkpoint of the trained probe (:func:`ikgeo.analysis.training_history.committed_checkpoints`
    of its folder: each cycle end it was committed at, and the current one) with the training-history study, at
    the seed and study parameters the robot run's history was measured with
    (``results/<preset>/<robot>/training_history.json``, which must exist), and set it beside the base run
    (:func:`base_dir`); see the module docstring for the keys. Where the probe is the robot's run, that history
    is the probe's and the base's checkpoints are measured instead (from their kept results, when kept)."""

    robot = load_robot(robot) if isinstance(robot, str) else robot
    preset = get_preset(preset)
    history = read_results(preset.name, robot.name, "training_history")
    if history is None:
        raise FileNotFoundError(f"results/{preset.name}/{robot.name}/training_history.json is missing; make it "
                                f"first with: python -m ikgeo history --robot {robot.name} --preset {preset.name}")
    seed, kw = history["params"]["seed"], history["params"]["study_parameters"]
    cks, meta = _checkpoints(robot.name, preset)
    if is_robot_run(robot.name, preset):  # the history is the probe's; the base is the run it replaced
        if history["params"]["sha256"] != [ck.sha256 for ck in cks]:
            raise ValueError(f"results/{preset.name}/{robot.name}/training_history.json was not measured on the "
                             f"checkpoints of {probe_dir(robot.name, preset)}; re-measure it with: python -m ikgeo "
                             f"history --robot {robot.name} --preset {preset.name}")
        probe = history
        base = run_history_study(robot, preset, checkpoints=committed_checkpoints(robot.name, preset,
                                                                                  folder=base_dir(robot.name, preset)),
                                 seed=seed, study_parameters=kw, reuse_results=False, write=False, progress=progress)
    else:
        base = history
        probe = run_history_study(robot, preset, checkpoints=cks, seed=seed, study_parameters=kw,
                                  reuse_results=False, write=False, progress=progress)
    base_meta = json.loads((base_dir(robot.name, preset) / "meta.json").read_text())
    n_base, n_probe = base_meta["parameters"], meta["parameters"]
    probe_ratios = {(r["section"], r["family"], r["metric"]): r["ratio"] for r in probe["ratios"]}

    def side_by_side(fam, key):  # one ID count per checkpoint of each network
        return {"base": base["intrinsic_dim"][fam][key], "probe": probe["intrinsic_dim"][fam][key]}

    out = {"params": {"robot": robot.name, "preset": preset.name, "seed": seed, "study_parameters": kw,
                      "base_model": base_meta["model_config"], "probe_model": meta["model_config"],
                      "base_parameters": n_base, "probe_parameters": n_probe,
                      "base_steps": base["params"]["steps"], "base_sha256": base["params"]["sha256"],
                      "base_commits": base["params"]["commits"], "probe_steps": [ck.step for ck in cks],
                      "base_compute": [n_base * s for s in base["params"]["steps"]],
                      "probe_compute": [n_probe * ck.step for ck in cks],
                      "probe_wall_seconds": [ck.wall_seconds for ck in cks], "probe_machine": meta["machine"],
                      "probe_commits": [ck.commit for ck in cks], "probe_sha256": [ck.sha256 for ck in cks]},
           "ratios": [{**{k: r[k] for k in ("section", "family", "metric", "paper")}, "base": r["ratio"],
                       "probe": probe_ratios.get((r["section"], r["family"], r["metric"]), [None] * len(cks))}
                      for r in base["ratios"]],
           "intrinsic_dim": {fam: {"analytic_id": e["analytic_id"], "targets": e["targets"],
                                   **{k: side_by_side(fam, k) for k in ("exact_targets", "score_svd_dagger")},
                                   "spread_draws": e["spread_draws"], "exact_draws": side_by_side(fam, "exact_draws")}
                             for fam, e in base["intrinsic_dim"].items()},
           "verdicts": {"base": base["verdicts"], "probe": probe["verdicts"]}}
    if write:
        write_results(preset.name, robot.name, "width_probe", out)
    return out
