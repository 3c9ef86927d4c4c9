"""What the summary page (``notebooks/summary.md``) says: the headline count of verdicts (those set aside named
apart), one table of verdicts per section with links to the pages that hold the evidence and one of the claims
over both arms, the conditions that miss, the Score-SVD† redraw note, the levels of the paper's Fig. 2
coincidence, where this run contradicts the paper on ν and why, the undertrained size-ablation cells, the
checkpoint-by-checkpoint counts of the training-history pages, and the inputs of its figures, all from the
verdicts of :func:`ikgeo.analysis.scorecard.scorecard` and the arms' results files. The evidence where this run
and the paper part (Fig. 2's levels, ν, the verdicts set aside) is computed in :mod:`ikgeo.report.summary_evidence`
and offered here under the same names."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

from ikgeo.analysis.scorecard import FACTOR, PAGES, TO_EXPLAIN, error_ratios
from ikgeo.constraints import FAMILIES
from ikgeo.paths import read_results
from ikgeo.report._format import markdown_table, verdict_mark, word_list
from ikgeo.report.summary_evidence import (
    dotted_line_note,
    fig2_table,
    nu_notes,
    nu_table,
    set_aside_notes,
    undertrained_table,
)
from ikgeo.robots import ROBOTS

__all__ = [
    "arms_with_both",
    "id_vs_interp_notes",
    "claims_table",
    "dotted_line_note",
    "fig2_table",
    "headline",
    "history_line",
    "misses_list",
    "nu_notes",
    "nu_table",
    "overview_notes",
    "paper_ratio_rows",
    "pooled_table",
    "redraw_notes",
    "results_of",
    "set_aside_notes",
    "training_history_list",
    "undertrained_table",
]


def results_of(preset: str, robots: Sequence[str], section: str) -> list[dict | None]:
    """``results/<preset>/<robot>/<section>.json`` of each robot, in order (None where the file is missing)."""
    return [read_results(preset, r, section) for r in robots]


def _counted(v: dict) -> bool:
    """Whether the headline counts ``v``: measured, and not set aside (its ``status`` empty)."""
    return v["holds"] is not None and not v.get("status")


def headline(verdicts: list[dict], robots: Sequence[str], preset: str) -> str:
    """The sentence counting the verdicts that were measured and are not set aside (a ``status``: not testable at
    the preset, or a difference to explain), how many of them hold, and how many are set aside and why."""
    counted = [v for v in verdicts if _counted(v)]
    held = sum(bool(v["holds"]) for v in counted)
    text = (
        f"Of the {len(counted)} verdicts on this page ({len(robots)} arm{'s' if len(robots) > 1 else ''}, "
        f"preset `{preset}`), **{held} hold** and {len(counted) - held} miss."
    )
    aside = Counter(v["status"] for v in verdicts if v["holds"] is not None and v.get("status"))
    if aside:
        parts = [f"{n} {'is' if n == 1 else 'are'} {_plural(s, n)}" for s, n in aside.items()]
        text += f" {sum(aside.values())} more are set aside and not counted: " + word_list(parts) + " (see below)."
    return text


def _plural(status: str, n: int) -> str:
    """A status after "n are": "a difference to explain" as "differences to explain" for n > 1; others as they
    are."""
    return status if n == 1 or status != TO_EXPLAIN else "differences to explain"


def _mark(v: dict) -> str:
    """One verdict's cell text: "✓ holds (…)" / "✗ **misses** (…)", or, for one set aside, its status and what the
    test found ("◇ not testable at `cpu` (the test: ✓ holds)")."""
    mark = verdict_mark(v, "✓ holds", "✗ **misses**")
    return f"◇ {v['status']} (the test: {mark})" if v.get("status") else mark


def _linked_mark(v: dict) -> str:
    """One verdict as :func:`_mark`, linked to the page of its section and arm."""
    return f"[{_mark(v)}]({PAGES[v['section']]}_{v['robot']}.ipynb)"


def claims_table(verdicts: list[dict], robots: Sequence[str], sections: Sequence[str]) -> str:
    """A Markdown table of the per-arm claims of ``sections``, one row per claim (in the verdicts' order) and one
    column per robot, each cell the linked verdict ("–" where the claim does not apply to the arm)."""
    chosen = [v for v in verdicts if v["section"] in sections and v["robot"] is not None]
    rows = []
    for claim in dict.fromkeys(v["claim"] for v in chosen):
        by_robot = {v["robot"]: v for v in chosen if v["claim"] == claim}
        rows.append([claim] + [_linked_mark(by_robot[r]) if r in by_robot else "–" for r in robots])
    return markdown_table(["claim (the test applied)"] + [ROBOTS[r].label for r in robots], rows)


def pooled_table(verdicts: list[dict], sections: Sequence[str]) -> str:
    """A Markdown table of the claims of ``sections`` about all conditions of both arms at once (the verdicts with
    ``robot`` None, :func:`ikgeo.analysis.scorecard.pooled_verdicts`): claim, verdict, and links to each pooled
    arm's page; '' when there is none."""
    rows = [
        [
            v["claim"],
            _mark(v),
            ", ".join(f"[{ROBOTS[r].label}]({PAGES[v['section']]}_{r}.ipynb)" for r in v["robots"]),
        ]
        for v in verdicts
        if v["section"] in sections and v["robot"] is None
    ]
    return markdown_table(["claim over both arms (the test applied)", "verdict", "evidence"], rows) if rows else ""


def misses_list(verdicts: list[dict], sections: Sequence[str]) -> str:
    """A Markdown list of the verdicts of ``sections`` that miss a condition, carry a caveat or are set aside, each
    naming the arm ("both arms" for a pooled claim), the claim, the conditions that miss (or "holds" /
    "misses"), the caveat and why it is set aside; a sentence when there is none."""
    lines = []
    for v in verdicts:
        if v["section"] in sections and (v["misses"] or v["caveat"] or v.get("status")):
            text = "; ".join(v["misses"]) if v["misses"] else ("holds" if v["holds"] else "misses")
            caveat = f" Caveat: {v['caveat']}." if v["caveat"] else ""
            aside = f" Set aside: {v['status']}." if v.get("status") else ""
            arm = "Both arms" if v["robot"] is None else ROBOTS[v["robot"]].label
            lines.append(f"* {arm}, *{v['claim']}*: {text}.{caveat}{aside}")
    return "\n".join(lines) or "Every condition meets every claim."


def redraw_notes(id_results: Sequence[dict | None], robots: Sequence[str]) -> list[str]:
    """The paragraph naming the conditions whose Score-SVD† lands on n − k in only some of the ID pages' redraws
    (``id_results``: each robot's ``intrinsic_dim.json`` or None), in a list; empty when every redraw is exact."""
    spread = []
    for r, res in zip(robots, id_results):
        if res is None:
            continue
        draws = res["params"].get("spread_draws", 0)
        margin = [
            f"{FAMILIES[f].label} in {e['seed_spread']['exact_draws']} of {draws}"
            for f, e in res["families"].items()
            if draws and e["seed_spread"]["exact_draws"] < draws
        ]
        if margin:
            spread.append(f"on the {ROBOTS[r].label}, {word_list(margin)}")
    if not spread:
        return []
    return [
        "Each ID page also redraws every Score-SVD† estimate with new samples and perturbations. Those redraws "
        "land on n − k " + "; ".join(spread) + ", and in all of them on every other condition. A condition exact "
        "in only some of the redraws can read otherwise with another seed, whichever way its verdict above went."
    ]


def overview_notes(id_results: Sequence[dict | None], interp_results: Sequence[dict | None]) -> list[str]:
    """Why the overview figure cannot be drawn, in a list: empty when every arm's ``intrinsic_dim.json`` and the
    last arm's ``interpolation.json`` (the one its panel (c) draws) are there."""
    if None in id_results or interp_results[-1] is None:
        return ["The intrinsic-dimension and interpolation results of every arm are needed for this figure."]
    return []


def arms_with_both(
    id_results: Sequence[dict | None], interp_results: Sequence[dict | None]
) -> tuple[list[dict], list[dict]]:
    """The ``intrinsic_dim.json`` and the ``interpolation.json`` results of the arms that have both, as two lists in
    the arms' order (both empty when no arm has)."""
    pairs = [(i, j) for i, j in zip(id_results, interp_results) if i is not None and j is not None]
    return [i for i, _ in pairs], [j for _, j in pairs]


def id_vs_interp_notes(id_results: Sequence[dict | None], interp_results: Sequence[dict | None]) -> list[str]:
    """Why the figure of the ID against the path error cannot be drawn, in a list: empty when some arm has both
    results files (:func:`arms_with_both`)."""
    if arms_with_both(id_results, interp_results)[0]:
        return []
    return ["No arm has both an intrinsic-dimension and an interpolation results file yet."]


def paper_ratio_rows(
    robots: Sequence[str], samples: Sequence[dict | None], interp_results: Sequence[dict | None]
) -> list[dict]:
    """This run's median errors over the paper's (:func:`ikgeo.analysis.scorecard.error_ratios`) for each robot's
    ``samples.json`` and then ``interpolation.json`` (``samples``, ``interp_results``: one per robot, None where
    missing), robot after robot."""
    rows = []
    for robot, sample_res, interp_res in zip(robots, samples, interp_results):
        for section, res in (("samples", sample_res), ("interpolation", interp_res)):
            if res is not None:
                rows += error_ratios(section, res, robot)
    return rows


def _held(verdicts: list[dict]) -> str:
    """ "h of n": how many of ``verdicts`` hold."""
    return f"{sum(bool(v['holds']) for v in verdicts)} of {len(verdicts)}"


def _extrapolation(history: dict) -> str:
    """The sentence on the errors still above ``FACTOR``× the paper's at the last checkpoint and the steps their
    log–log trends need to come within it; '' when there is none."""
    rows, steps = history["extrapolation"], history["params"]["steps"]
    if not rows:
        return ""
    reach = [r["steps_to_goal"] for r in rows if r["steps_to_goal"]]
    if reach:
        trend = (
            "; continuing each one's trend over the checkpoints (its fitted log–log slope) brings "
            + ("all of them" if len(reach) == len(rows) else f"{len(reach)} of them")
            + f" within {FACTOR:g}× by about {max(reach) / 1e3:,.0f}k steps "
            f"({max(reach) / steps[-1]:.1f}× this run's training)"
        )
    else:
        trend = "; on its present trend none of them comes within 2× in reach"
    return f" {len(rows)} error{'s are' if len(rows) > 1 else ' is'} still above {FACTOR:g}× the paper's" + trend + "."


def _width_probe(robot: str, history: dict, probe: dict | None) -> str:
    """The sentence on the width probe (``width_probe.json``): the wider network this run replaced, or the wider
    network trained beside this run and how many claims each holds; '' without a probe or when the probe is of
    another run."""
    if probe is None:
        return ""
    pp, steps = probe["params"], history["params"]["steps"]
    if pp["probe_sha256"] == history["params"]["sha256"]:  # the wider network is this run
        last = pp["base_steps"][-1]
        return (
            f" This run is a wider network ({pp['probe_model']['width']} wide, "
            f"{pp['probe_parameters'] / 1e6:.1f}M parameters) that replaced a {pp['base_model']['width']}-wide "
            f"run ({pp['base_parameters'] / 1e6:.2f}M), which held {_held(probe['verdicts']['base'][-1])} at its "
            f"last step, {last // 1000}k (see the [width comparison](training_history_{robot}.ipynb))."
        )
    if pp["base_steps"] == steps:
        last = pp["probe_steps"][-1]
        at = steps.index(last) if last in steps else None
        return (
            f" A wider network ({pp['probe_model']['width']} wide, {pp['probe_parameters'] / 1e6:.1f}M "
            f"parameters) trained for {last // 1000}k steps holds {_held(probe['verdicts']['probe'][-1])}"
            + (f", this run at the same step {_held(probe['verdicts']['base'][at])}" if at is not None else "")
            + f" (see the [width probe](training_history_{robot}.ipynb))."
        )
    return ""


def history_line(robot: str, history: dict, probe: dict | None) -> str:
    """One arm's list item: the claims holding at each checkpoint of ``history`` (``training_history.json``), the
    errors still above the paper's and their trend, and the width probe (``probe``: ``width_probe.json`` or
    None)."""
    steps = history["params"]["steps"]
    return (
        f"* [{ROBOTS[robot].label}](training_history_{robot}.ipynb): claims on samples, dimension and "
        f"interpolation holding at steps "
        + ", ".join(f"{s // 1000}k" for s in steps)
        + ": "
        + " → ".join(_held(vs) for vs in history["verdicts"])
        + "."
        + _extrapolation(history)
        + _width_probe(robot, history, probe)
    )


def training_history_list(
    robots: Sequence[str], histories: Sequence[dict | None], probes: Sequence[dict | None]
) -> str:
    """A Markdown list with :func:`history_line` for each robot that has a ``training_history.json`` (``histories``,
    ``probes``: one per robot, None where missing); a sentence when none has."""
    lines = [history_line(r, h, p) for r, h, p in zip(robots, histories, probes) if h is not None]
    return "\n".join(lines) if lines else "No training history has been measured for these arms."
