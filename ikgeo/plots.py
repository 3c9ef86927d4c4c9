"""Figure helpers in the paper's palette (Franka #2A4F7D, UR5 #6E1622)."""

from __future__ import annotations

import matplotlib
import matplotlib.patches
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np

from ikgeo._checks import check_choice
from ikgeo.analysis.id_study import ESTIMATOR_LABELS
from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.robots import ROBOTS

__all__ = ["robot_colour", "shades", "id_bars", "id_seed_spread", "score_spectra", "score_anatomy", "id_sweep", "interp_sweep", "interp_gap", "interp_paths",
           "se3_branch", "id_vs_interp", "size_sweep", "learning_curves", "sample_starts", "dataset_overview", "paper_ratios", "training_history",
           "width_probe", "overview"]

plt.rcParams.update({"figure.dpi": 110, "savefig.dpi": 110, "font.size": 9, "axes.spines.top": False,
                     "axes.spines.right": False, "svg.hashsalt": "ikgeo"})



def robot_colour(robot: str) -> str:
    """The robot's colour in the paper's palette."""
    return ROBOTS[robot].colour


def _log_axis(ax, which: str = "y") -> None:
    """Log scale labelled 1, 2, 5, 10, 20, 50, … (decades only where the axis spans more than 2.5 decades)."""
    import math

    from matplotlib.ticker import FuncFormatter, LogLocator

    (ax.set_yscale if which == "y" else ax.set_xscale)("log")
    axis = ax.yaxis if which == "y" else ax.xaxis

    def label(v, _):
        lo, hi = sorted(axis.get_view_interval())
        decade = abs(math.log10(v) - round(math.log10(v))) < 1e-9
        return f"{v:g}" if decade or (lo > 0 and hi / lo < 10 ** 2.5) else ""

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


def _ratio_band(ax, factor: float) -> None:
    """The shaded band of ratios ≤ ``factor`` (this run ÷ paper) and its dashed edge, on a ratio-vs-step panel."""
    ax.axhspan(1e-3, factor, color="0.93", zorder=0)
    ax.axhline(factor, color="0.4", lw=0.9, ls="--")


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
    ax.legend(ncol=len(estimators) + 1, fontsize=7, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.42))
    top = max([a for a in analytic] + [result["families"][f]["ci"][e][1] for f in fams for e in estimators
                                        if result["families"][f]["ci"][e][1] == result["families"][f]["ci"][e][1]])
    ax.set_ylim(0, top + 1)
    fig.tight_layout()
    return fig


def id_seed_spread(result: dict, estimator: str = "score_svd_dagger"):
    """How the ID study's estimate moves when it is redrawn: per family, one disc per value the redraws'
    medians over targets took (area ∝ how many draws, count written beside it), the study's own draw as a cross
    and the analytic n − k as a grey bar (``families.<family>.seed_spread`` of ``intrinsic_dim.json``)."""
    robot = result["params"]["robot"]
    fams = FAMILY_NAMES
    fig, ax = plt.subplots(figsize=(8.0, 2.6))
    col = robot_colour(robot)
    draws = result["params"]["spread_draws"]
    for x, f in enumerate(fams):
        e = result["families"][f]
        ax.plot([x - 0.3, x + 0.3], [e["analytic_id"]] * 2, color="0.6", lw=3, solid_capstyle="butt",
                label="analytic n − k" if x == 0 else None)
        values, counts = np.unique(np.asarray(e["seed_spread"][estimator], dtype=float), return_counts=True)
        ax.scatter([x] * len(values), values, s=240 * counts / max(draws, 1), color=col, alpha=0.6, lw=0,
                   label=f"redraws ({draws})" if x == 0 else None)
        for v, c in zip(values, counts):
            ax.annotate(str(c), (x, v), xytext=(7, -3), textcoords="offset points", fontsize=6)
        ax.scatter([x], [e[estimator]], marker="x", color="k", s=18, lw=1, label="the study's draw" if x == 0 else None)
    ax.set_xticks(np.arange(len(fams)), [FAMILIES[f].label for f in fams], rotation=15)
    ax.set_ylabel(f"{ESTIMATOR_LABELS[estimator]} (median over targets)")
    ax.set_title(f"{ROBOTS[robot].label}: {ESTIMATOR_LABELS[estimator]} over {draws} redraws of samples and "
                 f"perturbations (t = {result['params']['t']}, K = {result['params']['K']})", fontsize=9)
    ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    ax.legend(ncol=3, fontsize=7, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.42))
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
        _log_axis(ax, "y")
    axes[0].set_ylabel("σ_i")
    fig.tight_layout()
    return fig


def score_anatomy(result: dict):
    """The learned score's RMS strength along every analytic direction, per family: off-torus
    (grey), constraint rows (robot colour) and tangent (open), with the exact score's normal
    strength 1/√(1−ᾱ_t) dashed; below each family its contrast and share of exact samples."""
    robot = result["params"]["robot"]
    col = robot_colour(robot)
    fig, ax = plt.subplots(figsize=(8.0, 3.1))
    kinds = (("off_torus", -0.22, "off-torus (n)", {"color": "0.55", "marker": "o"}),
             ("constraint_rows", 0.0, "constraint rows (k)", {"color": col, "marker": "s"}),
             ("tangent", 0.22, "tangent (n − k)", {"markerfacecolor": "white", "markeredgecolor": col, "marker": "D"}))
    for key, dx, label, style in kinds:
        ax.plot([], [], ls="none", ms=4, label=label, **style)  # legend entry
        for i, fam in enumerate(FAMILY_NAMES):
            values = result["families"][fam]["score_anatomy"][key]
            ax.plot(np.full(len(values), i + dx), values, ls="none", ms=4, **style)
    ideal = result["families"][FAMILY_NAMES[0]]["score_anatomy"]["ideal_normal"]
    ax.axhline(ideal, color="0.3", ls="--", lw=0.8, label="exact score, normal")
    labels = []
    for fam in FAMILY_NAMES:
        e = result["families"][fam]
        c = e["score_anatomy"]["contrast"]
        labels.append(f"{FAMILIES[fam].label}\ncontrast {'–' if c is None else f'{c:.1f}'}\n"
                      f"exact {100 * e['exact_fraction']:.0f} %")
    ax.set_xticks(range(len(FAMILY_NAMES)), labels, fontsize=7)
    _log_axis(ax, "y")
    ax.set_ylabel("RMS of uᵀs over K")
    ax.set_title(f"{ROBOTS[robot].label}: where the learned score points (t = {result['params']['t']}, "
                 f"K = {result['params']['K']})", fontsize=9)
    ax.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.32), frameon=False)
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
            _log_axis(ax, "x")
        ax.set_title(FAMILIES[fam].label, fontsize=8)
        ax.set_xlabel(which)
    axes[0].set_ylabel("d̂")
    fig.tight_layout()
    return fig


def _metric_label(metric: str) -> str:
    return "position error [mm]" if metric == "pos_mm" else "orientation error [°]"


def interp_sweep(result: dict):
    """Figure fig:interp-noise-ablation: median straight-line error vs t̄, one curve per separation percentile."""
    robot = result["params"]["robot"]
    cols = shades(robot, len(result["params"]["percentiles"]))
    fig, axes = _panel_axes(f"{ROBOTS[robot].label}: error of decoded straight-line paths vs inversion level t̄")
    for ax, fam in zip(axes, FAMILY_NAMES):
        e = result["families"][fam]
        sw = e["sweep"]
        med = np.array(sw["median"])  # (grid, percentiles)
        for i, p in enumerate(result["params"]["percentiles"]):
            ax.plot(sw["t_bar"], med[:, i], color=cols[i], lw=1.2, label=f"{p:g}th pct")
        ax.axvline(e["t_bar"], ls=":", color="0.4", lw=0.8)
        _log_axis(ax, "y")
        ax.set_title(FAMILIES[fam].label, fontsize=8)
        ax.set_xlabel("t̄")
        ax.text(0.02, 0.02, "deg" if sw["metric"] == "orn_deg" else "mm", transform=ax.transAxes, fontsize=7)
    axes[0].set_ylabel("median error")
    axes[-1].legend(fontsize=6, frameon=False)
    fig.tight_layout()
    return fig


def interp_gap(result: dict):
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


def _equal_scale(ax, points: np.ndarray, min_half: float = 0.15) -> None:
    """One scale on all three axes of a 3-D ``ax`` around ``points`` (..., 3) m, at least ``min_half`` m either
    side of their centre, so that a path which keeps to a line, a plane or a point is drawn as one (autoscaled
    axes stretch millimetre deviations to the panel's size)."""
    flat = points.reshape(-1, 3)
    mid, half = (flat.max(0) + flat.min(0)) / 2, max((flat.max(0) - flat.min(0)).max() / 2, min_half)
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), mid):
        setter(c - half, c + half)


def interp_paths(result: dict):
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
    fig.suptitle(f"{ROBOTS[robot].label}: end-effector positions along decoded paths (opaque α = 0 → faint α = 1)",
                 fontsize=9)
    return fig


def se3_branch(result: dict, robot_obj):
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


def id_vs_interp(id_result, interp_result, families=("plane", "position", "line+orientation", "se3")):
    """Figure fig:error-svd-tmid-lineplots-main: ID vs t (top) and path error vs t̄ (bottom), with the divergence
    line. ``id_result`` / ``interp_result``: one robot's results, or lists of several robots' (overlaid in their
    colours, as the paper draws both arms)."""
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
            dag = np.array([r["median"] for r in d["score_svd_dagger"]])
            axes[0, j].plot(tv, [analytic] * len(tv), ls="--", color=col, lw=1)
            axes[0, j].plot(tv, [r["median"] for r in d["score_svd"]], ls=":", color=col, lw=1.3)
            axes[0, j].plot(tv, dag, ls="-", color=col, lw=1.8, label=ROBOTS[robot].label)
            ok_low = np.flatnonzero((tv >= id_res["params"]["t"]) & (np.abs(dag - analytic) >= 0.5))
            diverge = tv[ok_low[0]] if len(ok_low) else None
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


def _family_legend(axes, fams: dict) -> None:
    """One legend right of ``axes[-1]`` with every family drawn on any of ``axes``, labelled
    "<label> (k=<k>)", in the paper's family order."""
    handles = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    order = [o for o in (f"{FAMILIES[f].label} (k={fams[f]['k']})" for f in FAMILY_NAMES if f in fams) if o in handles]
    if order:
        axes[-1].legend([handles[o] for o in order], order, fontsize=6.5, frameon=False, loc="center left",
                        bbox_to_anchor=(1.0, 0.5))


def size_sweep(result: dict):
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
            ax.plot(e["sizes"], v, marker=markers[fam], ms=3.5, lw=1.2, color=cols[fam],
                    ls="--" if fam == "se3" else "-", label=f"{FAMILIES[fam].label} (k={e['k']})")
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


def learning_curves(result: dict, paper: dict):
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
            lab = f"{FAMILIES[fam].label} (k={fams[fam]['k']})"
            ax.plot(steps, v, marker=markers[fam], ms=2.5, lw=1.1, color=cols[fam],
                    ls="--" if fam == "se3" else "-", label=lab)
            if paper[fam][metric] is not None:
                ax.plot([steps[-1] * 1.04], [paper[fam][metric]], marker=markers[fam], ms=5, mfc="none",
                        color=cols[fam], ls="none")
        if not drawn:
            ax.text(0.5, 0.5, "no held-out evaluations were logged\n(the preset's eval_every is 0)",
                    ha="center", va="center", transform=ax.transAxes, fontsize=8, color="0.4")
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


START_LABELS = {"heldout": "held-out targets, x_T ~ N(0, I)", "train": "training targets, x_T ~ N(0, I)",
                "exact_start": "held-out targets, x_T from the exact marginal",
                "renoised": "held-out targets, x_T renoised from the model's own samples"}


def sample_starts(result: dict, paper: dict):
    """Median sample error with 95 % bootstrap CIs per family for the measurements of
    :mod:`ikgeo.analysis.model_study` (the kinds in ``START_LABELS``), beside the paper's jointly-trained value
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
            ax.errorbar(med, y + 0.33 - step * j, xerr=err, fmt=marks[kind], ms=3.5, color=cols[kind], lw=0.9,
                        capsize=1.5, label=START_LABELS[kind])
        ref = [paper[f][metric] for f in fams]
        ax.scatter([r for r in ref if r is not None], [yy for yy, r in zip(y, ref) if r is not None], marker="|",
                   s=120, color="black", lw=1.6, label="paper (jointly trained)", zorder=3)
        ax.set_yticks(y, [FAMILIES[f].label for f in fams], fontsize=7.5)
        _log_axis(ax, "x")
        ax.set_xlabel(_metric_label(metric))
    axes[0].set_title(f"{ROBOTS[robot].label}: median sample error (95 % CI over targets)", fontsize=9)
    axes[1].legend(fontsize=6.5, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2)
    fig.tight_layout()
    return fig


def dataset_overview(result: dict, flange_r: np.ndarray, flange_z: np.ndarray):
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
        ax.errorbar(med, y + dy, xerr=[med - lo, hi - med], fmt="o", ms=3.5, color=col, lw=1.0, capsize=1.5,
                    label={"train": "training split (capped)", "eval": "held-out split (complete sets)"}[split])
    caps = [(yy, fams[f]["cap"]) for yy, f in zip(y, FAMILY_NAMES) if fams[f]["cap"] is not None]
    ax.scatter([c for _, c in caps], [yy + 0.15 for yy, _ in caps], marker="|", s=110, color="black", lw=1.5,
               label="cap per target", zorder=3)
    ax.set_yticks(y, [FAMILIES[f].label for f in FAMILY_NAMES], fontsize=7.5)
    _log_axis(ax, "x")
    ax.set_xlabel("configurations per target")
    ax.legend(fontsize=6.5, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    ax.set_title(f"{ROBOTS[robot].label}: solutions kept per target", fontsize=9)
    w = result["workspace"]
    ax2.hist2d(flange_r, flange_z, bins=60, cmap=matplotlib.colors.LinearSegmentedColormap.from_list(
        "arm", ["white", dark]), norm=matplotlib.colors.LogNorm(), rasterized=True)
    ax2.add_patch(matplotlib.patches.Rectangle((w["r_min"], w["z_min"]), w["r_max"] - w["r_min"],
                                               w["z_max"] - w["z_min"], fill=False, ls="--", lw=1.0, color="0.3"))
    ax2.set_xlabel("flange radius r [m]")
    ax2.set_ylabel("flange height z [m]")
    ax2.set_title("training configurations (dashed: shell)", fontsize=9)
    fig.tight_layout()
    return fig


def paper_ratios(rows: list[dict], factor: float = 2.0):
    """This run's median error ÷ the paper's (log axis) for every family and metric the paper reports, one panel
    per section ("samples", "interpolation"), one marker colour per robot, the band ≤ ``factor`` shaded
    (``rows``: :func:`ikgeo.analysis.scorecard.error_ratios`)."""
    sections = [s for s in ("samples", "interpolation") if any(r["section"] == s for r in rows)]
    titles = {"samples": "DDIM samples (vs jointly-trained model)", "interpolation": "linear interpolation paths"}
    robots = list(dict.fromkeys(r["robot"] for r in rows))
    keys = [(f, m) for f in FAMILY_NAMES for m in ("pos_mm", "orn_deg") if any(r["family"] == f and r["metric"] == m
                                                                              for r in rows)]
    fig, axes = plt.subplots(1, max(1, len(sections)), figsize=(8.0, 0.24 * len(keys) + 1.3), sharey=True,
                             squeeze=False)
    y = {k: i for i, k in enumerate(keys[::-1])}
    marks = dict(zip(robots, "oDs^v"))
    for ax, section in zip(axes[0], sections):
        ax.axvspan(1 / 100, factor, color="0.93", zorder=0)
        ax.axvline(1.0, color="0.6", lw=0.8, ls=":")
        ax.axvline(factor, color="0.4", lw=0.9, ls="--")
        for j, robot in enumerate(robots):
            pts = [r for r in rows if r["section"] == section and r["robot"] == robot]
            ax.scatter([r["ratio"] for r in pts], [y[(r["family"], r["metric"])] + 0.15 - 0.3 * j for r in pts],
                       marker=marks[robot], s=18, color=robot_colour(robot), label=ROBOTS[robot].label, zorder=3)
        vals = [r["ratio"] for r in rows]
        ax.set_xlim(min(0.5, min(vals) / 1.3), max(factor * 1.5, max(vals) * 1.3))
        _log_axis(ax, "x")
        ax.set_xlabel("this run ÷ paper (median error)")
        ax.set_title(titles[section], fontsize=9)
    axes[0][0].set_yticks(list(y.values()), [f"{FAMILIES[f].label}, {'position' if m == 'pos_mm' else 'orientation'}"
                                             for f, m in y], fontsize=7)
    axes[0][0].legend(fontsize=7, frameon=False, loc="upper right")
    fig.tight_layout()
    return fig


def training_history(result: dict, factor: float = 2.0):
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
    for ax, section in zip(axes[:2], ("samples", "interpolation")):
        _ratio_band(ax, factor)
        top, low = factor * 1.5, 1.0
        for row in (x for x in result["ratios"] if x["section"] == section):
            fam, metric = row["family"], row["metric"]
            r = np.array([np.nan if v is None else v for v in row["ratio"]], dtype=float)
            top, low = max(top, np.nanmax(r) * 1.3), min(low, np.nanmin(r) / 1.3)
            miss = missing.get((section, fam, metric))
            colour = cols[fam]
            ax.plot(steps / 1e3, r, marker=markers[fam], ms=3 if miss else 2, lw=1.3 if miss else 0.7,
                    color=colour, alpha=1.0 if miss else 0.45, ls="-" if metric == "pos_mm" else "-.",
                    label=f"{FAMILIES[fam].label} (k={FAMILIES[fam].k})")
            if miss and miss["steps_to_goal"]:
                end = min(miss["steps_to_goal"], x_hi)
                xs = np.geomspace(steps[-1], end, 20)
                fit = r[-1] * (xs / steps[-1]) ** miss["slope"]
                ax.plot(xs / 1e3, fit, color=colour, lw=0.9, ls=(0, (2, 2)))
        _log_axis(ax, "x")
        _log_axis(ax, "y")
        ax.set_xlim(steps[0] / 1e3 / 1.2, x_hi / 1e3)
        ax.set_ylim(low, top)
        ax.set_xlabel("training step [×1000]")
        ax.set_ylabel("this run ÷ paper (median error)")
        ax.set_title("DDIM samples" if section == "samples" else "linear interpolation", fontsize=9)
    ax = axes[2]
    for fam in FAMILY_NAMES:
        e = result["intrinsic_dim"][fam]
        share = np.array(e["exact_targets"], dtype=float) / e["targets"]
        ax.plot(steps / 1e3, share, marker=markers[fam], ms=3, lw=1.1, color=cols[fam],
                ls="--" if fam == "se3" else "-", label=f"{FAMILIES[fam].label} (k={FAMILIES[fam].k})")
    ax.axhline(0.5, color="0.4", lw=0.9, ls="--")
    ax.set_ylim(-0.03, 1.03)
    _log_axis(ax, "x")
    ax.set_xlim(steps[0] / 1e3 / 1.2, steps[-1] / 1e3 * 1.2)
    ax.set_xlabel("training step [×1000]")
    ax.set_ylabel("targets with Score-SVD† = n − k")
    ax.set_title(f"intrinsic dimension (t = {result['params']['t']})", fontsize=9)
    _family_legend(axes, {f: {"k": FAMILIES[f].k} for f in FAMILY_NAMES})
    fig.suptitle(f"{ROBOTS[robot].label}: the committed checkpoints of the run, measured as the final one",
                 fontsize=9)
    fig.tight_layout()
    return fig


def _probe_steps(ax, xs, steps):
    """Dotted verticals at the probe's checkpoints, each labelled with its step just above ``ax``."""
    for x, s in zip(xs, steps):
        ax.axvline(x, color="0.55", lw=0.7, ls=":")
        ax.text(x, 1.01, f"probe {s // 1000}k", transform=ax.get_xaxis_transform(), fontsize=6, ha="center",
                va="bottom", color="0.35")


def width_probe(probe: dict, factor: float = 2.0):
    """The preset's run against the wider probe (``probe``: ``width_probe.json``) over training work (parameters ×
    steps): sample and linear-interpolation errors ÷ the paper's, one line per family and metric along the
    run's checkpoints (labelled with their steps; the errors above ``factor`` at its last step drawn dark), the probe's
    values at each of its checkpoints as large open markers joined by a dotted line (its steps labelled at the
    top); right, the share of targets whose Score-SVD† median equals n − k."""
    p = probe["params"]
    robot = p["robot"]
    base_x = np.array(p["base_compute"], dtype=float) / 1e9
    probe_x = np.array(p["probe_compute"], dtype=float) / 1e9
    cols, markers = _family_styles(robot)
    fig, axes = plt.subplots(1, 3, figsize=(8.6, 2.9))
    narrow, wide = p["base_model"]["width"], p["probe_model"]["width"]
    for ax, section in zip(axes[:2], ("samples", "interpolation")):
        _ratio_band(ax, factor)
        top, low = factor * 1.5, 1.0
        for row in (x for x in probe["ratios"] if x["section"] == section):
            fam, metric = row["family"], row["metric"]
            r = np.array([np.nan if v is None else v for v in row["base"]], dtype=float)
            q = np.array([np.nan if v is None else v for v in row["probe"]], dtype=float)
            top, low = max(top, np.nanmax([*r, *q]) * 1.3), min(low, np.nanmin([*r, *q]) / 1.3)
            miss = r[-1] > factor
            colour = cols[fam]
            ax.plot(base_x, r, marker=markers[fam], ms=3 if miss else 2, lw=1.3 if miss else 0.7, color=colour,
                    alpha=1.0 if miss else 0.45, ls="-" if metric == "pos_mm" else "-.")
            ax.plot(probe_x, q, marker=markers[fam], ms=7 if miss else 5, mfc="none", mew=1.4 if miss else 0.8,
                    color=colour, alpha=1.0 if miss else 0.5, ls=":", lw=0.8 if miss else 0.5)
        _probe_steps(ax, probe_x, p["probe_steps"])
        _log_axis(ax, "y")
        ax.set_ylim(low, top)
        for x, s in zip(base_x, p["base_steps"]):  # the run's step at each checkpoint
            ax.text(x, low * 1.04, f"{s // 1000}k", fontsize=6, ha="center", va="bottom", color="0.35")
        ax.set_xlabel("parameters × training steps [×10⁹]")
        ax.set_ylabel("this run ÷ paper (median error)")
        ax.set_title("DDIM samples" if section == "samples" else "linear interpolation", fontsize=9, pad=10)
    ax = axes[2]
    for fam in FAMILY_NAMES:
        e = probe["intrinsic_dim"][fam]
        colour = cols[fam]
        share = np.array(e["exact_targets"]["base"], dtype=float) / e["targets"]
        ax.plot(base_x, share, marker=markers[fam], ms=3, lw=1.1, color=colour, ls="--" if fam == "se3" else "-",
                label=f"{FAMILIES[fam].label} (k={FAMILIES[fam].k})")
        ax.plot(probe_x, np.array(e["exact_targets"]["probe"], dtype=float) / e["targets"], marker=markers[fam],
                ms=7, mfc="none", mew=1.2, color=colour, ls=":", lw=0.6)
    ax.axhline(0.5, color="0.4", lw=0.9, ls="--")
    _probe_steps(ax, probe_x, p["probe_steps"])
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel("parameters × training steps [×10⁹]")
    ax.set_ylabel("targets with Score-SVD† = n − k")
    ax.set_title("intrinsic dimension", fontsize=9, pad=10)
    _family_legend(axes, {f: {"k": FAMILIES[f].k} for f in FAMILY_NAMES})
    fig.suptitle(f"{ROBOTS[robot].label}: the {narrow}-wide run's checkpoints (lines) and the {wide}-wide network at "
                 f"step{'s' if len(p['probe_steps']) > 1 else ''} " + ", ".join(f"{s:,}" for s in p["probe_steps"])
                 + " (open markers)", fontsize=9)
    fig.tight_layout()
    return fig


def overview(id_results: list, interp_result: dict, family: str = "line"):
    """This project's stand-in for the paper's Figure ``fig:infographic``, drawn from results files: (a) Score-SVD†
    (filled, with 95 % CIs) and local MLE at NN = 10 (open) against the analytic n − k on every condition of each
    robot in ``id_results`` (``intrinsic_dim.json`` dicts); (b) the mean score spectrum of ``family`` for each of
    them (σ_i / σ_1), with the Score-SVD† gap; (c) the end-effector positions along the decoded linear paths of
    ``family`` in ``interp_result`` (one robot's ``interpolation.json``), opaque at α = 0 to faint at α = 1."""

    check_choice(family, FAMILY_NAMES, "family")
    if not FAMILIES[family].position_axes:
        raise ValueError(f"family must constrain the position (panel c draws positions), got {family!r}")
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
        ax.errorbar(a, d, yerr=np.nan_to_num(np.abs(np.stack([d - ci[:, 0], ci[:, 1] - d]))), fmt="o", ms=4,
                    color=col, capsize=1.5, elinewidth=0.8, label=f"{ROBOTS[robot].label}: Score-SVD†")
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
        ax.plot(i, m / m[0], color=robot_colour(robot), lw=1.2, marker="o", ms=2.5,
                label=f"{ROBOTS[robot].label} (n − k = {e['analytic_id']})")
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
    ax.set_title(f"(c) {ROBOTS[robot].label}, {FAMILIES[family].label}: decoded latent lines\n"
                 f"(median error {np.median(e['example']['pos_mm']):.1f} mm)", fontsize=9)
    fig.tight_layout()
    return fig
