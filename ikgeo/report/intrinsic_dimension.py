"""What the intrinsic-dimension page says: its tables and sentences, computed from one arm's
``intrinsic_dim.json`` (:func:`ikgeo.analysis.id_study.run_id_study`)."""

from __future__ import annotations

import numpy as np

from ikgeo.analysis.id_study import ESTIMATOR_LABELS, VALID_ORN_DEG, VALID_POS_MM
from ikgeo.analysis.scorecard import CLOSE, id_verdicts
from ikgeo.constraints import FAMILIES
from ikgeo.reference import paper_values
from ikgeo.report._format import markdown_table, verdict_table, versus, word_list

__all__ = [
    "glued_values",
    "estimates_table",
    "dagger_sentence",
    "seed_spread_paragraphs",
    "anatomy_paragraph",
    "t_range_table",
    "claims_section",
]

# the estimators of the estimates table, in its column order
_TABLE_ESTIMATORS = ("mle_nn2", "mle_nn10", "pca90", "pca99", "twonn", "score_svd", "score_svd_dagger")
_FRAGILE_FRACTION = 0.75  # a family with fewer exact single samples than this is named in the anatomy paragraph
_LOOSE_ROW = 0.85  # a constraint row below this share of the median off-torus strength counts as loose


def _label(family: str) -> str:
    return FAMILIES[family].label


def _exact(value: float, analytic: int) -> bool:
    return abs(value - analytic) < CLOSE


def glued_values(result: dict) -> dict[str, str]:
    """The numbers the prose glues in: ``n_targets``, ``n_samples``, ``n_base`` (model samples per target),
    ``valid_pos`` (mm), ``valid_orn`` (°) and ``n_draws`` (redraws of the estimate), as text."""
    p = result["params"]
    return {
        "n_targets": str(p["targets_per_family"]),
        "n_samples": str(p["samples_per_target"]),
        "n_base": str(p["baseline_samples_per_target"]),
        "valid_pos": f"{VALID_POS_MM:g}",
        "valid_orn": f"{VALID_ORN_DEG:g}",
        "n_draws": str(p["spread_draws"]),
    }


def estimates_table(result: dict, robot: str) -> str:
    """Markdown table, one row per family: the analytic ID and every estimator as *paper / this run (difference)*,
    the run value bold where it is within :data:`~ikgeo.analysis.scorecard.CLOSE` of the analytic ID."""
    ref = paper_values("intrinsic_dimension_estimates", robot)
    rows = []
    for fam, e in result["families"].items():
        row = [_label(fam), e["analytic_id"]]
        for key in _TABLE_ESTIMATORS:
            v = e[key]
            row.append(versus(ref[fam][key], v, bold=v is not None and _exact(v, e["analytic_id"])))
        rows.append(row)
    return markdown_table(["constraint", "ID"] + [ESTIMATOR_LABELS[k] for k in _TABLE_ESTIMATORS], rows)


def dagger_sentence(result: dict, robot: str) -> str:
    """One sentence: on how many conditions Score-SVD† recovers n − k, and the ones it misses."""
    dagger = id_verdicts(result, robot)[0]
    return (
        f"Score-SVD† recovers the analytic dimension on **{dagger['passed']} of {dagger['total']}** "
        "conditions of this robot"
        + (", every one." if dagger["holds"] else "; it misses " + "; ".join(dagger["misses"]) + ".")
        + " The last section of this page tests every claim of the section."
    )


def _seed_spread_table(result: dict) -> str:
    draws = result["params"]["spread_draws"]
    rows = []
    for fam, e in result["families"].items():
        sp = e["seed_spread"]
        plain = sum(_exact(v, e["analytic_id"]) for v in sp["score_svd"])
        rows.append(
            [
                _label(fam),
                e["analytic_id"],
                f"{e['score_svd_dagger']:g}",
                f"{sp['exact_draws']} of {draws}",
                f"{min(sp['score_svd_dagger']):g}–{max(sp['score_svd_dagger']):g}",
                f"{plain} of {draws}",
            ]
        )
    return markdown_table(
        [
            "constraint",
            "ID",
            "Score-SVD† (this draw)",
            "redraws with Score-SVD† = n − k",
            "range over redraws",
            "redraws with Score-SVD = n − k",
        ],
        rows,
    )


def _seed_spread_sentence(result: dict) -> str:
    draws = result["params"]["spread_draws"]
    fams = result["families"]
    margin = [f for f, e in fams.items() if e["seed_spread"]["exact_draws"] < draws]
    if not margin:
        return "Every redraw of every family lands on n − k: no verdict above rests on the draw."
    return (
        "Not every redraw lands on n − k for "
        + word_list([f"{_label(f)} ({fams[f]['seed_spread']['exact_draws']} of {draws})" for f in margin])
        + ". There the verdict above depends on the draw as well as on the model; the more of the redraws "
        "miss, the less the single draw says."
    )


def seed_spread_paragraphs(result: dict) -> list[str]:
    """What the page says about the redraws of the estimate: the table of redraws per family and the sentence
    naming the families not every redraw recovers; a single note when the study made no redraws."""
    if not result["params"]["spread_draws"]:
        return ["No redraws were made (`spread_draws = 0`)."]
    return [_seed_spread_table(result), _seed_spread_sentence(result)]


def _loose_rows(fams: dict) -> list[str]:
    """Per family whose weakest constraint row is below :data:`_LOOSE_ROW` of its median off-torus strength:
    "<row> on <family> (<strength>)"."""
    loose = []
    for f, e in fams.items():
        rows, off = e["score_anatomy"]["constraint_rows"], np.median(e["score_anatomy"]["off_torus"])
        i = int(np.argmin(rows))
        if rows[i] < _LOOSE_ROW * off:
            loose.append(f"{FAMILIES[f].residual_labels[i]} on {_label(f)} ({rows[i]:.1f})")
    return loose


def _contrast(e: dict) -> str:
    c = e["score_anatomy"]["contrast"]
    return "–" if c is None else f"{c:.1f}"


def anatomy_paragraph(result: dict) -> str:
    """The paragraph under the score-anatomy figure: the range of the learned normal strengths against the exact
    score's, the strongest tangent component by kind of family, loosely learned constraint rows, and the families
    with fewer than three in four exact single samples."""
    fams = result["families"]
    tan = {f: max(e["score_anatomy"]["tangent"]) for f, e in fams.items() if e["score_anatomy"]["tangent"]}
    oriented = [v for f, v in tan.items() if FAMILIES[f].orientation_mode != "none"]
    position_only = [v for f, v in tan.items() if FAMILIES[f].orientation_mode == "none"]
    ideal = next(iter(fams.values()))["score_anatomy"]["ideal_normal"]
    normal = [min(e["score_anatomy"]["off_torus"] + e["score_anatomy"]["constraint_rows"]) for e in fams.values()]
    text = (
        f"The learned normal strengths lie between {min(normal):.1f} and {max(normal):.1f} (weakest direction "
        f"per family), against {ideal:.1f} for an exact score."
    )
    if oriented and position_only:
        text += (
            f" The strongest tangent component is {np.median(position_only):.1f} (median) on the position-only "
            f"families and {np.median(oriented):.1f} on the families that constrain orientation."
        )
    loose = _loose_rows(fams)
    if loose:
        text += (
            " Constraint rows learned more loosely than the off-torus directions (below 85 % of them): "
            + "; ".join(loose)
            + "."
        )
    fragile = [f for f, e in fams.items() if e["exact_fraction"] < _FRAGILE_FRACTION]
    if fragile:
        text += (
            " Fewer than three in four single samples are exact on: "
            + ", ".join(
                f"{_label(f)} ({100 * fams[f]['exact_fraction']:.0f} %, contrast {_contrast(fams[f])})" for f in fragile
            )
            + "."
        )
    else:
        text += " At least three in four single samples are exact on every family."
    return text


def t_range_table(result: dict) -> str:
    """Markdown table, one row per family: the analytic ID, the range of swept t where Score-SVD† is exact, and
    whether the study's t lies in it."""
    tv = result["t_sweep"]["values"]
    rows = []
    for fam, s in result["t_sweep"]["families"].items():
        a = result["families"][fam]["analytic_id"]
        ok = [v for v, r in zip(tv, s["score_svd_dagger"]) if _exact(r["median"], a)]
        rows.append(
            [
                _label(fam),
                a,
                f"{min(ok)}–{max(ok)}" if ok else "none",
                "yes" if result["params"]["t"] in ok else "**no**",
            ]
        )
    return markdown_table(["constraint", "ID", "t with exact Score-SVD†", "chosen t inside"], rows)


def claims_section(result: dict, robot: str) -> str:
    """The exactness rule and the table of the section's claims (:func:`~ikgeo.analysis.scorecard.id_verdicts`)."""
    return f"An estimate, a median over targets, counts as exact within {CLOSE:g} of n − k.\n\n" + verdict_table(
        id_verdicts(result, robot)
    )
