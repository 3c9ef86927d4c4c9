"""Figures of the trained-model page: held-out errors over training, and sample errors by where sampling starts."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.plots._style import (
    _family_legend,
    _family_line,
    _family_styles,
    _log_axis,
    _metric_label,
    robot_colour,
    shades,
)
from ikgeo.robots import ROBOTS

__all__ = ["learning_curves", "START_LABELS", "sample_starts"]


def learning_curves(result: dict, paper: dict) -> Figure:
    """Held-out sample error against training step (``eval.csv``), one line per family, shade by codimension;
    dotted verticals where a cosine cycle restarts; the paper's jointly-trained value as an open marker at the
    right edge (``paper``: family -> {pos_mm, orn_deg})."""
    robot = result["params"]["robot"]
    fams, curve = result["families"], result["learning_curve"]
    cols, markers = _family_styles(robot)
    steps = np.array(curve["steps"], dtype=float) / 1e3
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 2.8))
    for ax, metric in zip(axes, ("pos_mm", "orn_deg")):
        drawn = False
        for fam in FAMILY_NAMES:
            v = np.array([np.nan if x is None else x for x in curve["families"][fam][metric]], dtype=float)
            if not len(v) or np.isnan(v).all():
                continue
            drawn = True
            _family_line(ax, steps, v, fam, (cols, markers), ms=2.5, lw=1.1)
            if paper[fam][metric] is not None:
                ax.plot(
                    [steps[-1] * 1.04],
                    [paper[fam][metric]],
                    marker=markers[fam],
                    ms=5,
                    mfc="none",
                    color=cols[fam],
                    ls="none",
                )
        if not drawn:
            ax.text(
                0.5,
                0.5,
                "no held-out evaluations were logged\n(the preset's eval_every is 0)",
                ha="center",
                va="center",
                transform=ax.transAxes,
                fontsize=8,
                color="0.4",
            )
            ax.set_yticks([])
        else:
            _log_axis(ax, "y")
            for start, _ in result["cycles"][1:]:
                ax.axvline(start / 1e3, color="0.6", ls=":", lw=0.9)
        ax.set_xlabel("training step [×1000]")
        ax.set_ylabel(_metric_label(metric))
    axes[0].set_title(f"{ROBOTS[robot].label}: held-out error while training (open markers: paper)", fontsize=9)
    _family_legend(axes, fams)
    fig.tight_layout()
    return fig


START_LABELS = {
    "heldout": "held-out targets, x_T ~ N(0, I)",
    "train": "training targets, x_T ~ N(0, I)",
    "exact_start": "held-out targets, x_T from the exact marginal",
    "renoised": "held-out targets, x_T renoised from the model's own samples",
}


def sample_starts(result: dict, paper: dict) -> Figure:
    """Median sample error with 95 % bootstrap CIs per family for the measurements of
    :mod:`ikgeo.analysis.diffusion_study` (the kinds in ``START_LABELS``), beside the paper's jointly-trained value
    (black bar)."""
    robot = result["params"]["robot"]
    kinds = [k for k in START_LABELS if k in result["families"][FAMILY_NAMES[0]]]
    cols = dict(zip(START_LABELS, [robot_colour(robot), "0.55", shades(robot, 3)[0], shades(robot, 3)[1]]))
    marks = dict(zip(START_LABELS, "osDv"))
    step = 0.66 / max(1, len(kinds) - 1)
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 3.3))
    for ax, metric in zip(axes, ("pos_mm", "orn_deg")):
        fams = [f for f in FAMILY_NAMES if result["families"][f]["heldout"][metric] is not None]
        y = np.arange(len(fams))[::-1]
        for j, kind in enumerate(kinds):
            e = [result["families"][f][kind][metric] for f in fams]
            med = np.array([d["median"] for d in e])
            err = np.array([[d["median"] - d["ci_low"], d["ci_high"] - d["median"]] for d in e]).T
            ax.errorbar(
                med,
                y + 0.33 - step * j,
                xerr=err,
                fmt=marks[kind],
                ms=3.5,
                color=cols[kind],
                lw=0.9,
                capsize=1.5,
                label=START_LABELS[kind],
            )
        ref = [paper[f][metric] for f in fams]
        ax.scatter(
            [r for r in ref if r is not None],
            [yy for yy, r in zip(y, ref) if r is not None],
            marker="|",
            s=120,
            color="black",
            lw=1.6,
            label="paper (jointly trained)",
            zorder=3,
        )
        ax.set_yticks(y, [FAMILIES[f].label for f in fams], fontsize=7.5)
        _log_axis(ax, "x")
        ax.set_xlabel(_metric_label(metric))
    axes[0].set_title(f"{ROBOTS[robot].label}: median sample error (95 % CI over targets)", fontsize=9)
    axes[1].legend(fontsize=6.5, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2)
    fig.tight_layout()
    return fig
