"""The evidence the summary page (``notebooks/summary.md``) shows beside its verdicts where this run and the paper
part: the two levels of the paper's Fig. fig:error-svd-tmid-lineplots-main per condition, ν per condition
beside the paper's with the sentences on the contradiction and its likeliest cause, and the verdicts the
headline sets aside with the undertrained size-ablation cells behind them. Computed from the arms' results
files and the verdicts of :func:`ikgeo.analysis.scorecard.scorecard`; :mod:`ikgeo.report.summary` offers these
functions to the page."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ikgeo.analysis.nu_comparison import level_effect
from ikgeo.analysis.scorecard import (
    FACTOR,
    TO_EXPLAIN,
    UNTESTABLE,
    fig2_levels,
    nu_rows,
    undertrained_cells,
)
from ikgeo.analysis.size_ablation import UNDERTRAINED_RATIO
from ikgeo.constraints import FAMILIES
from ikgeo.reference import paper_reference
from ikgeo.report._format import markdown_table, word_list
from ikgeo.robots import ROBOTS

__all__ = [
    "dotted_line_note",
    "fig2_table",
    "nu_notes",
    "nu_table",
    "set_aside_notes",
    "t_bar_test",
    "undertrained_table",
]


def nu_table(interp_results: Sequence[dict | None], robots: Sequence[str]) -> str:
    """The evidence for the ν contradiction: one row per arm and condition (:func:`ikgeo.analysis.scorecard.nu_rows`)
    with t̄, ν_med beside the paper's (bold where outside the paper's per-condition range), and the two factors of
    ν = ρ ‖x_b − x_a‖: ρ_med and ν_med / ρ_med (the typical latent separation) beside the paper's, and ν_med at the
    lowest-error level beside the paper's level on the held-out targets; '' when no arm has an
    ``interpolation.json``."""
    lo, hi = paper_reference()["interpolation_statements"]["nu_range"]
    rows = []
    for robot, res in zip(robots, interp_results):
        if res is None:
            continue
        for r in nu_rows(res, robot):
            nu = f"{r['nu']:.2f}" if r["inside"] else f"**{r['nu']:.2f}**"
            rows.append(
                [
                    ROBOTS[robot].label,
                    FAMILIES[r["family"]].label,
                    str(r["t_bar"]),
                    f"{_num(r['paper_nu'], 2)} / {nu}",
                    f"{_num(r['paper_rho'], 3)} / {_num(r['rho'], 3)}",
                    f"{_num(r['paper_sep'], 2)} / {_num(r['sep'], 2)}",
                    _lowest_cell(r["lowest"]),
                ]
            )
    if not rows:
        return ""
    return markdown_table(
        [
            "arm",
            "condition",
            "t̄ here",
            f"ν_med: paper / here (range {lo:g}–{hi:g})",
            "ρ_med: paper / here",
            "ν_med / ρ_med: paper / here",
            "lowest-error t̄: ν_med at the paper's t̄ → there (held-out targets)",
        ],
        rows,
    )


def _lowest_cell(low: dict | None) -> str:
    """One condition's lowest-error comparison as "t̄: ν at the paper's level → ν there", "–" without one."""
    if low is None:
        return "–"
    return f"{low['t_bar']}: {low['table_nu']:.2f} → {low['nu']:.2f}"


def _num(v: float | None, digits: int) -> str:
    """``v`` to ``digits`` decimals, "–" for None."""
    return "–" if v is None else f"{v:.{digits}f}"


def nu_notes(interp_results: Sequence[dict | None], robots: Sequence[str]) -> list[str]:
    """The paragraphs on ν (Section sec:interpolation: per-condition ν_med in 0.03–1.45, median 0.82) at the
    paper's t̄, computed from the arms' results files: one sentence when ν agrees with the paper (no condition above
    the range, the median within ``FACTOR``×); else how many conditions lie above the range, the median over
    conditions against the paper's, and how much of the gap ρ_med and the latent separation ‖x_b − x_a‖ each carry.
    Then the test of the inversion level as its cause (:func:`t_bar_test`). Empty when no arm has an
    ``interpolation.json``."""
    st = paper_reference()["interpolation_statements"]
    lo, hi = st["nu_range"]
    rows = _nu_rows(interp_results, robots)
    if not rows:
        return []
    nu = float(np.median([r["nu"] for r in rows]))
    above = [r for r in rows if not r["inside"] and r["nu"] > hi]
    if not above and abs(np.log(nu / st["nu_pooled_median"])) <= np.log(FACTOR):
        return [
            f"At the paper's t̄, ν_med stays within the paper's per-condition range ({lo:g}–{hi:g}) on every "
            f"condition, and its median over them, {nu:.2f}, is within {FACTOR:g}× of the paper's "
            f"{st['nu_pooled_median']:g} (Section sec:interpolation).",
            *t_bar_test(rows),
        ]
    both = [r for r in rows if r["paper_rho"] and r["paper_sep"] and r["sep"] is not None]
    rho_x = float(np.median([r["rho"] / r["paper_rho"] for r in both]))
    sep_x = float(np.median([r["sep"] / r["paper_sep"] for r in both]))
    rho_low = sum(r["rho"] < r["paper_rho"] for r in both)
    sep_low = sum(r["sep"] < r["paper_sep"] for r in both)
    return [
        f"**This run contradicts the paper on ν.** The paper puts the per-condition median ν_med between {lo:g} and "
        f"{hi:g} rad per unit α, with a median of {st['nu_pooled_median']:g} over the conditions of both arms "
        f"(Section sec:interpolation). Here, at the paper's t̄, ν_med lies above {hi:g} on {len(above)} of "
        f"{len(rows)} conditions, and its median over them is {nu:.2f}, {nu / st['nu_pooled_median']:.1f}× the "
        "paper's. The table below sets each condition beside the paper's Table tab:sensitivity.",
        "Since ν = ρ ‖x_b − x_a‖ at every point of a path, the gap splits into two factors: over the conditions "
        f"(the median of the per-condition ratios), ρ_med is {rho_x:.2f}× the paper's, and ν_med / ρ_med, which "
        f"stands for the latent distance between the two endpoints, is {sep_x:.2f}× the paper's; ρ_med lies below "
        f"the paper's on {rho_low} and ν_med / ρ_med on {sep_low} of the {len(both)} conditions.",
        *t_bar_test(rows),
    ]


def _nu_rows(interp_results: Sequence[dict | None], robots: Sequence[str]) -> list[dict]:
    """:func:`ikgeo.analysis.scorecard.nu_rows` of every arm with an ``interpolation.json``, where ν is measured."""
    return [
        r
        for robot, res in zip(robots, interp_results)
        if res is not None
        for r in nu_rows(res, robot)
        if r["nu"] is not None
    ]


def t_bar_test(rows: Sequence[dict]) -> list[str]:
    """Whether the inversion level explains ν, from the lowest-error comparison the interpolation study keeps on
    its held-out targets (``lowest`` of :func:`ikgeo.analysis.scorecard.nu_rows`): on the conditions where the
    lowest-error level differs from the paper's, how ν_med, ‖x_b − x_a‖ and ρ_med change from the paper's level to
    the lowest-error one (medians over conditions of the per-condition ratios), and how many conditions lie above
    the paper's ν range at each level on the same targets."""
    hi = paper_reference()["interpolation_statements"]["nu_range"][1]
    effect = level_effect(rows)
    if effect is None:
        return [
            "These results were measured without the lowest-error comparison, so the inversion level is not "
            "tested as a cause of ν here."
        ]
    tested, differ = effect["tested"], effect["differ"]
    if not differ:
        return [
            f"On all {len(tested)} conditions the level of lowest decoded error is the paper's level itself, "
            "so the choice of t̄ cannot account for ν here."
        ]
    nu_x, sep_x, rho_x = (_num(effect["factors"][k], 2) for k in ("nu", "latent_distance", "rho"))
    higher = len(effect["larger"])
    above_table, above_low = effect["above"]["table"], effect["above"]["lowest"]
    levels = effect["levels"]
    out = [
        "Is the inversion level the cause? The interpolation study also picks the level of lowest decoded error "
        "(on targets it then does not report) and measures ν there on the other targets, beside the paper's level "
        f"on those same targets. The two levels differ on {len(differ)} of {len(tested)} conditions (lowest-error "
        f"levels {', '.join(map(str, levels))}). There, going from the paper's level to the lowest-error one "
        f"multiplies ν_med by {nu_x} (median over those conditions; higher on {higher} of {len(differ)}), the "
        f"latent separation ‖x_b − x_a‖ by {sep_x} and ρ_med by {rho_x}. On the held-out targets ν_med "
        f"lies above {hi:g} on {above_table} of {len(tested)} conditions at the paper's level and on {above_low} "
        "at the lowest-error level."
    ]
    if above_low > above_table:
        out.append(
            "So choosing t̄ by the lowest error raises ν, mostly through the latent separation: a deeper inversion "
            "carries the endpoints further into the Gaussian prior and further apart. "
            + (
                "At the paper's level ν lies within the paper's range, so the choice of t̄ accounts for the gap."
                if above_table == 0
                else f"The paper's rule narrows the gap but does not close it: {above_table} conditions stay above "
                "the range at the paper's level, so something besides t̄ (the factors above) remains."
            )
        )
    else:
        out.append(
            "So the choice of t̄ does not explain the gap: ν lies above the range at the paper's level at least as "
            f"often as at the lowest-error one, and the latent separation changes by only ×{sep_x} between "
            "them. The cause lies elsewhere, and these results do not isolate it."
        )
    return out


def fig2_table(id_results: Sequence[dict | None], interp_results: Sequence[dict | None], robots: Sequence[str]) -> str:
    """One row per arm and condition of the two levels Fig. fig:error-svd-tmid-lineplots-main says coincide
    (:func:`ikgeo.analysis.scorecard.fig2_levels`): where Score-SVD† leaves n − k, where the path error reaches its
    floor, the window of one t̄ grid step around the floor, whether they coincide, and the t̄ the study used; ''
    when no arm has both results files."""
    rows = []
    for robot, i, j in zip(robots, id_results, interp_results):
        if i is None or j is None:
            continue
        for r in fig2_levels(i, j):
            window = "–" if r["window"] is None else f"{r['window'][0]}–{r['window'][1]}"
            same = {True: "yes", False: "**no**", None: "–"}[r["coincide"]]
            rows.append(
                [
                    ROBOTS[robot].label,
                    FAMILIES[r["family"]].label,
                    "never (on the sweep)" if r["divergence"] is None else str(r["divergence"]),
                    _num(r["floor"], 0),
                    window,
                    same,
                    str(j["families"][r["family"]]["t_bar"]),
                ]
            )
    if not rows:
        return ""
    return markdown_table(
        [
            "arm",
            "condition",
            "Score-SVD† leaves n − k at t",
            "error floor from t̄",
            "one grid step around it",
            "coincide",
            "t̄ used here",
        ],
        rows,
    )


def dotted_line_note() -> str:
    """What the paper gives of its Fig. fig:error-svd-tmid-lineplots-main dotted-line levels (``paper.yaml``)."""
    levels = paper_reference()["interpolation_statements"]["dotted_line_t_bar"]
    if levels is None:
        return (
            "The paper gives the level of its dotted lines nowhere in its text, tables or captions, and the "
            "figure's image is not part of its source, so only the coincidence can be compared here, not the "
            "levels themselves."
        )
    return "The paper's dotted lines: " + ", ".join(f"{k} at t̄ = {v}" for k, v in levels.items()) + "."


def undertrained_table(ablations: Sequence[dict | None], robots: Sequence[str]) -> str:
    """One row per size-ablation family whose largest-N model has not learned it
    (:func:`ikgeo.analysis.scorecard.undertrained_cells`): its errors beside the jointly-trained model's and its
    orientation error as a fraction of a random rotation's; '' when there is none."""
    rows = []
    for robot, res in zip(robots, ablations):
        if res is None:
            continue
        for c in undertrained_cells(res):
            rows.append(
                [
                    ROBOTS[robot].label,
                    FAMILIES[c["family"]].label,
                    f"{c['size']:,}",
                    f"{_num(c['pos_mm'], 1)} / {_num(c['joint_pos_mm'], 1)}",
                    f"{_num(c['orn_deg'], 1)} / {_num(c['joint_orn_deg'], 1)}",
                    _num(c["orn_of_random"], 2),
                ]
            )
    if not rows:
        return ""
    return markdown_table(
        [
            "arm",
            "family",
            "largest N",
            "position mm: cell / joint model",
            "orientation °: cell / joint model",
            "orientation ÷ random rotation's",
        ],
        rows,
    )


def set_aside_notes(
    verdicts: list[dict], ablations: Sequence[dict | None], robots: Sequence[str], preset: str
) -> list[str]:
    """Why the headline leaves some verdicts out, in a list of paragraphs: the size-ablation verdicts resting on
    undertrained cells (``ablations``: each robot's ``size_ablation.json`` or None), and the sample-error verdicts
    with an error far below the paper's; empty when none is set aside."""
    out = []
    untestable = [v for v in verdicts if v.get("status") == UNTESTABLE.format(preset=preset)]
    cells = [c for res in ablations if res is not None for c in undertrained_cells(res)]
    rand = [c["orn_of_random"] for c in cells if c["orn_of_random"] is not None]
    if untestable:
        out.append(
            f"**Not testable at `{preset}`.** {len(untestable)} size-ablation verdicts rest on per-family models "
            "whose largest-N cell has not learned its family: an error more than "
            f"{UNDERTRAINED_RATIO:g}× the jointly-trained model's"
            + (
                f", and orientation errors {min(rand):.2f}–{max(rand):.2f} of the median angle to a uniformly "
                "random rotation (1 would be no better than guessing)"
                if rand
                else ""
            )
            + " (table below). What such cells show is the training budget, not the amount of data a "
            "family needs; in particular a family that has not learned its constraint at the largest N cannot "
            "support *low-codimension families reach low error with little data*. Their verdicts stay on the "
            "page but out of the headline."
        )
    explain = [v for v in verdicts if v.get("status") == TO_EXPLAIN]
    if explain:
        out.append(
            f"**Differences to explain.** On {word_list([ROBOTS[v['robot']].label for v in explain])} the DDIM "
            f"sample errors are within {FACTOR:g}× of the paper's, but some lie below 1/{FACTOR:g} of them, "
            "from a smaller network than the paper's, trained for fewer steps. A result that much better than the paper's is not "
            "counted as reproducing it. Three things weigh on the comparison: the paper's Table "
            "tab:size-sweep-compare does not say which statistic its errors are (the verdicts compare this run's "
            "medians; the trained-model pages give the mean and 90th percentile too, and the caveats above count "
            "the errors where the paper's value lies above all three), the paper reports the errors of its "
            '"valid samples" (Appendix app:samples) without saying which samples count as valid, and the '
            "two evaluations need not draw the same targets."
        )
    return out
