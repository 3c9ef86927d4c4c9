"""The shared look of every figure: the paper's palette (Franka #2A4F7D, UR5 #6E1622), one shade per codimension, log axes, legends and 3-D scales."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib
import matplotlib.patches
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
from matplotlib.axes import Axes

from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.robots import ROBOTS

__all__ = ["robot_colour", "shades"]

plt.rcParams.update(
    {
        "figure.dpi": 110,
        "savefig.dpi": 110,
        "font.size": 9,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "svg.hashsalt": "ikgeo",
    }
)


def robot_colour(robot: str) -> str:
    """The robot's colour in the paper's palette."""
    return ROBOTS[robot].colour


def _log_axis(ax: Axes, which: str = "y") -> None:
    """Log scale labelled 1, 2, 5, 10, 20, 50, … (decades only where the axis spans more than 2.5 decades)."""
    import math

    from matplotlib.ticker import FuncFormatter, LogLocator

    (ax.set_yscale if which == "y" else ax.set_xscale)("log")
    axis = ax.yaxis if which == "y" else ax.xaxis

    def label(v: float, _: int):
        lo, hi = sorted(axis.get_view_interval())
        decade = abs(math.log10(v) - round(math.log10(v))) < 1e-9
        return f"{v:g}" if decade or (lo > 0 and hi / lo < 10**2.5) else ""

    axis.set_major_locator(LogLocator(base=10))
    axis.set_minor_locator(LogLocator(base=10, subs=(2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(label))
    axis.set_minor_formatter(FuncFormatter(label))


def shades(robot: str, count: int) -> list:
    """``count`` shades of the robot's colour, light to dark."""
    base = np.array(matplotlib.colors.to_rgb(robot_colour(robot)))
    return [tuple(1 - (1 - base) * f) for f in np.linspace(0.35, 1.0, count)]


def _family_styles(robot: str) -> tuple[dict, dict]:
    """Each family's colour (the robot's shades, one per codimension k, darker with k) and marker, as every
    per-family figure draws them: ``({family: colour}, {family: marker})``."""
    ks = sorted({FAMILIES[f].k for f in FAMILY_NAMES})
    by_k = dict(zip(ks, shades(robot, len(ks))))
    return {f: by_k[FAMILIES[f].k] for f in FAMILY_NAMES}, dict(zip(FAMILY_NAMES, "osD^vP*"))


def _family_line(
    ax: Axes, x: Sequence[float], y: Sequence[float], family: str, styles: tuple[dict, dict], ms: float, lw: float
) -> None:
    """One family's line in its colour and marker (``styles``: :func:`_family_styles`), dashed for SE(3), labelled
    "Label (k=K)" for the legend."""
    cols, markers = styles
    ax.plot(
        x,
        y,
        marker=markers[family],
        ms=ms,
        lw=lw,
        color=cols[family],
        ls="--" if family == "se3" else "-",
        label=f"{FAMILIES[family].label} (k={FAMILIES[family].k})",
    )


def _ratio_band(ax: Axes, factor: float) -> None:
    """The shaded band of ratios ≤ ``factor`` (this run ÷ paper) and its dashed edge, on a ratio-vs-step panel."""
    ax.axhspan(1e-3, factor, color="0.93", zorder=0)
    ax.axhline(factor, color="0.4", lw=0.9, ls="--")


def _panel_axes(title: str):
    fig, axes = plt.subplots(1, 7, figsize=(11, 2.1), sharey=False)
    fig.suptitle(title, fontsize=9)
    return fig, axes


def _metric_label(metric: str) -> str:
    return "position error [mm]" if metric == "pos_mm" else "orientation error [°]"


def _equal_scale(ax: Axes, points: np.ndarray, min_half: float = 0.15) -> None:
    """One scale on all three axes of a 3-D ``ax`` around ``points`` (..., 3) m, at least ``min_half`` m either
    side of their centre, so that a path which keeps to a line, a plane or a point is drawn as one (autoscaled
    axes stretch millimetre deviations to the panel's size)."""
    flat = points.reshape(-1, 3)
    mid, half = (flat.max(0) + flat.min(0)) / 2, max((flat.max(0) - flat.min(0)).max() / 2, min_half)
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), mid):
        setter(c - half, c + half)


def _family_legend(axes: Sequence[Axes], fams: dict) -> None:
    """One legend right of ``axes[-1]`` with every family drawn on any of ``axes``, labelled
    "<label> (k=<k>)", in the paper's family order."""
    handles = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    order = [o for o in (f"{FAMILIES[f].label} (k={fams[f]['k']})" for f in FAMILY_NAMES if f in fams) if o in handles]
    if order:
        axes[-1].legend(
            [handles[o] for o in order],
            order,
            fontsize=6.5,
            frameon=False,
            loc="center left",
            bbox_to_anchor=(1.0, 0.5),
        )
