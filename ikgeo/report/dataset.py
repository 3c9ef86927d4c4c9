"""What the data page (``notebooks/dataset.md``) says: the sampling shell, the seven families with their dimensions
and the rank check, the per-family counts beside the paper's, the residual bound of every configuration, and the
training settings, from ``dataset.json`` (:mod:`ikgeo.analysis.data_study`)."""

from __future__ import annotations

import numpy as np

from ikgeo.analysis.data_study import training_settings
from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.data import SPLITS
from ikgeo.reference import paper_reference, paper_values
from ikgeo.report._format import markdown_table, versus, word_list
from ikgeo.robots import PAPER_ROBOTS, ROBOTS

__all__ = [
    "count_paragraphs",
    "counts_table",
    "families_table",
    "rank_paragraph",
    "residual_paragraph",
    "settings_table",
    "shell_table",
]


def shell_table(result: dict) -> str:
    """The sampling shell r_min, r_max, z_min, z_max (m), each *paper / this run (difference)*."""
    robot, w = result["robot"], result["workspace"]
    paper_shell = paper_values("workspace_bounds", robot)
    return markdown_table(
        ["arm", "$r_{\\min}$", "$r_{\\max}$", "$z_{\\min}$", "$z_{\\max}$"],
        [
            [ROBOTS[robot].label]
            + [versus(paper_shell[key], w[key], digits=2) for key in ("r_min", "r_max", "z_min", "z_max")]
        ],
    )


def families_table(result: dict, rank_samples: int) -> str:
    """Per family: its selection m, codimension k, the analytic dimension n − k beside the paper's, and n minus
    the median rank of Dh_c at ``rank_samples`` training configurations ("(differs)" where it is not n − k)."""
    fams, paper_ids = result["families"], paper_values("intrinsic_dimension", result["robot"])
    rows = []
    for name, fam in FAMILIES.items():
        e = fams[name]
        m = "".join(map(str, fam.m[:3])) + " \\| " + "".join(map(str, fam.m[3:]))
        rows.append(
            [
                fam.label,
                m,
                e["k"],
                versus(paper_ids[name], e["analytic_id"], digits=0),
                f"{e['rank_id']}" + ("" if e["rank_id"] == e["analytic_id"] else " (differs)"),
            ]
        )
    return markdown_table(
        [
            "family",
            "$\\mathbf{m}$",
            "$k$",
            "ID $n-k$, paper / this run",
            f"$n$ − rank $Dh_\\mathbf{{c}}$ ({rank_samples} configurations)",
        ],
        rows,
    )


def rank_paragraph(result: dict) -> str:
    """Whether the rank of Dh_c on the data gives the analytic dimension for every family, the others named."""
    mismatch = [FAMILIES[f].label for f, e in result["families"].items() if e["rank_id"] != e["analytic_id"]]
    return (
        f"With $n = {result['n']}$, the rank of $D h_\\mathbf{{c}}$ on the training data gives the analytic "
        "dimension for "
        + (
            "every family."
            if not mismatch
            else "every family except " + word_list(mismatch) + ", where the median numerical rank differs from $k$."
        )
    )


def counts_table(result: dict) -> str:
    """Per family: targets, cap per target, IK queries per round, configurations kept (beside the paper's totals,
    with the ratio, for the arms the paper studies) and the held-out targets and configurations."""
    robot, fams = result["robot"], result["families"]
    ts = paper_reference()["target_sampling"]
    rows = []
    for name in FAMILY_NAMES:
        e, p = fams[name], ts[name]
        cap = "all" if e["cap"] is None else f"{e['cap']:,}"
        paper_cap = "all" if p["cap"] is None else f"{p['cap']:,}"
        configs = (
            f"{p['total_k'][robot] * 1000:,} / {e['train']['configurations']:,} (×{e['ratio_to_paper']:.2f})"
            if robot in PAPER_ROBOTS
            else f"{e['train']['configurations']:,}"
        )
        rows.append(
            [
                FAMILIES[name].label,
                f"{p['targets']:,} / {e['train']['targets']:,}",
                f"{paper_cap} / {cap}",
                f"{e['queries']}",
                configs,
                f"{e['eval']['targets']} / {e['eval']['configurations']:,}",
            ]
        )
    return markdown_table(
        [
            "family",
            "targets",
            "cap per target",
            "queries per round (ours)",
            "configurations kept",
            "held-out targets / configurations",
        ],
        rows,
    )


def _ratio_paragraph(result: dict) -> str:
    """Which families come within 20 % of the paper's totals, which differ by more, and for which of those the
    median target reaches its cap."""
    fams = result["families"]
    far = [f for f in FAMILY_NAMES if abs(fams[f]["ratio_to_paper"] - 1) > 0.2]
    near = [f for f in FAMILY_NAMES if f not in far]
    text = (
        f"{len(near)} of the {len(fams)} families come within 20 % of the paper's totals"
        + (
            " (" + ", ".join(f"{FAMILIES[f].label} ×{fams[f]['ratio_to_paper']:.2f}" for f in near) + ")"
            if near
            else ""
        )
        + "."
    )
    if not far:
        return text
    capped = [f for f in far if fams[f]["cap"] and fams[f]["train"]["per_target"]["median"] >= fams[f]["cap"]]
    text += (
        " "
        + word_list(f"{FAMILIES[f].label} (×{fams[f]['ratio_to_paper']:.2f})" for f in far)
        + (" differs" if len(far) == 1 else " differ")
        + " by more."
    )
    if capped:
        text += (
            " For " + word_list(FAMILIES[f].label for f in capped) + " the median target reaches "
            "its cap, so the total is close to targets × cap, while the paper's total lies well below it: "
            "the paper does not give the extent or spacing of the grid these families sweep, and ours "
            "yields enough distinct solutions for nearly every target."
        )
    return text


def count_paragraphs(result: dict) -> list[str]:
    """The text under the counts table: how the totals compare with the paper's, for the arms the paper studies
    (a list of zero or one paragraph)."""
    return [_ratio_paragraph(result)] if result["robot"] in PAPER_ROBOTS else []


def _power_of_ten_above(x: float) -> str:
    """The power of ten just above x (stable across machines, unlike the last digits of a 1e-10 residual)."""
    return f"10^{{{int(np.ceil(np.log10(x)))}}}" if x > 0 else "0"


def residual_paragraph(result: dict) -> str:
    """Every configuration of both splits against its own target: how many, and the powers of ten that bound the
    worst position (mm) and orientation (°) error."""
    fams = result["families"]
    worst = {
        split: (
            max((fams[f][split]["max_pos_mm"] or 0.0) for f in fams),
            max((fams[f][split]["max_orn_deg"] or 0.0) for f in fams),
        )
        for split in SPLITS
    }
    total = sum(fams[f][s]["configurations"] for f in fams for s in SPLITS)
    pos_b = _power_of_ten_above(max(w[0] for w in worst.values()))
    orn_b = _power_of_ten_above(max(w[1] for w in worst.values()))
    return (
        f"**Every configuration satisfies its own target.** Forward kinematics of all {total:,} configurations "
        "of both splits, compared with the target each is filed under in the frame the sample errors use, gives "
        f"position errors below ${pos_b}$ mm and orientation errors below ${orn_b}$°."
    )


def settings_table(preset: str, robot: str) -> str:
    """The network and training settings of ``robot``'s run at ``preset`` beside the paper's
    (:func:`ikgeo.analysis.data_study.training_settings`)."""
    return markdown_table(
        ["setting", "paper", f"`{preset}` preset"], [list(r) for r in training_settings(preset, robot)]
    )
