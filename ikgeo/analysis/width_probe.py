"""Would a wider network close the misses? A wider denoiser trained for the first cosine cycle of the preset's
schedule, measured the way the training-history pages measure each checkpoint of the preset's run, and set
beside that run; written to ``results/<preset>/<robot>/width_probe.json``.

The probe (:data:`ikgeo.presets.WIDTH_PROBES`) trains on the same training set, with the same seed and, step for
step, the same learning rate as the preset's run up to the end of its first cycle, whose checkpoint is in the
history; only the network is wider. Its checkpoint lives in ``models/<robot>-<preset>-w<width>/``.

Keys:

* ``params``: robot, preset, seed and ``study_parameters`` (the history's, used for the probe too), ``base_model`` and ``probe_model`` (model configs), ``base_parameters`` and
  ``probe_parameters``, ``base_steps`` (the history's checkpoints) and ``probe_steps``, ``base_compute`` and
  ``probe_compute`` (parameters × steps, a proxy for training work), ``probe_wall_seconds`` and
  ``probe_machine`` (the probe's training time and where it ran, from its ``meta.json``), ``probe_sha256`` (of its
  ``ema.pt``);
* ``ratios``: per error the paper reports (section, family, metric, ``paper``): ``base`` (this run ÷ paper at each
  of the history's steps) and ``probe`` (the probe's);
* ``intrinsic_dim.<family>``: ``analytic_id``, ``targets``, and ``exact_targets`` / ``score_svd_dagger`` for
  ``base`` (per history step) and ``probe``;
* ``verdicts``: ``base`` (per history step) and ``probe``, the scorecard's verdicts.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

__all__ = ["probe_dir", "probe_train_config", "run_width_probe", "train_probe"]


def _probe(preset):
    from ikgeo.presets import WIDTH_PROBES

    if preset.name not in WIDTH_PROBES:
        raise ValueError(f"preset must be one with a width probe: {sorted(WIDTH_PROBES)}, got {preset.name!r}")
    return WIDTH_PROBES[preset.name]


def probe_dir(robot: str, preset="cpu") -> Path:
    """``models/<robot>-<preset>-w<width>/`` (or under ``$IKGEO_MODELS``): the probe's run directory."""
    from ikgeo.diffusion.train import model_dir
    from ikgeo.presets import get_preset

    preset = get_preset(preset)
    return model_dir(robot, f"{preset.name}-w{_probe(preset).model.width}")


def probe_train_config(preset="cpu"):
    """The preset's :class:`~ikgeo.diffusion.train.TrainConfig` cut at the probe's ``steps``: identical learning
    rate at every step before that (the cut must fall at a cycle end, else ValueError)."""
    from ikgeo.presets import get_preset

    preset = get_preset(preset)
    return preset.train.cut_at(_probe(preset).steps)


def train_probe(robot, preset="cpu", *, resume: bool = True, device: str = "auto", progress: bool = True) -> Path:
    """Train (or continue) the probe of ``robot`` at ``preset``; returns its run directory."""
    from ikgeo.diffusion.train import train
    from ikgeo.presets import get_preset

    preset = get_preset(preset)
    probe = _probe(preset)
    name = robot if isinstance(robot, str) else robot.name
    return train(robot, preset, resume=resume, device=device, out_dir=probe_dir(name, preset), progress=progress,
                 model_config=probe.model, train_config=probe_train_config(preset),
                 identity_extra={"width_probe": asdict(probe.model)})


def _checkpoint(robot: str, preset):
    from ikgeo.analysis.training_history import Checkpoint

    run = probe_dir(robot, preset)
    meta_path = run / "meta.json"
    if not meta_path.exists():
        raise FileNotFoundError(f"no width probe at {run}; train it with: python -m ikgeo width-probe --robot "
                                f"{robot} --preset {preset.name}")
    meta = json.loads(meta_path.read_text())
    if meta["steps"] != _probe(preset).steps:
        raise ValueError(f"the width probe at {run} stopped at step {meta['steps']:,} of {_probe(preset).steps:,}; "
                         f"continue it with: python -m ikgeo width-probe --robot {robot} --preset {preset.name}")
    return Checkpoint(meta["steps"], None, run / "ema.pt", meta["ema_sha256"], meta["wall_seconds"]), meta


def run_width_probe(robot, preset="cpu", write: bool = True, progress: bool = True) -> dict:
    """Measure the trained probe with the training-history study, at the seed and study parameters the preset
    run's history was measured with (``results/<preset>/<robot>/training_history.json``, which must exist), and
    set the two side by side; see the module docstring for the keys."""
    from ikgeo.analysis.training_history import run_history_study
    from ikgeo.diffusion.train import model_dir
    from ikgeo.paths import read_results, write_results
    from ikgeo.presets import get_preset
    from ikgeo.robots import load_robot

    robot = load_robot(robot) if isinstance(robot, str) else robot
    preset = get_preset(preset)
    base = read_results(preset.name, robot.name, "training_history")
    if base is None:
        raise FileNotFoundError(f"results/{preset.name}/{robot.name}/training_history.json is missing; make it "
                                f"first with: python -m ikgeo history --robot {robot.name} --preset {preset.name}")
    seed, kw = base["params"]["seed"], base["params"]["study_parameters"]
    ck, meta = _checkpoint(robot.name, preset)
    probe = run_history_study(robot, preset, checkpoints=[ck], seed=seed, study_parameters=kw,
                              reuse_results=False, write=False, progress=progress)
    base_meta = json.loads((model_dir(robot.name, preset.name) / "meta.json").read_text())
    n_base, n_probe = base_meta["parameters"], meta["parameters"]
    probe_ratios = {(r["section"], r["family"], r["metric"]): r["ratio"][0] for r in probe["ratios"]}
    out = {"params": {"robot": robot.name, "preset": preset.name, "seed": seed, "study_parameters": kw,
                      "base_model": base_meta["model_config"], "probe_model": meta["model_config"],
                      "base_parameters": n_base, "probe_parameters": n_probe,
                      "base_steps": base["params"]["steps"], "probe_steps": ck.step,
                      "base_compute": [n_base * s for s in base["params"]["steps"]],
                      "probe_compute": n_probe * ck.step,
                      "probe_wall_seconds": meta["wall_seconds"], "probe_machine": meta["machine"],
                      "probe_sha256": ck.sha256},
           "ratios": [{**{k: r[k] for k in ("section", "family", "metric", "paper")}, "base": r["ratio"],
                       "probe": probe_ratios.get((r["section"], r["family"], r["metric"]))}
                      for r in base["ratios"]],
           "intrinsic_dim": {fam: {"analytic_id": e["analytic_id"], "targets": e["targets"],
                                   "exact_targets": {"base": e["exact_targets"],
                                                     "probe": probe["intrinsic_dim"][fam]["exact_targets"][0]},
                                   "score_svd_dagger": {"base": e["score_svd_dagger"],
                                                        "probe": probe["intrinsic_dim"][fam]["score_svd_dagger"][0]}}
                             for fam, e in base["intrinsic_dim"].items()},
           "verdicts": {"base": base["verdicts"], "probe": probe["verdicts"][0]}}
    if write:
        write_results(preset.name, robot.name, "width_probe", out)
    return out
