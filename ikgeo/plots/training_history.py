"""Figures of the training-history page: errors and verdicts over the run's checkpoints, and the width probe."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.plots._style import _family_legend, _family_line, _family_styles, _log_axis, _ratio_band
from ikgeo.robots import ROBOTS

__all__ = ["training_history", "width_probe"]


def _floats(values: list) -> np.ndarray:
    """A JSON list of numbers and nulls as a float array, NaN for null."""
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _ratio_line(
    ax: Axes, x: np.ndarray, ratios: np.ndarray, colour: str, marker: str, metric: str, miss: bool, **kw
) -> None:
    """One error's ratio to the paper over training: bold where it still misses, solid for position, dash-dot for
    orientation."""
    ax.plot(
        x,
        ratios,
        marker=marker,
        ms=3 if miss else 2,
        lw=1.3 if miss else 0.7,
        color=colour,
        alpha=1.0 if miss else 0.45,
        ls="-" if metric == "pos_mm" else "-.",
        **kw,
    )


_SECTIONS = {"samples": "DDIM samples", "interpolation": "linear interpolation"}  # the two ratio panels' titles


def _ratio_panels(axes: Sequence[Axes], ratios: list[dict], factor: float, keys: Sequence[str]):
    """The two ratio panels (samples, interpolation) with their ≤ ``factor`` band drawn: yields each panel's axes,
    section, rows of ``ratios`` and y limits (low, top) that hold every value of those rows under ``keys``."""
    for ax, section in zip(axes[:2], _SECTIONS):
        _ratio_band(ax, factor)
        rows = [x for x in ratios if x["section"] == section]
        values = np.array([v for row in rows for k in keys for v in _floats(row[k])])
        finite = values[np.isfinite(values)]
        top = max(factor * 1.5, finite.max() * 1.3) if finite.size else factor * 1.5
        low = min(1.0, finite.min() / 1.3) if finite.size else 1.0
        yield ax, section, rows, (low, top)


def _finish_ratio_panel(ax: Axes, section: str, limits: tuple[float, float], pad: float | None = None) -> None:
    """Log y between ``limits``, the panel's y label and title."""
    _log_axis(ax, "y")
    ax.set_ylim(*limits)
    ax.set_ylabel("this run ÷ paper (median error)")
    ax.set_title(_SECTIONS[section], fontsize=9, pad=pad)


def training_history(result: dict, factor: float = 2.0) -> Figure:
    """Three panels over the committed checkpoints of a run (``result``: ``training_history.json``): sample and
    linear-interpolation errors ÷ the paper's (log–log, one line per family and metric, the band ≤ ``factor``
    shaded; the errors still above it at the last step drawn solid with their fitted line dashed up to the step
    where it reaches ``factor``), and the share of targets whose Score-SVD† median equals n − k."""
    robot = result["params"]["robot"]
    steps = np.array(result["params"]["steps"], dtype=float)
    cols, markers = _family_styles(robot)
    missing = {(r["section"], r["family"], r["metric"]): r for r in result["extrapolation"]}
    goal = [r["steps_to_goal"] for r in missing.values() if r["steps_to_goal"]]
    x_hi = min(max([steps[-1] * 1.3, *goal]), steps[-1] * 30)
    fig, axes = plt.subplots(1, 3, figsize=(8.6, 2.9))
    for ax, section, rows, limits in _ratio_panels(axes, result["ratios"], factor, ["ratio"]):
        for row in rows:
            fam, metric = row["family"], row["metric"]
            r = _floats(row["ratio"])
            miss = missing.get((section, fam, metric))
            colour = cols[fam]
            _ratio_line(
                ax,
                steps / 1e3,
                r,
                colour,
                markers[fam],
                metric,
                bool(miss),
                label=f"{FAMILIES[fam].label} (k={FAMILIES[fam].k})",
            )
            if miss and miss["steps_to_goal"]:
                end = min(miss["steps_to_goal"], x_hi)
                xs = np.geomspace(steps[-1], end, 20)
                fit = r[-1] * (xs / steps[-1]) ** miss["slope"]
                ax.plot(xs / 1e3, fit, color=colour, lw=0.9, ls=(0, (2, 2)))
        _log_axis(ax, "x")
        _finish_ratio_panel(ax, section, limits)
        ax.set_xlim(steps[0] / 1e3 / 1.2, x_hi / 1e3)
        ax.set_xlabel("training step [×1000]")
    ax = axes[2]
    for fam in FAMILY_NAMES:
        e = result["intrinsic_dim"][fam]
        share = np.array(e["exact_targets"], dtype=float) / e["targets"]
        _family_line(ax, steps / 1e3, share, fam, (cols, markers), ms=3, lw=1.1)
    ax.axhline(0.5, color="0.4", lw=0.9, ls="--")
    ax.set_ylim(-0.03, 1.03)
    _log_axis(ax, "x")
    ax.set_xlim(steps[0] / 1e3 / 1.2, steps[-1] / 1e3 * 1.2)
    ax.set_xlabel("training step [×1000]")
    ax.set_ylabel("targets with Score-SVD† = n − k")
    ax.set_title(f"intrinsic dimension (t = {result['params']['t']})", fontsize=9)
    _family_legend(axes, {f: {"k": FAMILIES[f].k} for f in FAMILY_NAMES})
    fig.suptitle(f"{ROBOTS[robot].label}: the committed checkpoints of the run, measured as the final one", fontsize=9)
    fig.tight_layout()
    return fig


def _probe_steps(ax: Axes, xs: Sequence[float], steps: Sequence[int]):
    """Dotted verticals at the probe's checkpoints, each labelled with its step just above ``ax``."""
    for x, s in zip(xs, steps):
        ax.axvline(x, color="0.55", lw=0.7, ls=":")
        ax.text(
            x,
            1.01,
            f"probe {s // 1000}k",
            transform=ax.get_xaxis_transform(),
            fontsize=6,
            ha="center",
            va="bottom",
            color="0.35",
        )


def width_probe(probe: dict | None, factor: float = 2.0) -> Figure | None:
    """The preset's run against the wider probe (``probe``: ``width_probe.json``) over training work (parameters ×
    steps): sample and linear-interpolation errors ÷ the paper's, one line per family and metric along the
    run's checkpoints (labelled with their steps; the errors above ``factor`` at its last step drawn dark), the probe's
    values at each of its checkpoints as large open markers joined by a dotted line (its steps labelled at the
    top); right, the share of targets whose Score-SVD† median equals n − k. None, and no figure, without a probe."""
    if probe is None:
        return None
    p = probe["params"]
    robot = p["robot"]
    base_x = np.array(p["base_compute"], dtype=float) / 1e9
    probe_x = np.array(p["probe_compute"], dtype=float) / 1e9
    cols, markers = _family_styles(robot)
    fig, axes = plt.subplots(1, 3, figsize=(8.6, 2.9))
    narrow, wide = p["base_model"]["width"], p["probe_model"]["width"]
    for ax, section, rows, limits in _ratio_panels(axes, probe["ratios"], factor, ["base", "probe"]):
        for row in rows:
            fam, metric = row["family"], row["metric"]
            r = _floats(row["base"])
            q = _floats(row["probe"])
            miss = r[-1] > factor
            colour = cols[fam]
            _ratio_line(ax, base_x, r, colour, markers[fam], metric, bool(miss))
            ax.plot(
                probe_x,
                q,
                marker=markers[fam],
                ms=7 if miss else 5,
                mfc="none",
                mew=1.4 if miss else 0.8,
                color=colour,
                alpha=1.0 if miss else 0.5,
                ls=":",
                lw=0.8 if miss else 0.5,
            )
        _probe_steps(ax, probe_x, p["probe_steps"])
        _finish_ratio_panel(ax, section, limits, pad=10)
        for x, s in zip(base_x, p["base_steps"]):  # the run's step at each checkpoint
            ax.text(x, limits[0] * 1.04, f"{s // 1000}k", fontsize=6, ha="center", va="bottom", color="0.35")
        ax.set_xlabel("parameters × training steps [×10⁹]")
    ax = axes[2]
    for fam in FAMILY_NAMES:
        e = probe["intrinsic_dim"][fam]
        colour = cols[fam]
        share = np.array(e["exact_targets"]["base"], dtype=float) / e["targets"]
        _family_line(ax, base_x, share, fam, (cols, markers), ms=3, lw=1.1)
        ax.plot(
            probe_x,
            np.array(e["exact_targets"]["probe"], dtype=float) / e["targets"],
            marker=markers[fam],
            ms=7,
            mfc="none",
            mew=1.2,
            color=colour,
            ls=":",
            lw=0.6,
        )
    ax.axhline(0.5, color="0.4", lw=0.9, ls="--")
    _probe_steps(ax, probe_x, p["probe_steps"])
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel("parameters × training steps [×10⁹]")
    ax.set_ylabel("targets with Score-SVD† = n − k")
    ax.set_title("intrinsic dimension", fontsize=9, pad=10)
    _family_legend(axes, {f: {"k": FAMILIES[f].k} for f in FAMILY_NAMES})
    fig.suptitle(
        f"{ROBOTS[robot].label}: the {narrow}-wide run's checkpoints (lines) and the {wide}-wide network at "
        f"step{'s' if len(p['probe_steps']) > 1 else ''} "
        + ", ".join(f"{s:,}" for s in p["probe_steps"])
        + " (open markers)",
        fontsize=9,
    )
    fig.tight_layout()
    return fig
