"""Training-set-size ablation (paper Appendix ``app:samples``): per-family models against N.

Every (robot, family, N) *cell* trains one denoiser on N configurations of one family,
drawn without replacement (seeded) from that family's rows of the training set, and
measures its DDIM samples on the family's held-out targets with the same procedure as the
jointly-trained model (median position mm and orientation degrees over all samples,
``ikgeo.diffusion.evaluate``). A cell lives in
``<cache>/ablation/<preset>/<robot>/<family>-N<N>-<key>/``: ``resume.pt`` while it
trains (a killed cell resumes from its last checkpoint), ``result.json`` when it is done
(a finished cell is skipped; its content hash is checked, and a damaged one is trained again). ``key`` hashes the ablation settings, so changed settings
never reuse a stale cell.

:func:`collect` gathers the cells of one robot into ``results/<preset>/<robot>/size_ablation.json``:

* ``params``: robot, preset, sizes, model and training settings, samples per target, seed;
* ``families.<family>``: ``analytic_id``, ``k``, ``sizes`` (list of N), ``pos_mm`` and
  ``orn_deg`` (lists over N; null where the family does not fix it), ``wall_s`` (per cell: its training time as
  ``meta.json`` records it, summed over the parts of a resumed cell, plus its evaluation),
  ``joint`` (``pos_mm``/``orn_deg`` of the jointly-trained model on the same targets, from
  ``samples.json``; null when that file is missing).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import asdict
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ikgeo import data
from ikgeo._checks import check_choice
from ikgeo.constraints import FAMILY_NAMES, get_family
from ikgeo.diffusion import load_model
from ikgeo.diffusion.evaluate import sample_targets, target_errors
from ikgeo.diffusion.train import train
from ikgeo.paths import cache_dir, read_results, read_sealed_json, results_dir, write_results, write_sealed_json
from ikgeo.presets import ABLATIONS, content_hash, get_preset
from ikgeo.robots import ROBOTS, load_robot

__all__ = ["Cell", "cells", "run_cell", "run_sweep", "collect", "section_results", "cell_dir", "findings", "EXECUTORS"]

EXECUTORS = ("local", "slurm")


class Cell(NamedTuple):
    """One per-family model of the sweep."""

    robot: str
    family: str
    size: int
    preset: str


def _settings(preset_name: str):
    preset = get_preset(preset_name)
    return preset, ABLATIONS[preset.name], content_hash(ABLATIONS[preset.name])


def cell_dir(cell: Cell) -> Path:
    """Where a cell's checkpoint and result live (under ``$IKGEO_CACHE``, default ``.cache/ikgeo``)."""
    _, _, key = _settings(cell.preset)
    return cache_dir() / "ablation" / cell.preset / cell.robot / f"{cell.family}-N{cell.size}-{key}"


def cells(
    robots: Iterable[str],
    preset: str = "cpu",
    families: Iterable[str] = FAMILY_NAMES,
    sizes: Iterable[int] | None = None,
) -> list[Cell]:
    """Every cell of the sweep, largest N first (the slowest cells start early)."""
    _, abl, _ = _settings(preset)
    sizes = tuple(sizes or abl.sizes)
    for s in sizes:
        if isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 1:
            raise ValueError(f"sizes must be positive integers, got {s!r}")
    robots = [check_choice(r, list(ROBOTS), "robot") for r in robots]
    families = [check_choice(f, list(FAMILY_NAMES), "family") for f in families]
    return [Cell(r, f, int(n), preset) for n in sorted(sizes, reverse=True) for r in robots for f in families]


def _subset(ds: data.Dataset, family: str, size: int, seed: int):
    """The rows of one family, N of them drawn without replacement (seeded)."""
    from types import SimpleNamespace

    rows = np.flatnonzero(ds.family == FAMILY_NAMES.index(family))
    if size > len(rows):
        raise ValueError(f"size N={size} exceeds the {len(rows)} training configurations of {family!r}")
    pick = np.sort(np.random.default_rng([seed, FAMILY_NAMES.index(family), size]).choice(rows, size, replace=False))
    return SimpleNamespace(q=ds.q[pick], condition=ds.condition[pick], family=ds.family[pick])


def run_cell(cell: Cell, threads: int | None = 1, progress: bool = False) -> dict:
    """Train and evaluate one cell (or read its finished result); returns the result dict."""
    import time

    import torch

    cell = Cell(*cell)
    out = cell_dir(cell)
    done = out / "result.json"
    finished = read_sealed_json(done, "size-ablation cell")
    if finished is not None:
        return finished
    if threads:
        torch.set_num_threads(threads)
    preset, abl, key = _settings(cell.preset)
    robot = load_robot(cell.robot)
    ds = _subset(data.build(robot, preset, "train", progress=False), cell.family, cell.size, abl.seed)
    out.mkdir(parents=True, exist_ok=True)
    train(
        robot,
        preset,
        resume=(out / "resume.pt").exists(),  # a killed cell continues; a damaged finished one trains again
        device="auto",
        out_dir=out,
        progress=progress,
        dataset=ds,
        model_config=abl.model,
        train_config=abl.train,
        identity_extra={"ablation": key, "family": cell.family, "size": cell.size},
    )
    trained_s = json.loads((out / "meta.json").read_text())["wall_seconds"]  # every part, across resumes
    t0 = time.perf_counter()
    tm = load_model(robot, preset, path=out / "ema.pt")  # evaluation on the CPU
    ev = data.build(robot, preset, "eval", progress=False)
    tids = ev.family_targets(cell.family)
    q = sample_targets(
        tm.denoiser, tm.normalizer, tm.schedule, ev.target_condition[tids], abl.samples_per_target, abl.seed
    )
    pos, orn = target_errors(robot, ev, tids, q)
    result = {
        "robot": cell.robot,
        "family": cell.family,
        "size": cell.size,
        "preset": cell.preset,
        "key": key,
        "pos_mm": None if np.isnan(pos).all() else float(np.median(pos)),
        "orn_deg": None if np.isnan(orn).all() else float(np.median(orn)),
        "samples": int(len(pos)),
        "targets": int(len(tids)),
        "steps": abl.train.steps,
        "wall_s": round(trained_s + time.perf_counter() - t0, 1),
    }
    write_sealed_json(done, result)
    (out / "resume.pt").unlink(missing_ok=True)  # the finished cell needs only ema.pt and result.json
    return result


def run_sweep(
    todo: list[Cell],
    executor: str = "local",
    jobs: int = 2,
    progress: bool = True,
    slurm_folder: str | Path = "slurm_logs",
    slurm_params: dict | None = None,
) -> list[dict]:
    """Run every unfinished cell; finished ones are read back. Returns the results in ``todo`` order.

    ``local``: ``jobs`` processes on this machine (one torch thread each). ``slurm``: one
    submitit job per cell (``slurm_params`` go to ``executor.update_parameters``, e.g.
    ``{"slurm_partition": "gpu", "timeout_min": 600, "gpus_per_node": 1}``).
    """
    from tqdm.auto import tqdm

    check_choice(executor, list(EXECUTORS), "executor")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be a positive integer, got {jobs!r}")
    results: dict[Cell, dict] = {}
    pending = []
    for c in todo:
        finished = read_sealed_json(cell_dir(c) / "result.json", "size-ablation cell")
        if finished is not None:
            results[c] = finished
        else:
            pending.append(c)
    bar = tqdm(total=len(todo), initial=len(results), desc="size ablation", unit="cell", disable=not progress)
    if executor == "slurm":
        import submitit

        ex = submitit.AutoExecutor(folder=str(slurm_folder))
        ex.update_parameters(**(slurm_params or {"timeout_min": 24 * 60}))
        futures = {ex.submit(run_cell, c, None): c for c in pending}
        for fut, c in futures.items():
            results[c] = fut.result()
            bar.set_postfix_str(repr(c))
            bar.update(1)
    else:
        from concurrent.futures import ProcessPoolExecutor, as_completed
        from multiprocessing import get_context

        with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn")) as pool:
            futures = {pool.submit(run_cell, c, 1): c for c in pending}
            for fut in as_completed(futures):
                c = futures[fut]
                results[c] = fut.result()
                bar.set_postfix_str(f"{c.robot} {c.family} N={c.size}: {results[c]['wall_s']:.0f}s")
                bar.update(1)
    bar.close()
    return [results[c] for c in todo]


def collect(robot: str, preset: str = "cpu", write: bool = True) -> dict:
    """Gather the finished cells of ``robot`` into the section's results (see the module docstring)."""
    rob = load_robot(robot)
    _, abl, key = _settings(preset)
    samples_file = results_dir(preset, rob.name) / "samples.json"
    joint = json.loads(samples_file.read_text())["families"] if samples_file.exists() else None
    fams = {}
    for fam in FAMILY_NAMES:
        rows = []
        for n in sorted(abl.sizes):
            row = read_sealed_json(cell_dir(Cell(rob.name, fam, n, preset)) / "result.json", "size-ablation cell")
            if row is None:
                raise FileNotFoundError(
                    f"cell {rob.name} {fam} N={n} has not run (or its result is damaged); run: "
                    f"python -m ikgeo ablation --preset {preset} --robot {rob.name}"
                )
            rows.append(row)
        k = get_family(fam).k
        fams[fam] = {
            "analytic_id": rob.n - k,
            "k": k,
            "sizes": [r["size"] for r in rows],
            "pos_mm": [r["pos_mm"] for r in rows],
            "orn_deg": [r["orn_deg"] for r in rows],
            "wall_s": [r["wall_s"] for r in rows],
            "joint": None if joint is None else {m: joint[fam].get(m) for m in ("pos_mm", "orn_deg")},
        }
    result = {
        "params": {
            "robot": rob.name,
            "preset": preset,
            "key": key,
            "sizes": list(sorted(abl.sizes)),
            "model": asdict(abl.model),
            "train": asdict(abl.train),
            "samples_per_target": abl.samples_per_target,
            "seed": abl.seed,
        },
        "families": fams,
    }
    result = json.loads(json.dumps(result))  # JSON-native (tuples → lists): what is returned is what is written
    if write:
        write_results(preset, rob.name, "size_ablation", result)
    return result


def section_results(robot: str, preset: str = "cpu", rerun: bool = False, jobs: int = 2) -> dict:
    """The section's results of ``robot`` at ``preset``: ``results/<preset>/<robot>/size_ablation.json`` as it is,
    or, with ``rerun`` or without that file, the sweep's unfinished cells run on ``jobs`` local processes and
    gathered by :func:`collect` (which writes the file). Every parameter is checked before anything is read or run."""
    load_robot(robot)
    get_preset(preset)
    if not isinstance(rerun, bool):
        raise ValueError(f"rerun must be True or False, got {rerun!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be a positive integer, got {jobs!r}")
    stored = None if rerun else read_results(preset, robot, "size_ablation")
    if stored is not None:
        return stored
    run_sweep(cells([robot], preset), jobs=jobs, progress=False)
    return collect(robot, preset)


def _primary(entry: dict) -> str:
    """Position error where the family fixes position, orientation otherwise."""
    return "pos_mm" if any(v is not None for v in entry["pos_mm"]) else "orn_deg"


def _gain(entry: dict, metric: str | None = None) -> float:
    """Error at the smallest N over error at the largest N (> 1: more data helped)."""
    v = entry[metric or _primary(entry)]
    return float(v[0] / v[-1])


def findings(result: dict) -> list[dict]:
    """The paper's qualitative findings (Appendix ``app:samples``), each tested on one robot's results.

    Returns ``[{"claim", "holds" (bool), "evidence" (str), "undertrained" (families)}]``.
    ``undertrained`` lists the families the claim rests on whose largest per-family model is
    more than ``UNDERTRAINED_RATIO`` × the jointly-trained model's error on some metric: there
    the verdict measures the training budget rather than the data. The tests, on the primary
    error (position where fixed, else orientation), with gain = error(N_min)/error(N_max):
    low-codimension (k ≤ 2) families gain less than every k = 4 family; k = 4 families
    reach their lowest error at the largest N with gain ≥ 1.5; Franka SE(3) orientation
    gains no more than the low-codimension families; UR5 SE(3) position error at the
    smallest N is among the two largest; the jointly-trained model is below the largest
    per-family model on every error of every family.
    """
    fams = result["families"]
    robot = result["params"]["robot"]
    under = undertrained(result)
    low = {f: _gain(e) for f, e in fams.items() if e["k"] <= 2}
    high = {f: _gain(e) for f, e in fams.items() if e["k"] == 4}
    fmt = lambda d: ", ".join(f"{f} {g:.2f}×" for f, g in d.items())  # noqa: E731
    out = [
        {
            "claim": "low-codimension families reach low error with little data",
            "holds": max(low.values()) < min(high.values()),
            "evidence": f"gain from N_min to N_max: k ≤ 2: {fmt(low)}; k = 4: {fmt(high)}",
        },
        {
            "claim": "high-codimension families improve across the range",
            "holds": all(
                g >= 1.5 and np.argmin(fams[f][_primary(fams[f])]) == len(fams[f]["sizes"]) - 1 for f, g in high.items()
            ),
            "evidence": "; ".join(f"{f}: " + " → ".join(f"{v:.1f}" for v in fams[f][_primary(fams[f])]) for f in high),
        },
    ]
    if robot == "panda":
        g = _gain(fams["se3"], "orn_deg")
        out.append(
            {
                "claim": "Franka SE(3) behaves like a low-codimension family",
                "holds": g <= max(low.values()),
                "evidence": f"SE(3) orientation gain {g:.2f}× vs low-codimension gains {fmt(low)}",
            }
        )
    else:
        first = {f: e["pos_mm"][0] for f, e in fams.items() if e["pos_mm"][0] is not None}
        rank = sorted(first, key=first.get, reverse=True).index("se3") + 1
        out.append(
            {
                "claim": "UR5 SE(3) is the hardest condition",
                "holds": rank <= 2,
                "evidence": f"SE(3) position error at N_min {first['se3']:.1f} mm ranks {rank} of {len(first)}",
            }
        )
    worse = []
    for f, e in fams.items():
        if e["joint"] is None:
            continue
        for m in ("pos_mm", "orn_deg"):
            if e[m][-1] is not None and e["joint"][m] is not None and e["joint"][m] >= e[m][-1]:
                worse.append(f"{f} {m} (joint {e['joint'][m]:.1f} vs per-family {e[m][-1]:.1f})")
    have_joint = any(e["joint"] is not None for e in fams.values())
    out.append(
        {
            "claim": "the jointly-trained model beats the per-family models on every family",
            "holds": have_joint and not worse,
            "evidence": (
                "no samples.json of the jointly-trained model"
                if not have_joint
                else "joint lower everywhere"
                if not worse
                else "not lower on: " + "; ".join(worse)
            ),
        }
    )
    scopes = [set(low) | set(high), set(high), {"se3"} | (set(low) if robot == "panda" else set()), set(fams)]
    for claim, scope in zip(out, scopes):
        claim["undertrained"] = [f for f in fams if f in scope and f in under]
    return out


UNDERTRAINED_RATIO = 5.0


def undertrained(result: dict, ratio: float = UNDERTRAINED_RATIO) -> list[str]:
    """Families whose largest per-family model errs more than ``ratio`` × the jointly-trained model (any metric)."""
    out = []
    for f, e in result["families"].items():
        joint = e["joint"] or {}
        if any(e[m][-1] is not None and joint.get(m) and e[m][-1] > ratio * joint[m] for m in ("pos_mm", "orn_deg")):
            out.append(f)
    return out


def random_rotation_median_deg() -> float:
    """Median geodesic angle (°) between a fixed rotation and a uniformly random one.

    The angle θ of a Haar-random rotation has density (1 − cos θ)/π on [0, π]; the median
    solves (θ − sin θ)/π = 1/2.
    """
    from scipy.optimize import brentq

    return float(np.degrees(brentq(lambda th: (th - np.sin(th)) / np.pi - 0.5, 0.0, np.pi)))
