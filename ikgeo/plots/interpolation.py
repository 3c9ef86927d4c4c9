"""Figures of the interpolation page: error against t̄, the ρ/τ gap, decoded paths, the UR5 SE(3) branch switch, and ID divergence against the error floor."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib
import matplotlib.patches
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
from matplotlib.figure import Figure

from ikgeo.analysis.t_bar_rule import divergence_level
from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.plots._style import _equal_scale, _log_axis, _panel_axes, robot_colour, shades
from ikgeo.robots import ROBOTS, Robot

__all__ = ["interp_sweep", "interp_gap", "interp_paths", "se3_branch", "id_vs_interp"]


def interp_sweep(result: dict) -> Figure:
    """Figure fig:interp-noise-ablation: median straight-line error vs t̄, one curve per separation percentile; a
    dotted line at the table's t̄ (which may lie between the grid's levels) and, where the file has the
    lowest-error comparison, a dash-dotted line in the arm's colour at the lowest-error level."""
    robot = result["params"]["robot"]
    cols = shades(robot, len(result["params"]["percentiles"]))
    fig, axes = _panel_axes(f"{ROBOTS[robot].label}: error of decoded straight-line paths vs inversion level t̄")
    for ax, fam in zip(axes, FAMILY_NAMES):
        e = result["families"][fam]
        sw = e["sweep"]
        med = np.array(sw["median"])  # (grid, percentiles)
        for i, p in enumerate(result["params"]["percentiles"]):
            ax.plot(sw["t_bar"], med[:, i], color=cols[i], lw=1.2, label=f"{p:g}th pct")
        ax.axvline(e["t_bar"], ls=":", color="0.3", lw=1.0, label="t̄ of the table")
        if e.get("lowest_error"):
            ax.axvline(e["lowest_error"]["t_bar"], ls="-.", color=robot_colour(robot), lw=0.9, label="lowest-error t̄")
        _log_axis(ax, "y")
        ax.set_title(FAMILIES[fam].label, fontsize=8)
        ax.set_xlabel("t̄")
        ax.text(0.02, 0.02, "deg" if sw["metric"] == "orn_deg" else "mm", transform=ax.transAxes, fontsize=7)
    axes[0].set_ylabel("median error")
    axes[-1].legend(fontsize=6, frameon=False)
    fig.tight_layout()
    return fig


def interp_gap(result: dict) -> Figure:
    """Figure fig:interp-gap-error: median error vs endpoint separation percentile (lin solid, slerp dashed)."""
    robot = result["params"]["robot"]
    col = robot_colour(robot)
    pct = result["params"]["percentiles"]
    fig, axes = _panel_axes(f"{ROBOTS[robot].label}: error vs endpoint separation (at each family's t̄)")
    for ax, fam in zip(axes, FAMILY_NAMES):
        e = result["families"][fam]
        metric = e["sweep"]["metric"]
        for name, ls in (("lin", "-"), ("sph", "--")):
            v = [np.nan if x is None else x for x in e["by_percentile"][name][metric]]
            ax.plot(pct, v, ls=ls, color=col, marker="o", ms=2.5, lw=1.1, label=name)
        ax.set_title(FAMILIES[fam].label, fontsize=8)
        ax.set_xlabel("separation pct")
        ax.text(0.02, 0.9, "deg" if metric == "orn_deg" else "mm", transform=ax.transAxes, fontsize=7)
    axes[-1].legend(fontsize=6, frameon=False)
    fig.tight_layout()
    return fig


def interp_paths(result: dict) -> Figure:
    """Figure fig:interp-grid-all (one robot's row): end-effector positions along five decoded paths, at equal
    scale on the three axes."""
    robot = result["params"]["robot"]
    base = np.array(matplotlib.colors.to_rgb(robot_colour(robot)))
    fig = plt.figure(figsize=(11, 2.0))
    for j, fam in enumerate(FAMILY_NAMES):
        ax = fig.add_subplot(1, 7, j + 1, projection="3d")
        P = np.array(result["families"][fam]["example"]["ee_positions"])  # (pairs, A, 3)
        A = P.shape[1]
        alpha = np.linspace(1.0, 0.08, A)
        for path in P:
            rgba = np.c_[np.tile(base, (A, 1)), alpha]
            ax.scatter(path[:, 0], path[:, 1], path[:, 2], c=rgba, s=6, depthshade=False)
        _equal_scale(ax, P)
        ax.set_title(FAMILIES[fam].label, fontsize=8)
        ax.set_xticks([]), ax.set_yticks([]), ax.set_zticks([])
    fig.suptitle(
        f"{ROBOTS[robot].label}: end-effector positions along decoded paths (opaque α = 0 → faint α = 1)", fontsize=9
    )
    return fig


def se3_branch(result: dict, robot_obj: Robot) -> Figure:
    """Figure fig:interp-se3-branch: ρ(α) median with 2.5–97.5 band, and the widest pairs drawn as arms."""
    robot = result["params"]["robot"]
    col = robot_colour(robot)
    e = result["families"]["se3"]
    fig = plt.figure(figsize=(11, 2.6))
    ax = fig.add_subplot(1, 5, 1)
    a = np.linspace(0, 1, len(e["rho_alpha"]["median"]))
    ax.plot(a, e["rho_alpha"]["median"], color=col)
    ax.fill_between(a, e["rho_alpha"]["p2_5"], e["rho_alpha"]["p97_5"], color=col, alpha=0.2, lw=0)
    ax.axvline(0.5, ls=":", color="0.4", lw=0.8)
    _log_axis(ax, "y")
    ax.set_xlabel("α")
    ax.set_ylabel("ρ(α) [rad / latent unit]")
    for j, path in enumerate(np.array(e.get("widest_paths", []))[:4]):
        ax3 = fig.add_subplot(1, 5, j + 2, projection="3d")
        Rs, ps, _, p_ee = robot_obj._chain(path)
        pts = np.concatenate([np.zeros((len(path), 1, 3)), np.stack(ps, 1), p_ee[:, None]], axis=1)
        for i in range(0, len(path), max(1, len(path) // 7)):
            f = i / max(1, len(path) - 1)
            ax3.plot(pts[i, :, 0], pts[i, :, 1], pts[i, :, 2], color=col, alpha=1.0 - 0.85 * f, lw=1)
        ax3.set_xticks([]), ax3.set_yticks([]), ax3.set_zticks([])
        ax3.set_title(f"widest pair {j + 1}", fontsize=8)
    fig.tight_layout()
    return fig


def id_vs_interp(
    id_result: dict | list[dict] | None,
    interp_result: dict | list[dict],
    families: Sequence[str] = ("plane", "position", "line+orientation", "se3"),
) -> Figure | None:
    """Figure fig:error-svd-tmid-lineplots-main: ID vs t (top) and path error vs t̄ (bottom), with a dotted line
    at the divergence level (:func:`ikgeo.analysis.t_bar_rule.divergence_level`: the t̄ of the interpolation
    table under the paper's rule), none where Score-SVD† never leaves n − k. ``id_result`` / ``interp_result``:
    one robot's results, or lists of several robots' (overlaid in their colours, as the paper draws both arms); None,
    and no figure, when ``id_result`` is None or an empty list (no ID results)."""
    if id_result is None or (isinstance(id_result, list) and not id_result):
        return None
    id_results = id_result if isinstance(id_result, list) else [id_result]
    interp_results = interp_result if isinstance(interp_result, list) else [interp_result]
    fig, axes = plt.subplots(2, len(families), figsize=(9, 4), sharex="col")
    for id_res, interp_res in zip(id_results, interp_results):
        robot = interp_res["params"]["robot"]
        col = robot_colour(robot)
        cols = shades(robot, len(interp_res["params"]["percentiles"]))
        for j, fam in enumerate(families):
            s = id_res["t_sweep"]
            tv = np.array(s["values"])
            d = s["families"][fam]
            analytic = id_res["families"][fam]["analytic_id"]
            dag = [r["median"] for r in d["score_svd_dagger"]]
            axes[0, j].plot(tv, [analytic] * len(tv), ls="--", color=col, lw=1)
            axes[0, j].plot(tv, [r["median"] for r in d["score_svd"]], ls=":", color=col, lw=1.3)
            axes[0, j].plot(tv, dag, ls="-", color=col, lw=1.8, label=ROBOTS[robot].label)
            diverge = divergence_level(s["values"], dag, analytic, id_res["params"]["t"])  # the table's t̄
            e = interp_res["families"][fam]
            med = np.array(e["sweep"]["median"])
            for i in range(med.shape[1]):
                axes[1, j].plot(e["sweep"]["t_bar"], med[:, i], color=cols[i], lw=1.1)
            for ax in axes[:, j]:
                if diverge is not None:
                    ax.axvline(diverge, ls=":", color=col if len(id_results) > 1 else "0.3", lw=0.9)
    for j, fam in enumerate(families):
        _log_axis(axes[1, j], "y")
        axes[0, j].set_title(FAMILIES[fam].label, fontsize=8)
        axes[1, j].set_xlabel("t / t̄")
    axes[0, 0].set_ylabel("d̂")
    axes[1, 0].set_ylabel("median path error")
    names = " and ".join(ROBOTS[r["params"]["robot"]].label for r in interp_results)
    if len(interp_results) > 1:
        axes[0, -1].legend(fontsize=7, frameon=False)
    fig.suptitle(f"{names}: where the ID estimate departs from n − k, path errors reach their floor", fontsize=9)
    fig.tight_layout()
    return fig
