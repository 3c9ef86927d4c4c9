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

import argparse
import json
import sys
from dataclasses import asdict
from pathlib import Path

from ikgeo.analysis.training_history import committed_checkpoints, run_history_study
from ikgeo.diffusion.train import train
from ikgeo.paths import read_results, write_results
from ikgeo.presets import WIDTH_PROBES, get_preset
from ikgeo.report.width_probe import PROBE_SCRIPT, base_dir, is_robot_run, probe_dir, probe_settings
from ikgeo.robots import ROBOTS, load_robot


def probe_train_config(preset="cpu"):
    """The preset's :class:`~ikgeo.diffusion.train.TrainConfig` cut at the probe's ``steps``: identical learning
    rate at every step before that (the cut must fall at a cycle end, else ValueError)."""

    preset = get_preset(preset)
    return preset.train.cut_at(probe_settings(preset).steps)


def train_probe(
    robot, preset="cpu", *, resume: bool = True, device: str = "auto", steps: int | None = None, progress: bool = True
) -> Path:
    """Train (or continue) the probe of ``robot`` at ``preset``; returns its run directory. ``steps``: overrides
    the probe's total step count, as in :func:`ikgeo.diffusion.train.train` (default: the probe's ``steps``)."""

    preset = get_preset(preset)
    probe = probe_settings(preset)
    name = robot if isinstance(robot, str) else robot.name
    if is_robot_run(name, preset):
        raise ValueError(
            f"the {preset.name} width probe of {name} is that robot's run (ikgeo.presets.RobotRun); "
            f"train it with: python -m ikgeo train --robot {name} --preset {preset.name} --resume"
        )
    return train(
        robot,
        preset,
        resume=resume,
        device=device,
        steps=steps,
        out_dir=probe_dir(name, preset),
        progress=progress,
        model_config=probe.model,
        train_config=probe_train_config(preset),
        identity_extra={"width_probe": asdict(probe.model)},
    )


def _checkpoints(robot: str, preset):
    """The probe's checkpoints: its current one (which must be finished) and the cycle ends committed before it."""
    run = probe_dir(robot, preset)
    meta_path = run / "meta.json"
    if not meta_path.exists():
        raise FileNotFoundError(
            f"no width probe at {run}; train it with: {PROBE_SCRIPT} --robot {robot} --preset {preset.name}"
        )
    meta = json.loads(meta_path.read_text())
    if meta["steps"] != probe_settings(preset).steps:
        command = "python -m ikgeo train" if is_robot_run(robot, preset) else PROBE_SCRIPT
        raise ValueError(
            f"the width probe at {run} stopped at step {meta['steps']:,} of {probe_settings(preset).steps:,}; "
            f"continue it with: {command} --robot {robot} --preset {preset.name}"
        )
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
        raise FileNotFoundError(
            f"results/{preset.name}/{robot.name}/training_history.json is missing; make it "
            f"first with: python -m ikgeo history --robot {robot.name} --preset {preset.name}"
        )
    seed, kw = history["params"]["seed"], history["params"]["study_parameters"]
    cks, meta = _checkpoints(robot.name, preset)
    if is_robot_run(robot.name, preset):  # the history is the probe's; the base is the run it replaced
        if history["params"]["sha256"] != [ck.sha256 for ck in cks]:
            raise ValueError(
                f"results/{preset.name}/{robot.name}/training_history.json was not measured on the "
                f"checkpoints of {probe_dir(robot.name, preset)}; re-measure it with: python -m ikgeo "
                f"history --robot {robot.name} --preset {preset.name}"
            )
        probe = history
        base = run_history_study(
            robot,
            preset,
            checkpoints=committed_checkpoints(robot.name, preset, folder=base_dir(robot.name, preset)),
            seed=seed,
            study_parameters=kw,
            reuse_results=False,
            write=False,
            progress=progress,
        )
    else:
        base = history
        probe = run_history_study(
            robot,
            preset,
            checkpoints=cks,
            seed=seed,
            study_parameters=kw,
            reuse_results=False,
            write=False,
            progress=progress,
        )
    base_meta = json.loads((base_dir(robot.name, preset) / "meta.json").read_text())
    n_base, n_probe = base_meta["parameters"], meta["parameters"]
    probe_ratios = {(r["section"], r["family"], r["metric"]): r["ratio"] for r in probe["ratios"]}

    def side_by_side(fam, key):  # one ID count per checkpoint of each network
        return {"base": base["intrinsic_dim"][fam][key], "probe": probe["intrinsic_dim"][fam][key]}

    out = {
        "params": {
            "robot": robot.name,
            "preset": preset.name,
            "seed": seed,
            "study_parameters": kw,
            "base_model": base_meta["model_config"],
            "probe_model": meta["model_config"],
            "base_parameters": n_base,
            "probe_parameters": n_probe,
            "base_steps": base["params"]["steps"],
            "base_sha256": base["params"]["sha256"],
            "base_commits": base["params"]["commits"],
            "probe_steps": [ck.step for ck in cks],
            "base_compute": [n_base * s for s in base["params"]["steps"]],
            "probe_compute": [n_probe * ck.step for ck in cks],
            "probe_wall_seconds": [ck.wall_seconds for ck in cks],
            "probe_machine": meta["machine"],
            "probe_commits": [ck.commit for ck in cks],
            "probe_sha256": [ck.sha256 for ck in cks],
        },
        "ratios": [
            {
                **{k: r[k] for k in ("section", "family", "metric", "paper")},
                "base": r["ratio"],
                "probe": probe_ratios.get((r["section"], r["family"], r["metric"]), [None] * len(cks)),
            }
            for r in base["ratios"]
        ],
        "intrinsic_dim": {
            fam: {
                "analytic_id": e["analytic_id"],
                "targets": e["targets"],
                **{k: side_by_side(fam, k) for k in ("exact_targets", "score_svd_dagger")},
                "spread_draws": e["spread_draws"],
                "exact_draws": side_by_side(fam, "exact_draws"),
            }
            for fam, e in base["intrinsic_dim"].items()
        },
        "verdicts": {"base": base["verdicts"], "probe": probe["verdicts"]},
    }
    if write:
        write_results(preset.name, robot.name, "width_probe", out)
    return out


def main(argv=None) -> int:
    """Train (or continue) the width probe of one robot, measure it and write width_probe.json."""
    parser = argparse.ArgumentParser(prog=PROBE_SCRIPT, description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", choices=list(ROBOTS), required=True, help="which robot")
    parser.add_argument("--preset", choices=sorted(WIDTH_PROBES), default="cpu", help="whose probe (default: cpu)")
    parser.add_argument("--device", default="auto", help="auto (CUDA when present), cpu, or cuda[:i] (default: auto)")
    parser.add_argument("--threads", type=int, default=None, help="torch CPU threads (default: torch's)")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    args = parser.parse_args(argv)
    import torch  # deferred: --help answers without loading torch

    if args.threads:
        torch.set_num_threads(args.threads)
    meta = probe_dir(args.robot, args.preset) / "meta.json"
    try:
        if not meta.exists() or json.loads(meta.read_text())["steps"] < WIDTH_PROBES[args.preset].steps:
            train_probe(args.robot, args.preset, device=args.device, progress=not args.quiet)
        res = run_width_probe(args.robot, args.preset, progress=not args.quiet)
    except (ValueError, FileNotFoundError) as e:
        print(f"{PROBE_SCRIPT}: error: {e}", file=sys.stderr)
        return 2
    held = [
        f"{sum(bool(v['holds']) for v in vs)}/{len(vs)}" for side in ("base", "probe") for vs in res["verdicts"][side]
    ]
    print(f"{args.robot}: claims holding, run then probe, per checkpoint: " + " → ".join(held))
    print(f"written {Path('results') / args.preset / args.robot / 'width_probe.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
