"""What the training-history page says: the run's checkpoints, the paper's claims at each of them, the
extrapolation of the errors still above ``FACTOR`` × the paper's, and the intrinsic-dimension counts over the
checkpoints, as Markdown computed from ``results/<preset>/<robot>/training_history.json``
(:mod:`ikgeo.analysis.training_history`)."""

from __future__ import annotations

import json

from ikgeo._checks import check_int
from ikgeo.analysis.scorecard import FACTOR
from ikgeo.analysis.training_history import HORIZON, run_history_study
from ikgeo.constraints import FAMILIES
from ikgeo.paths import read_results, run_dir
from ikgeo.presets import get_preset
from ikgeo.report._format import markdown_table, word_list
from ikgeo.robots import ROBOTS, load_robot

__all__ = [
    "METRIC_NAMES",
    "check_parameters",
    "checkpoints_table",
    "claims_holding_sentence",
    "claims_table",
    "extrapolation_outputs",
    "extrapolation_paragraph",
    "extrapolation_table",
    "history_is_stale",
    "history_result",
    "id_outputs",
    "id_paragraph",
    "redraws_paragraphs",
    "trajectory_notes",
    "within_factor_sentence",
]

# an error's metric key → (its name in the page's tables, the unit its paper value is printed with)
METRIC_NAMES = {"pos_mm": ("position", " mm"), "orn_deg": ("orientation", "°")}


def check_parameters(robot: str, preset: str, rerun: object, seed: object, study_parameters: object) -> None:
    """Raise ValueError for an unknown ``robot`` or ``preset``, a ``rerun`` other than True/False, a ``seed`` that
    is not an integer ≥ 0, or ``study_parameters`` that is not a dict (checked before anything is read)."""
    load_robot(robot)
    get_preset(preset)
    if not isinstance(rerun, bool):
        raise ValueError(f"rerun must be True or False, got {rerun!r}")
    check_int(seed, "seed", 0)
    if not isinstance(study_parameters, dict):
        raise ValueError(f"study_parameters must be a dict, got {study_parameters!r}")


def history_is_stale(result: dict | None, robot: str, preset: str, seed: int, study_parameters: dict) -> bool:
    """Whether a kept ``training_history.json`` (None: missing) is not the one of the run's current checkpoint
    (its ``meta.json`` in :func:`ikgeo.paths.run_dir`), ``seed`` and ``study_parameters``."""
    meta_file = run_dir(robot, get_preset(preset)) / "meta.json"
    meta = json.loads(meta_file.read_text()) if meta_file.exists() else {}
    return result is None or (
        result["params"]["sha256"][-1] != meta.get("ema_sha256")
        or result["params"]["seed"] != seed
        or result["params"]["study_parameters"] != json.loads(json.dumps(study_parameters))
    )


def history_result(robot: str, preset: str, *, rerun: bool, seed: int, study_parameters: dict) -> dict:
    """The page's ``training_history.json``: the kept one when it matches the run and parameters
    (:func:`history_is_stale`) and ``rerun`` is False, else :func:`run_history_study`'s (which measures only the
    checkpoints whose kept results do not match), after :func:`check_parameters`."""
    check_parameters(robot, preset, rerun, seed, study_parameters)
    result = read_results(preset, robot, "training_history")
    if rerun or history_is_stale(result, robot, preset, seed, study_parameters):
        result = run_history_study(robot, preset, seed=seed, study_parameters=study_parameters, progress=False)
    return result


def _label(result: dict) -> str:
    return ROBOTS[result["params"]["robot"]].label


def checkpoints_table(result: dict) -> str:
    """A Markdown table of the checkpoints: training step, the commit each was read from, training time to it."""
    p = result["params"]
    rows = [
        [f"{s:,}", f"`{c[:10]}`" if c else "working tree", f"{w / 3600:.1f} h" if w else "–"]
        for s, c, w in zip(p["steps"], p["commits"], p["wall_seconds"])
    ]
    return markdown_table(["training step", "read from commit", "training time to this step"], rows)


def trajectory_notes(result: dict) -> list[str]:
    """The sentence saying there is no trajectory when the history holds one checkpoint; empty otherwise."""
    if len(result["params"]["steps"]) < 2:
        return ["Only one checkpoint of this run is in the history, so there is no trajectory to show."]
    return []


def _claim_mark(v: dict) -> str:
    """One verdict as "passed/total" (or yes/no for a claim without a count), bold where the claim holds."""
    text = f"{v['passed']}/{v['total']}" if v["total"] is not None else ("yes" if v["holds"] else "no")
    return f"**{text}**" if v["holds"] else text


def claims_table(result: dict) -> str:
    """A Markdown table: one row per claim of the last checkpoint's verdicts, one column per checkpoint ("–"
    where a checkpoint has no verdict of that claim)."""
    steps = result["params"]["steps"]
    claims = list(dict.fromkeys(v["claim"] for v in result["verdicts"][-1]))
    grid = {(i, v["claim"]): v for i, vs in enumerate(result["verdicts"]) for v in vs}
    rows = [[c] + [_claim_mark(grid[(i, c)]) if (i, c) in grid else "–" for i in range(len(steps))] for c in claims]
    return markdown_table(["claim"] + [f"{s // 1000}k" for s in steps], rows)


def claims_holding_sentence(result: dict) -> str:
    """ "Claims holding on the <robot>: 6 of 9 → … at steps …": the count of holding claims per checkpoint."""
    steps = result["params"]["steps"]
    held = [sum(bool(v["holds"]) for v in vs) for vs in result["verdicts"]]
    return (
        f"Claims holding on the {_label(result)}: "
        + " → ".join(f"{h} of {len(vs)}" for h, vs in zip(held, result["verdicts"]))
        + " at steps "
        + ", ".join(f"{s:,}" for s in steps)
        + "."
    )


def _hours(seconds: float) -> str:
    """Training time still to spend: "≈ 52 min more" below 1.5 h, else "≈ 5 h more"."""
    return f"≈ {seconds / 60:.0f} min more" if seconds < 5400 else f"≈ {seconds / 3600:.0f} h more"


def _pace(result: dict) -> float | None:
    """The run's training time per step up to its last checkpoint (None without a recorded time)."""
    p = result["params"]
    return p["wall_seconds"][-1] / p["steps"][-1] if p["wall_seconds"][-1] else None


def _error_name(r: dict) -> str:
    """ "Plane + Orientation, orientation": the family and metric of one ratio row."""
    return f"{FAMILIES[r['family']].label}, {METRIC_NAMES[r['metric']][0]}"


def _goal_cell(r: dict, last_step: int) -> str:
    """Where one extrapolated error reaches ``FACTOR``: its step and multiple of the steps so far, or why not."""
    goal = r["steps_to_goal"]
    if goal is not None:
        return f"{goal / 1e3:,.0f}k ({goal / last_step:.1f}× the steps so far)"
    return "not falling" if (r["slope"] or 0) >= 0 else f"beyond {HORIZON:g}× the steps so far"


def extrapolation_table(result: dict) -> str:
    """A Markdown table, one row per error above ``FACTOR`` × the paper's at the last checkpoint: its ratio at
    each step, the fitted slope, the extrapolated step where it reaches ``FACTOR`` and the time to it at the run's
    pace."""
    last, pace = result["params"]["steps"][-1], _pace(result)
    rows = []
    for r in result["extrapolation"]:
        goal = r["steps_to_goal"]
        rows.append(
            [
                r["section"],
                _error_name(r),
                f"{r['paper']:g}{METRIC_NAMES[r['metric']][1]}",
                " → ".join("–" if x is None else f"{x:.2f}×" for x in r["ratio"]),
                "–" if r["slope"] is None else f"{r['slope']:.2f}",
                _goal_cell(r, last),
                "–" if goal is None or pace is None else _hours((goal - last) * pace),
            ]
        )
    return markdown_table(
        [
            "section",
            "error",
            "paper",
            "this run ÷ paper at each step",
            "slope",
            f"extrapolated {FACTOR:g}× at",
            "at this run's pace",
        ],
        rows,
    )


def extrapolation_paragraph(result: dict, preset: str) -> str:
    """The paragraph below :func:`extrapolation_table`: how many errors are above ``FACTOR``, when the last would
    reach it, the smallest addition (a whole cycle of the ``preset``'s restarts) that could show a gain, a
    ``low_t`` recipe change inside the trajectory, and the errors whose trend does not fall."""
    rows = result["extrapolation"]
    steps, pace, label = result["params"]["steps"], _pace(result), _label(result)
    plural = len(rows) > 1
    text = (
        f"{len(rows)} error{'s' if plural else ''} of the {label} {'are' if plural else 'is'} above "
        f"{FACTOR:g}× the paper's at step {steps[-1]:,}. "
    )
    reach = [r["steps_to_goal"] for r in rows if r["steps_to_goal"]]
    if reach:
        text += (
            f"Extrapolated, the last of them would come within {FACTOR:g}× at about {max(reach) / 1e3:,.0f}k "
            f"steps, {max(reach) / steps[-1]:.1f}× the training so far"
        )
        text += f", {_hours((max(reach) - steps[-1]) * pace)} on this machine at this size. " if pace else ". "
    train = get_preset(preset).train
    if train.restarts and pace:
        cycle = steps[-1] - train.restarts[-1][0]
        text += (
            f"These checkpoints are cycle ends, and a warm restart first raises the errors before its cycle ends "
            f"below the last one, so the smallest addition that could show such a gain is a whole cycle "
            f"({cycle:,} steps like the last one, {_hours(cycle * pace).removesuffix(' more')} here). "
        )
    low_t = train.low_t
    if low_t is not None and low_t[0] < steps[-1]:
        text += (
            f"The cycles from step {low_t[0]:,} on also drew a share {low_t[2]:g} of each batch's noise levels "
            f"from t < {low_t[1]} (`TrainConfig.low_t`, models/README.md), so the points from there on mix more "
            "steps with another recipe and the slope through them is not that of steps alone. "
        )
    flat = [
        f"{FAMILIES[r['family']].label} {METRIC_NAMES[r['metric']][0]} ({r['section']})"
        for r in rows
        if r["steps_to_goal"] is None and (r["slope"] or 0) >= 0
    ]
    if flat:
        text += "The trend does not fall for " + word_list(flat) + ", so more steps alone are not indicated there. "
    return text


def within_factor_sentence(result: dict) -> str:
    """The sentence for a run with no error above ``FACTOR`` × the paper's at its last checkpoint."""
    return (
        f"Every sample and interpolation error of the {_label(result)} is within {FACTOR:g}× of the paper's at "
        f"step {result['params']['steps'][-1]:,}; there is nothing to extrapolate."
    )


def extrapolation_outputs(result: dict, preset: str) -> list[str]:
    """The section's Markdown outputs: :func:`extrapolation_table` and :func:`extrapolation_paragraph` when an
    error is above ``FACTOR``, else :func:`within_factor_sentence` alone."""
    if result["extrapolation"]:
        return [extrapolation_table(result), extrapolation_paragraph(result, preset)]
    return [within_factor_sentence(result)]


def id_paragraph(result: dict) -> str:
    """Which families' Score-SVD† misses n − k at the last checkpoint, with their exact-target counts and medians
    over the checkpoints; or that it is exact on every family."""
    ids, p, label = result["intrinsic_dim"], result["params"], _label(result)
    wrong = [f for f, e in ids.items() if abs(e["score_svd_dagger"][-1] - e["analytic_id"]) >= 0.5]
    if not wrong:
        return (
            f"Score-SVD† at t = {p['t']} equals n − k on every family of the {label} at step "
            f"{p['steps'][-1]:,}; the figure shows from which checkpoint on."
        )
    parts = [
        f"{FAMILIES[f].label} (n − k = {ids[f]['analytic_id']}; exact on "
        + " → ".join(str(x) for x in ids[f]["exact_targets"])
        + f" of {ids[f]['targets']} targets, median "
        + " → ".join(f"{x:g}" for x in ids[f]["score_svd_dagger"])
        + ")"
        for f in wrong
    ]
    return (
        f"Score-SVD† at t = {p['t']} misses the analytic dimension on the {label} for "
        + word_list(parts)
        + ", over the same checkpoints. The median over targets is exact once more than half of the targets are; "
        "where the count of exact targets creeps up from checkpoint to checkpoint, more training is on the way to "
        "closing the miss, and where it stalls, it is not."
    )


def redraws_paragraphs(result: dict) -> list[str]:
    """The ID study's redraws: the families where not all are exact at the last checkpoint (their counts over
    the checkpoints), or that all are; empty when the study made no redraws."""
    ids = result["intrinsic_dim"]
    draws = next(iter(ids.values()))["spread_draws"]
    if not draws:
        return []
    margin = [f for f, e in ids.items() if e["exact_draws"][-1] < draws]
    if not margin:
        return [
            f"Every one of the ID study's {draws} redraws of each estimate (the ID page's spread) is exact "
            f"at step {result['params']['steps'][-1]:,}."
        ]
    return [
        f"The ID study also redraws each estimate {draws} times (new samples and perturbations; the ID page's "
        "spread). Not all of those redraws are exact at the last step on "
        + word_list(
            [
                f"{FAMILIES[f].label} (" + " → ".join(str(x) for x in ids[f]["exact_draws"]) + f" of {draws})"
                for f in margin
            ]
        )
        + ", over the checkpoints: a count that rises says training moves the family away from the margin, "
        "whatever the draw of the reported estimate."
    ]


def id_outputs(result: dict) -> list[str]:
    """The intrinsic-dimension outputs of the page: :func:`id_paragraph`, then :func:`redraws_paragraphs`."""
    return [id_paragraph(result), *redraws_paragraphs(result)]
