"""Figure of the training-set-size page: per-family error against N beside the joint model."""

from __future__ import annotations

import matplotlib
import matplotlib.patches
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
from matplotlib.figure import Figure

from ikgeo.plots._style import _family_legend, _family_line, _family_styles, _log_axis, _metric_label
from ikgeo.robots import ROBOTS

__all__ = ["size_sweep"]


def size_sweep(result: dict) -> Figure:
    """Figure fig:size-sweep (one robot's row): per-family error against N, shade by codimension, SE(3) dashed."""
    robot = result["params"]["robot"]
    fams = result["families"]
    cols, markers = _family_styles(robot)
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 2.8))
    for ax, metric in zip(axes, ("pos_mm", "orn_deg")):
        for fam, e in fams.items():
            v = np.array([np.nan if x is None else x for x in e[metric]], dtype=float)
            if np.isnan(v).all():
                continue
            _family_line(ax, e["sizes"], v, fam, (cols, markers), ms=3.5, lw=1.2)
        sizes = result["params"]["sizes"]
        ax.set_xscale("log")
        ax.set_xticks(sizes, [f"{n:,}" for n in sizes])
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        _log_axis(ax, "y")
        ax.set_xlabel("training configurations N")
        ax.set_ylabel(_metric_label(metric))
    axes[0].set_title(f"{ROBOTS[robot].label}: per-family models", fontsize=9)
    _family_legend(axes, fams)
    fig.tight_layout()
    return fig
