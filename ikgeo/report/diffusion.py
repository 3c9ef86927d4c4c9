"""What the trained-model page (``notebooks/diffusion.md``) says: the set-up paragraph, the sentences under the
learning curves, the sample-error table against the paper (this run's median, mean and 90th percentile, since the
paper does not state its statistic), where the paper's values lie among them, the comparison of medians, what the
training-target, exact and renoised starts show, and the per-row error table, all from ``diffusion.json``
(:mod:`ikgeo.analysis.diffusion_study`)."""

from __future__ import annotations

import json
import math

from ikgeo.analysis.scorecard import FACTOR
from ikgeo.constraints import FAMILIES
from ikgeo.paths import run_dir
from ikgeo.presets import get_preset
from ikgeo.reference import paper_values
from ikgeo.report._format import markdown_table, word_list
from ikgeo.robots import ROBOTS, load_robot

__all__ = [
    "causes_paragraph",
    "learning_curve_paragraphs",
    "paper_agreement_paragraph",
    "paper_errors",
    "paper_placement",
    "paper_statistic_paragraph",
    "roll_paragraphs",
    "row_error_table",
    "run_meta",
    "sample_error_table",
    "setup_paragraph",
]

_METRICS = ("pos_mm", "orn_deg")
_METRIC_LABELS = {"pos_mm": "position [mm]", "orn_deg": "orientation [°]"}
_STATISTICS = {"median": "median", "mean": "mean", "p90": "90th percentile"}  # this run's, beside the paper's


def paper_errors(robot: str) -> dict:
    """The paper's jointly-trained sample errors of ``robot``: family -> {pos_mm, orn_deg} (None where free or not
    reported), Table ``tab:size-sweep-compare``."""
    return {f: v["joint"] for f, v in paper_values("size_sweep_compare", robot).items()}


def run_meta(robot: str, preset: str) -> dict:
    """The ``meta.json`` of ``robot``'s run folder at ``preset`` (training wall time, machine, …); {} when absent."""
    meta_file = run_dir(robot, get_preset(preset)) / "meta.json"
    return json.loads(meta_file.read_text()) if meta_file.exists() else {}


def _schedule(result: dict, preset: str, robot: str) -> str:
    """The learning-rate schedule in words: the cosine cycles of ``result`` (or the constant rate) and the
    optional low-noise emphasis of the preset's training configuration."""
    cycles = result["cycles"]
    cfg = get_preset(preset)
    t = cfg.for_robot(robot).train
    schedule = (
        f"{len(cycles)} cosine cycle{'s' if len(cycles) > 1 else ''} starting at steps "
        + ", ".join(f"{s:,} (lr {lr:g})" for s, lr in cycles)
        if cycles
        else f"a {t.lr_schedule} lr of {t.lr:g}"
    )
    if t.low_t is not None:  # an optional low-noise emphasis (TrainConfig.low_t)
        start, t_max, share = t.low_t
        schedule += (
            f"; from step {start:,} on, each sample's noise level was drawn from U{{0…{t_max - 1}}} with "
            f"probability {share:g} and from U{{0…{cfg.diffusion.T - 1}}} otherwise, "
            f"where the ε objective of Ho et al. that the paper trains with draws it uniformly throughout "
            f"(models/README.md says why)"
        )
    return schedule


def setup_paragraph(result: dict, model: object, meta: dict) -> str:
    """The set-up paragraph: the denoiser of ``model`` (a :class:`ikgeo.diffusion.TrainedModel`: its size and
    parameter count), its training steps, batch and schedule, the wall time of ``meta`` (:func:`run_meta`) when
    recorded, and the schedule's last ᾱ."""
    robot, preset = result["params"]["robot"], result["params"]["preset"]
    m, t = model.denoiser.config, get_preset(preset).for_robot(robot).train
    n_par = sum(p.numel() for p in model.denoiser.parameters())
    wall = f" Training took {meta['wall_seconds'] / 3600:.1f} h on {meta['machine']}." if "wall_seconds" in meta else ""
    return (
        f"Denoiser: width {m.width}, {m.depth} residual blocks, {m.expansion}× inner width, embeddings {m.emb} "
        f"wide ({n_par / 1e6:.2f}M parameters; the paper's has 25.6M). Trained for {model.step:,} steps at batch "
        f"{t.batch} with {_schedule(result, preset, robot)}.{wall} The schedule ends at ᾱ_(T−1) = "
        f"{result['params']['alpha_bar_last']:.3f}."
    )


def _restart_paragraph(result: dict, paper: dict) -> str:
    """How the worst orientation family's held-out error moved over the cosine cycles: its value at the end of
    each cycle, how many warm restarts made the next evaluation worse, and whether each cycle ended lower."""
    curve, cycles, fams = result["learning_curve"], result["cycles"], result["families"]
    ends = [s for s in curve["steps"] if any(s == c for c, _ in cycles[1:])] + [curve["steps"][-1]]
    with_orn = [f for f in fams if curve["families"][f]["orn_deg"][-1] is not None]
    worst = max(with_orn, key=lambda f: curve["families"][f]["orn_deg"][-1] / (paper[f]["orn_deg"] or 1.0))
    orn = curve["families"][worst]["orn_deg"]
    vals = [orn[curve["steps"].index(s)] for s in ends]
    drops = [a - b for a, b in zip(vals, vals[1:])]
    after = [curve["steps"].index(s) + 1 for s in ends[:-1]]  # the first evaluation after each restart
    costs = sum(i < len(orn) and orn[i] > orn[i - 1] for i in after)
    trend = (
        "each cycle ended below the previous one"
        if all(d > 0 for d in drops)
        else f"{sum(d > 0 for d in drops)} of {len(drops)} cycles ended below the previous one"
    )
    if all(d > 0 for d in drops) and all(x >= y for x, y in zip(drops, drops[1:])):
        trend += ", by less each time"
    return (
        "The orientation families learn last. The one "
        + ("furthest from the paper" if paper[worst]["orn_deg"] else "with the largest orientation error")
        + f" at the end, {FAMILIES[worst].label}, stood at "
        + " → ".join(f"{v:.1f}°" for v in vals)
        + " at the end of each cycle (steps "
        + ", ".join(f"{s:,}" for s in ends)
        + f"). At {costs} of "
        f"{len(after)} warm restarts the first evaluation after it was worse than the one at the restart, and "
        f"{trend}."
    )


def learning_curve_paragraphs(result: dict, paper: dict) -> list[str]:
    """The text under the learning curves: the restart paragraph when evaluations were logged over several cosine
    cycles, a note when none were logged, nothing for one cycle (a list of zero or one paragraph)."""
    steps = result["learning_curve"]["steps"]
    if len(steps) and len(result["cycles"]) > 1:
        return [_restart_paragraph(result, paper)]
    return [] if len(steps) else ["No held-out evaluations were logged for this checkpoint."]


def paper_placement(run: dict, paper: float) -> tuple[str, str]:
    """Where the paper's value lies among this run's statistics (``run``: one held-out entry of ``diffusion.json``
    with ``median``, ``mean`` and ``p90``, all positive): ``(where, nearest)``, where "above all three", "below
    all three" or "between the <lower> and the <higher>" of the two that enclose it, and nearest the one closest
    to it in ratio (|log(paper ÷ statistic)| least), each statistic by its name in words."""
    order = sorted(_STATISTICS, key=lambda k: run[k])
    nearest = _STATISTICS[min(order, key=lambda k: abs(math.log(paper / run[k])))]
    if paper > run[order[-1]]:
        return "above all three", nearest
    if paper < run[order[0]]:
        return "below all three", nearest
    low = 0 if paper < run[order[1]] else 1
    return f"between the {_STATISTICS[order[low]]} and the {_STATISTICS[order[low + 1]]}", nearest


def _compared(result: dict, paper: dict) -> list[tuple[str, str, dict, float]]:
    """(family, metric, held-out entry, paper's value) for every error both this run and the paper report."""
    return [
        (f, metric, e["heldout"][metric], paper[f][metric])
        for f, e in result["families"].items()
        for metric in _METRICS
        if e["heldout"][metric] is not None and paper[f][metric] is not None
    ]


def sample_error_table(result: dict, paper: dict) -> str:
    """The held-out sample-error table: one row per family and error it constrains, with its intrinsic dimension,
    the paper's value ("–" where not reported), this run's median [95 % CI], mean and 90th percentile, the median
    ÷ the paper's value and where the paper's value lies among the three (:func:`paper_placement`)."""
    n = load_robot(result["params"]["robot"]).n
    rows = []
    for f, e in result["families"].items():
        for metric in _METRICS:
            d, p = e["heldout"][metric], paper[f][metric]
            if d is None:
                continue
            where, nearest = paper_placement(d, p) if p is not None else ("–", "")
            rows.append(
                [
                    FAMILIES[f].label,
                    f"{n - e['k']}",
                    _METRIC_LABELS[metric],
                    "–" if p is None else f"{p:g}",
                    f"{d['median']:.1f} [{d['ci_low']:.1f}, {d['ci_high']:.1f}]",
                    f"{d['mean']:.1f}",
                    f"{d['p90']:.1f}",
                    "–" if p is None else f"×{d['median'] / p:.2f}",
                    where + (f", nearest the {nearest}" if nearest else ""),
                ]
            )
    return markdown_table(
        [
            "constraint",
            "ID",
            "error",
            "paper",
            "median [95 % CI]",
            "mean",
            "90th percentile",
            "median ÷ paper",
            "the paper's value lies",
        ],
        rows,
    )


def paper_statistic_paragraph(result: dict, paper: dict) -> str:
    """That the paper does not state its table's statistic; how many of its values lie above, between and below
    this run's median, mean and 90th percentile (:func:`paper_placement`), and nearest which of them; and that the
    comparison below, like the scorecard's verdict, takes this run's median."""
    label = ROBOTS[result["params"]["robot"]].label
    placed = [paper_placement(d, p) for _, _, d, p in _compared(result, paper)]
    if not placed:
        return f"The paper reports no sample errors for the {label}."
    above = sum(w == "above all three" for w, _ in placed)
    below = sum(w == "below all three" for w, _ in placed)
    counts = [sum(n == name for _, n in placed) for name in _STATISTICS.values()]
    nearest = [f"{name} for {c}" for name, c in zip(_STATISTICS.values(), counts)]
    text = (
        "Table tab:size-sweep-compare does not state whether its values are medians, means or another statistic. "
        f"Of its {len(placed)} values for the {label}, {above} lie above this run's median, mean and 90th "
        f"percentile alike, {len(placed) - above - below} between two of them and {below} below all three. "
    )
    if above:
        text += "Where the paper's value lies above all three, this run's error is lower whichever of them it holds. "
    if below:
        text += "Where it lies below all three, this run's error is higher whichever of them it holds. "
    return (
        text + "In ratio, it lies nearest this run's " + word_list([f"{nearest[0]} of them", *nearest[1:]]) + ". The "
        "count below and the scorecard's verdict compare this run's median with the paper's value, so they treat "
        "the paper's values as medians."
    )


def paper_agreement_paragraph(result: dict, paper: dict) -> str:
    """How many held-out medians lie within ``FACTOR``× of the paper's, the misses named with their value and
    ratio, for which of them ``FACTOR``× the paper's value lies inside the 95 % interval, and the medians below
    1 / ``FACTOR`` of the paper's, named as differences to explain rather than agreement."""
    label = ROBOTS[result["params"]["robot"]].label
    compared = _compared(result, paper)
    misses, undecided, low = [], [], []
    for f, metric, d, p in compared:
        name = f"{FAMILIES[f].label} {'position' if metric == 'pos_mm' else 'orientation'}"
        if d["median"] < p / FACTOR:
            low.append(f"{name} ×{d['median'] / p:.2f}")
        if d["median"] <= FACTOR * p:
            continue
        misses.append(f"{name} ({d['median']:.1f}{' mm' if metric == 'pos_mm' else '°'}, {d['median'] / p:.2f}×)")
        if d["ci_low"] <= FACTOR * p:
            undecided.append(FAMILIES[f].label)
    n_vals = len(compared)
    if not n_vals:
        return f"The paper reports no sample errors for the {label}."
    if not misses:
        text = f"All {n_vals} medians of the {label} are within {FACTOR:g}× of the paper's."
    else:
        text = (
            f"{n_vals - len(misses)} of {n_vals} medians of the {label} are within {FACTOR:g}× of the paper's; "
            f"{len(misses)} are not: " + "; ".join(misses) + "."
        )
    if undecided:
        text += (
            " For " + ", ".join(sorted(set(undecided))) + f" {FACTOR:g}× the paper's value lies inside the 95 % "
            f"interval, so with this many targets the miss cannot be told apart from a value just within "
            f"{FACTOR:g}×."
        )
    if low:
        text += (
            f" {len(low)} of them lie below 1/{FACTOR:g} of the paper's (" + ", ".join(low) + "): an error that "
            "much lower than the paper's is a difference to explain, not agreement with it."
        )
    return text


def _ratios(result: dict, kind: str) -> dict:
    """(family, metric) -> median of the ``kind`` measurement ÷ the held-out median, over the quantities the
    family constrains."""
    out = {}
    for f, e in result["families"].items():
        for metric in _METRICS:
            if e["heldout"][metric] is not None:
                out[(f, metric)] = e[kind][metric]["median"] / e["heldout"][metric]["median"]
    return out


def _fit_sentences(tr: dict) -> str:
    """The range and median of the training-target ratios ``tr``, and whether the error is one of fit (median
    within 0.7–1.3) or differs between the splits."""
    median = sorted(tr.values())[len(tr) // 2]
    text = (
        f"Training targets against held-out targets: the error ratio ranges from {min(tr.values()):.2f} to "
        f"{max(tr.values()):.2f} (median {median:.2f}). "
    )
    return text + (
        "The model errs about as much on the targets it was trained on as on new ones, so its error is a "
        "matter of fit (network size and training steps), not of how many configurations it saw. "
        if 0.7 <= median <= 1.3
        else "The errors on training and held-out targets differ markedly; see the figure. "
    )


def _exact_start_sentence(result: dict, ex: dict) -> str:
    """The range of the exact-start ratios ``ex``: orientation (with the largest gain named) and position, or
    position alone where no family constrains the orientation."""
    fams = result["families"]
    orn_ex = {f: v for (f, mt), v in ex.items() if mt == "orn_deg"}
    if not orn_ex:
        return (
            f"Starting from the exact marginal changes the position errors by a factor of {min(ex.values()):.2f}–"
            f"{max(ex.values()):.2f}. "
        )
    best = min(orn_ex, key=orn_ex.get)
    pos = [v for (f, mt), v in ex.items() if mt == "pos_mm"]
    return (
        f"Starting from the exact marginal changes the orientation errors by a factor of "
        f"{min(orn_ex.values()):.2f}–{max(orn_ex.values()):.2f} (largest gain: {FAMILIES[best].label}, "
        f"{fams[best]['heldout']['orn_deg']['median']:.1f}° → {fams[best]['exact_start']['orn_deg']['median']:.1f}°) "
        f"and the position errors by {min(pos):.2f}–{max(pos):.2f}. "
    )


def _renoised_sentence(result: dict, ex: dict) -> str:
    """The median share of the exact start's gain the renoised start recovers (over the errors the exact start
    lowers by more than 10 %) and its orientation errors; '' when the exact start gains that much nowhere."""
    fams, rn = result["families"], _ratios(result, "renoised")
    gain = {key: (1 - rn[key]) / (1 - ex[key]) for key in ex if ex[key] < 0.9}
    if not gain:
        return ""
    orn = [
        f"{FAMILIES[f].label} {fams[f]['heldout']['orn_deg']['median']:.1f}° → "
        f"{fams[f]['renoised']['orn_deg']['median']:.1f}°"
        for f in fams
        if fams[f]["heldout"]["orn_deg"] is not None
    ]
    return (
        f" Without using the answer, the renoised start ({result['params']['renoise_passes']} passes) recovers "
        f"a median {100 * sorted(gain.values())[len(gain) // 2]:.0f} % of the exact start's gain, over the errors "
        f"where that gain exceeds 10 %; in orientation: " + ", ".join(orn) + "."
    )


def causes_paragraph(result: dict) -> str:
    """What holds the samples back: training against held-out targets, the exact start against N(0, I), and how
    much of the exact start's gain the renoised start recovers."""
    ex = _ratios(result, "exact_start")
    return (
        _fit_sentences(_ratios(result, "train"))
        + _exact_start_sentence(result, ex)
        + "A factor well below one means that part of this network's error comes from starting the chain where "
        "training never put x_(T−1). The paper's schedule, kept here for fidelity, has the same mismatch; how "
        "much of the paper's model's error it explains is not known." + _renoised_sentence(result, ex)
    )


def row_error_table(result: dict) -> str:
    """Per family the median held-out error along each residual row of h_c, *N(0, I) start (exact start)*."""
    rows = []
    for f, e in result["families"].items():
        parts = [f"{lab}: {v:.2f} ({e['exact_start']['rows'][lab]:.2f})" for lab, v in e["heldout"]["rows"].items()]
        rows.append([FAMILIES[f].label, ", ".join(parts)])
    return markdown_table(["constraint", "median error per row: N(0, I) start (exact start)"], rows)


def _start_drop(entry: dict, label: str) -> float:
    """How much the exact start lowers the median error along residual row ``label`` of one family's ``entry``."""
    return entry["heldout"]["rows"][label] - entry["exact_start"]["rows"][label]


def roll_paragraphs(result: dict) -> list[str]:
    """On the families that fix the whole orientation: on how many the roll about the flange axis (rot z*) is the
    largest rotation row, and on how many the exact start lowers it most (a list of zero or one paragraph)."""
    fams = result["families"]
    full = [f for f in fams if "rot z*" in fams[f]["heldout"]["rows"]]
    if not full:
        return []
    roll_first = [
        f
        for f in full
        if max(
            fams[f]["heldout"]["rows"], key=lambda lab: fams[f]["heldout"]["rows"][lab] if lab.startswith("rot") else -1
        )
        == "rot z*"
    ]
    roll_drop = [
        f
        for f in full
        if max(
            (lab for lab in fams[f]["heldout"]["rows"] if lab.startswith("rot")),
            key=lambda lab: _start_drop(fams[f], lab),
        )
        == "rot z*"
    ]
    return [
        f"On {len(roll_first)} of the {len(full)} families that fix the whole orientation, the largest rotation "
        "row is rot z*, the roll about the flange axis"
        + (f" ({', '.join(FAMILIES[f].label for f in roll_first)})" if roll_first else "")
        + f"; on {len(roll_drop)} of them the exact start lowers rot z* by more degrees than any other rotation "
        "row."
    ]
