"""Figure of the data page: the flange positions of the training targets per family."""

from __future__ import annotations

import matplotlib
import matplotlib.patches
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
from matplotlib.figure import Figure

from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.plots._style import _log_axis, robot_colour, shades
from ikgeo.robots import ROBOTS

__all__ = ["dataset_overview"]


def dataset_overview(result: dict, flange_r: np.ndarray, flange_z: np.ndarray) -> Figure:
    """The training data of one arm (``dataset.json`` of :mod:`ikgeo.analysis.data_study`): left, configurations
    per target for each family (median marker, min–max bar; training split dark, held-out light; the cap as a
    black tick); right, where the flange of the training configurations lies, a 2-D histogram over radius
    ``flange_r`` and height ``flange_z`` (metres) with the sampling shell dashed."""
    robot = result["robot"]
    fams = result["families"]
    light, dark = shades(robot, 3)[0], robot_colour(robot)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(8.0, 3.0), gridspec_kw={"width_ratios": [1.25, 1]})
    y = np.arange(len(FAMILY_NAMES))[::-1]
    for split, col, dy in (("train", dark, 0.15), ("eval", light, -0.15)):
        if split not in fams[FAMILY_NAMES[0]]:
            continue
        pt = [fams[f][split]["per_target"] for f in FAMILY_NAMES]
        med = np.array([p["median"] for p in pt])
        lo, hi = np.array([p["min"] for p in pt]), np.array([p["max"] for p in pt])
        ax.errorbar(
            med,
            y + dy,
            xerr=[med - lo, hi - med],
            fmt="o",
            ms=3.5,
            color=col,
            lw=1.0,
            capsize=1.5,
            label={"train": "training split (capped)", "eval": "held-out split (complete sets)"}[split],
        )
    caps = [(yy, fams[f]["cap"]) for yy, f in zip(y, FAMILY_NAMES) if fams[f]["cap"] is not None]
    ax.scatter(
        [c for _, c in caps],
        [yy + 0.15 for yy, _ in caps],
        marker="|",
        s=110,
        color="black",
        lw=1.5,
        label="cap per target",
        zorder=3,
    )
    ax.set_yticks(y, [FAMILIES[f].label for f in FAMILY_NAMES], fontsize=7.5)
    _log_axis(ax, "x")
    ax.set_xlabel("configurations per target")
    ax.legend(fontsize=6.5, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    ax.set_title(f"{ROBOTS[robot].label}: solutions kept per target", fontsize=9)
    w = result["workspace"]
    ax2.hist2d(
        flange_r,
        flange_z,
        bins=60,
        cmap=matplotlib.colors.LinearSegmentedColormap.from_list("arm", ["white", dark]),
        norm=matplotlib.colors.LogNorm(),
        rasterized=True,
    )
    ax2.add_patch(
        matplotlib.patches.Rectangle(
            (w["r_min"], w["z_min"]),
            w["r_max"] - w["r_min"],
            w["z_max"] - w["z_min"],
            fill=False,
            ls="--",
            lw=1.0,
            color="0.3",
        )
    )
    ax2.set_xlabel("flange radius r [m]")
    ax2.set_ylabel("flange height z [m]")
    ax2.set_title("training configurations (dashed: shell)", fontsize=9)
    fig.tight_layout()
    return fig
