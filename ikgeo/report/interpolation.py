"""What the interpolation page says: its tables and sentences, computed from one arm's ``interpolation.json``
(:func:`ikgeo.analysis.interp_study.run_interpolation_study`): the rule behind each family's t̄, how clearly the
lowest-error level wins its sweep, the two levels compared on the held-out targets, the accuracy and sensitivity
tables against the paper's, and the section's claims."""

from __future__ import annotations

import numpy as np

from ikgeo.analysis.level_coincidence import t_bar_margins
from ikgeo.analysis.nu_comparison import comparison_rows, level_effect
from ikgeo.analysis.scorecard import FACTOR, RHO_GAP, error_ratios, interp_verdicts
from ikgeo.analysis.t_bar_rule import CLOSE
from ikgeo.constraints import FAMILIES
from ikgeo.paths import results_dir
from ikgeo.reference import paper_reference, paper_values
from ikgeo.report._format import markdown_table, median_versus, verdict_table, versus, word_list
from ikgeo.robots import ROBOTS

__all__ = [
    "rule_sentence",
    "t_bar_paragraphs",
    "levels_comparison_table",
    "levels_comparison_sentence",
    "accuracy_table",
    "accuracy_sentence",
    "sensitivity_table",
    "tangent_sentence",
    "missing_id_results",
    "claims_table",
]

_TIE = 0.02  # a runner-up t̄ whose sweep median is within this fraction of the lowest-error one's is a tie
_METRIC_NAMES = {"pos_mm": "position", "orn_deg": "orientation"}


def _label(family: str) -> str:
    return FAMILIES[family].label


def _margin(m: dict) -> str:
    return f"+{100 * m['margin']:.1f} %"


def _rule(result: dict) -> bool:
    """Whether the table's t̄ is the paper's rule (the divergence level), not one fixed level."""
    return result["params"]["t_bar"] == "divergence"


def _table_level(result: dict, family: str) -> str:
    """The table's t̄ of ``family`` as a cell: the level, marked where the ID estimate never departs (T − 1)."""
    e = result["families"][family]
    return f"{e['t_bar']} (T − 1)" if _rule(result) and e.get("divergence") is None else str(e["t_bar"])


def rule_sentence(result: dict) -> str:
    """The sentence saying where each family's t̄ comes from: the divergence rule read off the ID study (with the
    families where Score-SVD† never departs, which use T − 1), or a fixed level, so that there is no rule."""
    p = result["params"]
    if not _rule(result):
        return f"t̄ is fixed at {p['t_bar']} for every family, so there is no rule to apply."
    never = [f for f, e in result["families"].items() if e.get("divergence") is None]
    text = (
        f"Each family's t̄ is the first level of the ID study's t sweep (checkpoint step {p['id_checkpoint_step']}), "
        f"at or above its canonical t = {p['id_t']}, whose Score-SVD† median lies {CLOSE:g} or more from n − k."
    )
    if never:
        levels = word_list(f"{_label(f)} (t̄ = {result['families'][f]['t_bar']})" for f in never)
        text += f" Where the estimate stays at n − k to the end of the sweep the table uses T − 1: {levels}."
    return text


def _margins_table(result: dict, margins: list[dict]) -> str:
    rows = [
        [
            _label(m["family"]),
            _table_level(result, m["family"]),
            m["lowest_error"],
            m["runner_up"],
            _margin(m),
        ]
        for m in margins
        if m["margin"] is not None
    ]
    return markdown_table(
        ["constraint", "t̄ of the table", "lowest-error t̄", "runner-up", "runner-up's sweep median"], rows
    )


def _ties_sentence(margins: list[dict]) -> str:
    ties = [
        f"{_label(m['family'])} ({m['lowest_error']} over {m['runner_up']}, {_margin(m)})"
        for m in margins
        if m["margin"] is not None and m["margin"] < _TIE
    ]
    return (
        f"Within {100 * _TIE:g} %, i.e. ties: {word_list(ties)}."
        if ties
        else f"Every lowest-error level beats its runner-up by {100 * _TIE:g} % or more."
    )


def t_bar_paragraphs(result: dict) -> list[str]:
    """Where each family's t̄ comes from (:func:`rule_sentence`), then how clearly the sweep picks the
    lowest-error level (:func:`~ikgeo.analysis.level_coincidence.t_bar_margins`): the table of each family's table t̄,
    lowest-error t̄, runner-up and margin, and the sentence naming the ties; without a lowest-error comparison in
    the file, a sentence saying so in their place."""
    margins = t_bar_margins(result)
    if all(m["margin"] is None for m in margins):
        return [
            rule_sentence(result),
            "This results file has no lowest-error comparison, so there is no margin to weigh.",
        ]
    return [rule_sentence(result), _margins_table(result, margins), _ties_sentence(margins)]


def _compared(result: dict) -> dict[str, dict]:
    """family → its ``lowest_error`` entry, for the families that have one."""
    return {f: e["lowest_error"] for f, e in result["families"].items() if e.get("lowest_error")}


def _cell(pair: tuple[dict | None, dict | None]) -> str:
    """Two ``{median, ci_low, ci_high}`` entries (table level, lowest-error level) as "a [lo, hi] → b [lo, hi]"."""
    if pair[0] is None and pair[1] is None:
        return "–"
    return " → ".join("–" if x is None else f"{x['median']:.2f} [{x['ci_low']:.2f}, {x['ci_high']:.2f}]" for x in pair)


def _arrow(a: float | None, b: float | None, digits: int) -> str:
    return " → ".join("–" if x is None else f"{x:.{digits}f}" for x in (a, b))


def levels_comparison_table(result: dict) -> str:
    """Markdown table, one row per family with a lowest-error comparison, on its held-out report targets only:
    t̄, the median straight-line position and orientation errors with their CIs, ρ_med, ν_med and the median
    latent separation ‖x_b − x_a‖, each as *table's level → lowest-error level*; a sentence in its place where the
    file has no lowest-error comparison."""
    compared = _compared(result)
    if not compared:
        return "*This results file has no lowest-error comparison (the study ran with `lowest_error` off).*"
    rows = []
    for f, low in compared.items():
        tab = low["at_table_t_bar"]
        rows.append(
            [
                _label(f),
                low["report_targets"],
                f"{result['families'][f]['t_bar']} → {low['t_bar']}",
                _cell((tab["lin"]["pos_mm"], low["lin"]["pos_mm"])),
                _cell((tab["lin"]["orn_deg"], low["lin"]["orn_deg"])),
                _arrow(tab["rho_med"], low["rho_med"], 3),
                _arrow(tab["nu_med"], low["nu_med"], 2),
                _arrow(tab["latent_distance_med"], low["latent_distance_med"], 2),
            ]
        )
    return markdown_table(
        ["constraint", "targets", "t̄", "pos lin [mm]", "orn lin [°]", "ρ_med", "ν_med", "‖x_b − x_a‖ med"], rows
    )


def _labels(rows: list[dict]) -> str:
    """The families of ``rows`` (of :func:`ikgeo.analysis.nu_comparison.level_effect`) as a list in words."""
    return word_list(_label(r["family"]) for r in rows)


def levels_comparison_sentence(result: dict) -> str:
    """What the two levels' numbers on the held-out targets say about ν: on how many families whose levels differ
    ν_med is larger at the lowest-error level, on how many of those the latent separation is larger too, the
    median factors of ν_med, ‖x_b − x_a‖ and ρ_med from the table's level to the lowest-error one, and whether
    the change in ν follows the separation or ρ (ν = ‖x_b − x_a‖·ρ); then how many ν_med lie in the paper's
    per-condition range at each level, and which families lie outside it at both levels (where the level does not
    explain it) or at the lowest-error level only. Empty where the file has no lowest-error comparison."""
    effect = level_effect(comparison_rows(result))
    if effect is None:
        return ""
    parts = []
    if effect["same"]:
        parts.append(f"The two levels coincide on {_labels(effect['same'])}: one measurement, shown twice.")
    differ, larger = effect["differ"], effect["larger"]
    if differ:
        text = (
            f"Where the two levels differ, ν_med is larger at the lowest-error level on {len(larger)} of "
            f"{len(differ)} families"
        )
        text += f" ({_labels(larger)})" if larger else ""
        text += (
            f", and the median latent separation ‖x_b − x_a‖ is larger too on {len(effect['larger_separation'])} "
            "of those."
            if larger
            else "."
        )
        parts.append(text)
        nu_f, sep_f, rho_f = (effect["factors"][k] for k in ("nu", "latent_distance", "rho"))
        if None not in (nu_f, sep_f, rho_f):
            source = (
                "the latent separation more than the decoder's sensitivity ρ"
                if abs(np.log(sep_f)) >= abs(np.log(rho_f))
                else "the decoder's sensitivity ρ more than the latent separation"
            )
            parts.append(
                f"From the table's level to the lowest-error level ν_med changes by a median ×{nu_f:.2f}, the "
                f"separation by ×{sep_f:.2f} and ρ_med by ×{rho_f:.2f}: since ν = ‖x_b − x_a‖·ρ, the change in ν "
                f"follows {source}."
            )
    bounds = paper_reference()["interpolation_statements"]["nu_range"]
    pooled = paper_reference()["interpolation_statements"]["nu_pooled_median"]
    n, inside, med = len(effect["tested"]), effect["inside"], effect["median_nu"]
    parts.append(
        f"On these targets ν_med lies in the paper's per-condition range {bounds[0]:g}–{bounds[1]:g} on "
        f"{inside['table']} of {n} families at the table's level and on {inside['lowest']} of {n} at the "
        f"lowest-error level; its median over the families is {med['table']:.2f} at the table's level and "
        f"{med['lowest']:.2f} at the lowest-error level (the paper's over both arms: {pooled:g})."
    )
    both, only_low = effect["outside_both"], effect["outside_lowest_only"]
    if both:
        parts.append(
            f"{_labels(both)} {'lies' if len(both) == 1 else 'lie'} outside the range at both "
            "levels, so there the choice of level does not explain ν_med outside the paper's range."
        )
    if only_low:
        parts.append(
            f"{_labels(only_low)} {'lies' if len(only_low) == 1 else 'lie'} outside it at the lowest-error level only."
        )
    return " ".join(parts)


def accuracy_table(result: dict, robot: str) -> str:
    """Markdown table, one row per family: the table's t̄ (its header says which: where the ID estimate departs,
    or fixed) and the median position and orientation errors of the straight (lin) and great-circle (sph) paths
    with their CIs, beside the paper's (Table tab:interp-full)."""
    ref = paper_values("interpolation_errors", robot)
    rows = []
    for fam, e in result["families"].items():
        row = [_label(fam), _table_level(result, fam)]
        for metric in ("pos_mm", "orn_deg"):
            for path in ("lin", "sph"):
                paper = ref[fam][path].get(metric)  # [value, low, high] of Table tab:interp-full, or None
                row.append(median_versus(e[path][metric], None if paper is None else paper[0], digits=2))
        rows.append(row)
    level = "t̄ (ID departs)" if _rule(result) else "t̄ (fixed)"
    return markdown_table(["constraint", level, "pos lin [mm]", "pos sph [mm]", "orn lin [°]", "orn sph [°]"], rows)


def accuracy_sentence(result: dict, robot: str) -> str:
    """One sentence: how many straight-line medians are within :data:`~ikgeo.analysis.scorecard.FACTOR` of the
    paper's, the largest ratio, and the errors more than that factor below the paper's; or that the paper
    reports none for this arm."""
    ratios = error_ratios("interpolation", result, robot)
    if not ratios:
        return f"The paper reports no interpolation errors for the {ROBOTS[robot].label}."
    v = interp_verdicts(result, robot)[0]
    worst = max(ratios, key=lambda r: r["ratio"])
    below = [
        f"{_label(r['family'])} {_METRIC_NAMES[r['metric']]} ({1 / r['ratio']:.1f}× lower)"
        for r in ratios
        if r["ratio"] < 1 / FACTOR
    ]
    return (
        f"**{v['passed']} of {v['total']}** straight-line medians are at most {FACTOR:g}× the paper's; the "
        f"largest ratio is {worst['ratio']:.1f}× ({_label(worst['family'])}, {_METRIC_NAMES[worst['metric']]})."
        + (
            f" More than {FACTOR:g}× below the paper, i.e. smaller errors than it reports: {', '.join(below)}."
            if below
            else ""
        )
    )


def sensitivity_table(result: dict, robot: str) -> str:
    """Markdown table, one row per family: ρ_med, ν_med, τ_med, τ_p5 and Δ_rel as *paper / this run
    (difference)* (Table tab:interp-sensitivity), and τ_rand."""
    ref = paper_values("interpolation_sensitivity", robot)
    rows = []
    for fam, e in result["families"].items():
        p = ref[fam]
        rows.append(
            [
                _label(fam),
                versus(p["rho_med"], e["rho_med"], digits=3),
                versus(p["nu_med"], e["nu_med"], digits=2),
                versus(p["tau_med"], e["tau_med"], digits=3),
                versus(p["tau_p5"], e["tau_p5"], digits=3),
                f"{e['tau_rand']:.3f}",
                versus(p["delta_rel"], e["delta_rel"], digits=2),
            ]
        )
    return markdown_table(["constraint", "ρ_med", "ν_med", "τ_med", "τ_p5", "τ_rand", "Δ_rel"], rows)


def tangent_sentence(result: dict, robot: str) -> str:
    """On how many families with a tangent space τ_med exceeds τ_rand, and for each discrete condition (ID 0) how
    far its ρ_med lies below the other families', beside the same gap in the paper's Table tab:sensitivity (the
    :data:`~ikgeo.analysis.scorecard.RHO_GAP` the verdict asks for is this project's threshold: the paper states none)."""
    verdicts = interp_verdicts(result, robot)
    tau = verdicts[1]
    text = f"τ_med exceeds τ_rand on **{tau['passed']} of {tau['total']}** families with a tangent space."
    table = paper_values("interpolation_sensitivity", robot)
    discrete = [f for f, e in result["families"].items() if e["analytic_id"] == 0]
    for f, v in zip(discrete, verdicts[2:]):  # one verdict per discrete condition (isolated branches)
        others = [p["rho_med"] for g, p in table.items() if g != f and p["rho_med"]]
        ref = (table.get(f) or {}).get("rho_med")
        paper = (
            f"the paper's Table tab:sensitivity gives ×{min(others) / ref:.3g}"
            if ref and others
            else "the paper's table gives no gap there"
        )
        text += (
            f" Under the discrete condition ρ_med is {v['measured'].lstrip('×')}× below the smallest ρ_med of "
            f"the other families ({paper}; the verdict's {RHO_GAP:g}× is this project's threshold, the paper states "
            "none)."
        )
    return text


def missing_id_results(preset: str, robot: str) -> list[str]:
    """The note the page shows in place of the ID-versus-error figure when ``intrinsic_dim.json`` of ``robot`` at
    ``preset`` is missing; empty when it exists."""
    id_path = results_dir(preset, robot) / "intrinsic_dim.json"
    return [] if id_path.exists() else [f"*Run the intrinsic-dimension section first: `{id_path}` is missing.*"]


def claims_table(result: dict, robot: str) -> str:
    """The table of the section's claims (:func:`~ikgeo.analysis.scorecard.interp_verdicts`)."""
    return verdict_table(interp_verdicts(result, robot))
