"""Figure helpers in the paper's palette (Franka #2A4F7D, UR5 #6E1622)."""

from __future__ import annotations

import matplotlib
import matplotlib.pyplot as plt
import numpy as np

from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.robots import ROBOTS

__all__ = ["robot_colour", "shades", "id_bars", "score_spectra", "id_sweep"]

plt.rcParams.update({"figure.dpi": 110, "savefig.dpi": 110, "font.size": 9, "axes.spines.top": False,
                     "axes.spines.right": False, "svg.hashsalt": "ikgeo"})

ESTIMATOR_LABELS = {"score_svd_dagger": "Score-SVD†", "score_svd": "Score-SVD", "mle_nn10": "MLE (NN=10)",
                    "pca90": "PCA (90 %)", "mle_nn2": "MLE (NN=2)", "pca99": "PCA (99 %)", "twonn": "TwoNN"}


def robot_colour(robot: str) -> str:
    """The robot's colour in the paper's palette."""
    return ROBOTS[robot].colour


def shades(robot: str, count: int) -> list:
    """``count`` shades of the robot's colour, light to dark."""
    base = np.array(matplotlib.colors.to_rgb(robot_colour(robot)))
    return [tuple(1 - (1 - base) * f) for f in np.linspace(0.35, 1.0, count)]


def id_bars(result: dict, estimators=("score_svd_dagger", "score_svd", "mle_nn10", "pca90")):
    """Figure fig:id_estimation for one robot: per-family medians with 95 % bootstrap CIs."""
    robot = result["params"]["robot"]
    fams = FAMILY_NAMES
    fig, ax = plt.subplots(figsize=(8.0, 2.6))
    width = 0.8 / (len(estimators) + 1)
    cols = shades(robot, len(estimators))[::-1]
    x = np.arange(len(fams))
    analytic = [result["families"][f]["analytic_id"] for f in fams]
    ax.bar(x - 0.4 + width / 2, analytic, width, color="0.8", edgecolor="0.4", label="analytic n − k")
    for j, est in enumerate(estimators):
        med = np.array([np.nan if result["families"][f][est] is None else result["families"][f][est] for f in fams])
        ci = np.array([result["families"][f]["ci"][est] for f in fams], dtype=float)
        err = np.abs(np.stack([med - ci[:, 0], ci[:, 1] - med]))
        ax.bar(x - 0.4 + width * (j + 1.5), med, width, yerr=np.nan_to_num(err), color=cols[j], capsize=1.5,
               label=ESTIMATOR_LABELS[est], error_kw={"elinewidth": 0.8})
    ax.set_xticks(x, [FAMILIES[f].label for f in fams], rotation=15)
    ax.set_ylabel("intrinsic dimension")
    ax.set_title(f"{ROBOTS[robot].label}: estimated vs analytic intrinsic dimension (t = {result['params']['t']}, "
                 f"K = {result['params']['K']})")
    ax.legend(ncol=len(estimators) + 1, fontsize=7, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.28))
    top = max([a for a in analytic] + [result["families"][f]["ci"][e][1] for f in fams for e in estimators
                                        if result["families"][f]["ci"][e][1] == result["families"][f]["ci"][e][1]])
    ax.set_ylim(0, top + 1)
    fig.tight_layout()
    return fig


def _panel_axes(title: str):
    fig, axes = plt.subplots(1, 7, figsize=(11, 2.1), sharey=False)
    fig.suptitle(title, fontsize=9)
    return fig, axes


def score_spectra(result: dict):
    """Figure fig:id-score-spectra: mean ± sd singular spectrum per family with the three gap markers."""
    robot = result["params"]["robot"]
    col = robot_colour(robot)
    fig, axes = _panel_axes(f"{ROBOTS[robot].label}: singular values of the score matrix (t = {result['params']['t']}, "
                            f"K = {result['params']['K']})")
    for ax, fam in zip(axes, FAMILY_NAMES):
        e = result["families"][fam]
        m, s = np.array(e["spectrum_mean"]), np.array(e["spectrum_sd"])
        n = len(m)
        i = np.arange(1, n + 1)
        ax.plot(i, m, color="0.3", lw=1)
        ax.fill_between(i, m - s, m + s, color="0.3", alpha=0.2, lw=0)
        for key, style, lw in (("analytic_id", "--", 1.0), ("score_svd", ":", 1.4), ("score_svd_dagger", "-", 1.8)):
            d = e[key]
            if d is not None:
                ax.axvline(n - d + 0.5, color=col, ls=style, lw=lw, alpha=0.9)
        ax.set_title(FAMILIES[fam].label, fontsize=8)
        ax.set_xticks([1, n // 2, n])
        ax.set_yscale("log")
    axes[0].set_ylabel("σ_i")
    fig.tight_layout()
    return fig


def id_sweep(result: dict, which: str):
    """Figures fig:id-noise-sensitivity (which='t') and fig:id-k-sensitivity (which='K')."""
    robot = result["params"]["robot"]
    col = robot_colour(robot)
    sweep = result[f"{which}_sweep"]
    v = np.array(sweep["values"])
    label = "noise level t" if which == "t" else "perturbations K"
    fig, axes = _panel_axes(f"{ROBOTS[robot].label}: estimated intrinsic dimension vs {label}")
    for ax, fam in zip(axes, FAMILY_NAMES):
        s = sweep["families"][fam]
        for key, style, lw in (("score_svd", ":", 1.4), ("score_svd_dagger", "-", 1.6)):
            med = [r["median"] for r in s[key]]
            ax.plot(v, med, ls=style, color=col, lw=lw)
            if key == "score_svd_dagger":
                ax.fill_between(v, [r["q25"] for r in s[key]], [r["q75"] for r in s[key]], color=col, alpha=0.15, lw=0)
        ax.axhline(result["families"][fam]["analytic_id"], ls="--", color="0.4", lw=1)
        ax.axvline(result["params"][which], ls=":", color="0.5", lw=0.8)
        if which == "K":
            ax.set_xscale("log")
        ax.set_title(FAMILIES[fam].label, fontsize=8)
        ax.set_xlabel(which)
    axes[0].set_ylabel("d̂")
    fig.tight_layout()
    return fig
