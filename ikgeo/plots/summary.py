"""Figures of the summary page: this run ÷ the paper per reported error, and the project's overview figure."""

from __future__ import annotations

import matplotlib
import matplotlib.patches
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
from matplotlib.figure import Figure

from ikgeo._checks import check_choice
from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.plots._style import _equal_scale, _log_axis, robot_colour
from ikgeo.robots import ROBOTS

__all__ = ["paper_ratios", "overview"]


def paper_ratios(rows: list[dict], factor: float = 2.0) -> Figure | None:
    """This run's median error ÷ the paper's (log axis) for every family and metric the paper reports, one panel
    per section ("samples", "interpolation"), one marker colour per robot, the band ≤ ``factor`` shaded
    (``rows``: :func:`ikgeo.analysis.scorecard.error_ratios`); None when ``rows`` is empty (nothing to draw)."""
    if not rows:
        return None
    sections = [s for s in ("samples", "interpolation") if any(r["section"] == s for r in rows)]
    titles = {"samples": "DDIM samples (vs jointly-trained model)", "interpolation": "linear interpolation paths"}
    robots = list(dict.fromkeys(r["robot"] for r in rows))
    keys = [
        (f, m)
        for f in FAMILY_NAMES
        for m in ("pos_mm", "orn_deg")
        if any(r["family"] == f and r["metric"] == m for r in rows)
    ]
    fig, axes = plt.subplots(
        1, max(1, len(sections)), figsize=(8.0, 0.24 * len(keys) + 1.3), sharey=True, squeeze=False
    )
    y = {k: i for i, k in enumerate(keys[::-1])}
    marks = dict(zip(robots, "oDs^v"))
    for ax, section in zip(axes[0], sections):
        ax.axvspan(1 / 100, factor, color="0.93", zorder=0)
        ax.axvline(1.0, color="0.6", lw=0.8, ls=":")
        ax.axvline(factor, color="0.4", lw=0.9, ls="--")
        for j, robot in enumerate(robots):
            pts = [r for r in rows if r["section"] == section and r["robot"] == robot]
            ax.scatter(
                [r["ratio"] for r in pts],
                [y[(r["family"], r["metric"])] + 0.15 - 0.3 * j for r in pts],
                marker=marks[robot],
                s=18,
                color=robot_colour(robot),
                label=ROBOTS[robot].label,
                zorder=3,
            )
        vals = [r["ratio"] for r in rows]
        ax.set_xlim(min(0.5, min(vals) / 1.3), max(factor * 1.5, max(vals) * 1.3))
        _log_axis(ax, "x")
        ax.set_xlabel("this run ÷ paper (median error)")
        ax.set_title(titles[section], fontsize=9)
    axes[0][0].set_yticks(
        list(y.values()),
        [f"{FAMILIES[f].label}, {'position' if m == 'pos_mm' else 'orientation'}" for f, m in y],
        fontsize=7,
    )
    axes[0][0].legend(fontsize=7, frameon=False, loc="upper right")
    fig.tight_layout()
    return fig


def overview(id_results: list, interp_result: dict, family: str = "line") -> Figure | None:
    """This project's stand-in for the paper's Figure ``fig:infographic``, drawn from results files: (a) Score-SVD†
    (filled, with 95 % CIs) and local MLE at NN = 10 (open) against the analytic n − k on every condition of each
    robot in ``id_results`` (``intrinsic_dim.json`` dicts); (b) the mean score spectrum of ``family`` for each of
    them (σ_i / σ_1), with the Score-SVD† gap; (c) the end-effector positions along the decoded linear paths of
    ``family`` in ``interp_result`` (one robot's ``interpolation.json``), opaque at α = 0 to faint at α = 1. None
    when a robot's ID results or ``interp_result`` is None (a results file is missing: nothing to draw)."""

    check_choice(family, FAMILY_NAMES, "family")
    if not FAMILIES[family].position_axes:
        raise ValueError(f"family must constrain the position (panel c draws positions), got {family!r}")
    if None in id_results or interp_result is None:
        return None
    fig = plt.figure(figsize=(9.6, 3.1))
    ax = fig.add_subplot(1, 3, 1)
    top = 0
    for j, res in enumerate(id_results):
        robot = res["params"]["robot"]
        col = robot_colour(robot)
        shift = 0.12 * (j - (len(id_results) - 1) / 2)
        fams = res["families"]
        a = np.array([fams[f]["analytic_id"] for f in FAMILY_NAMES], dtype=float) + shift
        d = np.array([fams[f]["score_svd_dagger"] for f in FAMILY_NAMES], dtype=float)
        ci = np.array([fams[f]["ci"]["score_svd_dagger"] for f in FAMILY_NAMES], dtype=float)
        mle = np.array([np.nan if fams[f]["mle_nn10"] is None else fams[f]["mle_nn10"] for f in FAMILY_NAMES])
        ax.errorbar(
            a,
            d,
            yerr=np.nan_to_num(np.abs(np.stack([d - ci[:, 0], ci[:, 1] - d]))),
            fmt="o",
            ms=4,
            color=col,
            capsize=1.5,
            elinewidth=0.8,
            label=f"{ROBOTS[robot].label}: Score-SVD†",
        )
        ax.plot(a, mle, "o", ms=4, mfc="none", color=col, alpha=0.7, label=f"{ROBOTS[robot].label}: MLE (NN=10)")
        top = max(top, np.nanmax([*d, *mle, *a]))
    ax.plot([0, top + 0.5], [0, top + 0.5], color="0.6", lw=0.8, ls="--", zorder=0)
    ax.set_xlabel("analytic n − k")
    ax.set_ylabel("estimated dimension")
    ax.set_title("(a) dimension read off the score", fontsize=9)
    ax.legend(fontsize=6, frameon=False, loc="upper left")
    ax = fig.add_subplot(1, 3, 2)
    for res in id_results:
        robot = res["params"]["robot"]
        e = res["families"][family]
        m = np.array(e["spectrum_mean"])
        i = np.arange(1, len(m) + 1)
        ax.plot(
            i,
            m / m[0],
            color=robot_colour(robot),
            lw=1.2,
            marker="o",
            ms=2.5,
            label=f"{ROBOTS[robot].label} (n − k = {e['analytic_id']})",
        )
        if e["score_svd_dagger"] is not None:
            ax.axvline(len(m) - e["score_svd_dagger"] + 0.5, color=robot_colour(robot), lw=0.9, ls=":")
    _log_axis(ax, "y")
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    ax.set_xlabel("singular value index i")
    ax.set_ylabel("σ_i / σ_1")
    ax.set_title(f"(b) score spectrum, {FAMILIES[family].label}: the gap", fontsize=9)
    ax.legend(fontsize=6, frameon=False, loc="lower left")
    ax = fig.add_subplot(1, 3, 3, projection="3d")
    robot = interp_result["params"]["robot"]
    e = interp_result["families"][family]
    P = np.array(e["example"]["ee_positions"])  # (pairs, A, 3) m
    A = P.shape[1]
    rgba = np.c_[np.tile(matplotlib.colors.to_rgb(robot_colour(robot)), (A, 1)), np.linspace(1.0, 0.1, A)]
    for path in P:
        ax.scatter(path[:, 0], path[:, 1], path[:, 2], c=rgba, s=7, depthshade=False)
    _equal_scale(ax, P)
    ax.set_xlabel("x", labelpad=-12), ax.set_ylabel("y", labelpad=-12), ax.set_zlabel("z", labelpad=-12)
    ax.set_xticks([]), ax.set_yticks([]), ax.set_zticks([])
    ax.set_title(
        f"(c) {ROBOTS[robot].label}, {FAMILIES[family].label}: decoded latent lines\n"
        f"(median error {np.median(e['example']['pos_mm']):.1f} mm)",
        fontsize=9,
    )
    fig.tight_layout()
    return fig
