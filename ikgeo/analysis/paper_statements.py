"""The paper's own statements about its results, tested on this run's results files: the sentences of Section
sec:interpolation and Appendix app:interp-quantitative that quote numbers (the per-condition range of ν_med,
the medians of ρ_med and ν_med over both arms, the range of the linear-path errors, straight-line against
spherical paths, τ_p5 against τ_rand) and the drift of the neighbourhood baselines as a trend over the ID range
(Appendix app:id-full-results); the coincidence of Fig. fig:error-svd-tmid-lineplots-main is tested in
:mod:`ikgeo.analysis.level_coincidence`. Each function returns verdicts in the form of
:mod:`ikgeo.analysis.scorecard`, which adds them to its list; the training history does not use them. The
paper's numbers come from ``ikgeo/reference/paper.yaml``; a tolerance the paper does not state is named this
project's threshold in the claim."""

from __future__ import annotations

import numpy as np
from scipy.stats import spearmanr

from ikgeo.analysis._verdicts import _NAME, _UNIT, FACTOR, _label, _verdict, inside_paper_range
from ikgeo.analysis.id_study import ESTIMATOR_LABELS
from ikgeo.analysis.nu_comparison import nu_rows
from ikgeo.analysis.size_ablation import random_rotation_median_deg, undertrained
from ikgeo.constraints import FAMILIES
from ikgeo.reference import paper_reference, paper_values
from ikgeo.robots import ROBOTS

__all__ = [
    "BASELINES",
    "TREND",
    "pooled_verdicts",
    "sensitivity_verdicts",
    "undertrained_cells",
]

TREND = 0.5  # this project's threshold: a rank correlation that counts as a trend (above the one-sided 5 % critical
# value of Spearman's coefficient for 14 conditions, 0.46)


def _statements() -> dict:
    """The interpolation study's numbers as the paper's text states them (``paper.yaml``)."""
    return paper_reference()["interpolation_statements"]


def _overlap(a: dict, b: dict) -> bool:
    """Whether two ``{median, ci_low, ci_high}`` entries have overlapping 95 % CIs."""
    return a["ci_low"] <= b["ci_high"] and b["ci_low"] <= a["ci_high"]


def sensitivity_verdicts(res: dict, robot: str) -> list[dict]:
    """Statements of Section sec:interpolation and Appendix app:interp-quantitative on one arm's
    ``interpolation.json`` that :func:`interp_verdicts` does not test: ν_med inside the paper's per-condition
    range, the linear-path medians inside the paper's ranges, straight-line and spherical paths statistically
    comparable (overlapping 95 % CIs) on most conditions and straight-line lower on the UR5 SE(3), and τ_p5 below
    τ_rand on the conditions the paper names."""
    fams, st, out = res["families"], _statements(), []
    rows = [r for r in nu_rows(res, robot) if r["nu"] is not None]
    lo, hi = st["nu_range"]
    out.append(
        _verdict(
            "interpolation",
            robot,
            f"ν_med of every condition lies in the paper's per-condition range {lo:g}–{hi:g} rad per unit α "
            "(Section sec:interpolation, Table tab:sensitivity; to its rounding)",
            sum(r["inside"] for r in rows),
            len(rows),
            [f"{_label(r['family'])}: {r['nu']:.2f}" for r in rows if not r["inside"]],
            measured=f"ν_med {min(r['nu'] for r in rows):.2f}–{max(r['nu'] for r in rows):.2f}",
        )
    )
    checked, miss, spans = 0, [], []
    for metric in ("pos_mm", "orn_deg"):
        bounds = st[f"lin_{metric[:3]}_{metric[4:]}_range"]
        vals = {f: e["lin"][metric]["median"] for f, e in fams.items() if e["lin"].get(metric)}
        checked += len(vals)
        miss += [
            f"{_label(f)} {_NAME[metric]}: {v:.2f}{_UNIT[metric]}"
            for f, v in vals.items()
            if not inside_paper_range(v, bounds)
        ]
        if vals:
            spans.append(f"{min(vals.values()):.2f}–{max(vals.values()):.2f}{_UNIT[metric]}")
    pos, orn = st["lin_pos_mm_range"], st["lin_orn_deg_range"]
    out.append(
        _verdict(
            "interpolation",
            robot,
            f"the median errors of linear interpolation lie in the paper's ranges, {pos[0]:.2f}–{pos[1]:.2f} mm and "
            f"{orn[0]:.2f}–{orn[1]:.2f}° (Appendix app:interp-quantitative; to its rounding)",
            checked - len(miss),
            checked,
            miss,
            measured=", ".join(spans),
        )
    )
    pairs = [
        (f, m, e["lin"][m], e["sph"][m])
        for f, e in fams.items()
        for m in ("pos_mm", "orn_deg")
        if e["lin"].get(m) and (e.get("sph") or {}).get(m)
    ]
    apart = [
        f"{_label(f)} {_NAME[m]}: lin {a['median']:.2f} vs sph {b['median']:.2f}"
        for f, m, a, b in pairs
        if not _overlap(a, b)
    ]
    lower = sum(a["median"] < b["median"] for _, _, a, b in pairs)
    out.append(
        _verdict(
            "interpolation",
            robot,
            "straight-line and spherical paths are statistically comparable (their 95 % CIs overlap) on most "
            'conditions: on more than half of the errors, this project\'s reading of "most" '
            "(Appendix app:interp-quantitative)",
            len(pairs) - len(apart),
            len(pairs),
            apart,
            holds=2 * (len(pairs) - len(apart)) > len(pairs),
            measured=f"straight-line median lower on {lower} of {len(pairs)}",
        )
    )
    paper = paper_values("interpolation_errors", robot)
    for f in [f for f, e in fams.items() if e["analytic_id"] == 0]:
        both = [(m, a, b) for g, m, a, b in pairs if g == f]
        ref = paper.get(f) or {}
        ref = [  # the paper's [median, low, high] as CI entries, per metric it reports for both methods
            tuple(dict(zip(("median", "ci_low", "ci_high"), ref[k][m])) for k in ("lin", "sph"))
            for m in ("pos_mm", "orn_deg")
            if ref.get("lin", {}).get(m) and ref.get("sph", {}).get(m) and None not in ref["lin"][m]
        ]
        theirs = (
            "the paper's CIs there overlap"
            if ref and any(_overlap(a, b) for a, b in ref)
            else "the paper's CIs there do not overlap"
            if ref
            else "the paper gives no CIs there"
        )
        miss = [
            f"{_NAME[m]}: lin {a['median']:.2f} vs sph {b['median']:.2f}"
            for m, a, b in both
            if not a["median"] < b["median"]
        ]
        out.append(
            _verdict(
                "interpolation",
                robot,
                "on the discrete (ID 0) condition straight-line paths have the lower median error than spherical "
                'ones (Appendix app:interp-quantitative: "especially on the UR5 under SE(3)")',
                len(both) - len(miss),
                len(both),
                miss,
                caveat=theirs
                + ("; here they do not" if all(not _overlap(a, b) for _, a, b in both) else "; here they overlap"),
            )
        )
    named = set(st["tau_p5_below_rand_text"].get(robot, []))
    everywhere = " and ".join(
        f"the {ROBOTS[r].label} under {_label(f)}" for r, fs in st["tau_p5_below_rand_text"].items() for f in fs
    )
    below = {
        f for f, e in fams.items() if e["tau_p5"] is not None and e["analytic_id"] > 0 and e["tau_p5"] < e["tau_rand"]
    }
    table = paper_values("interpolation_sensitivity", robot)
    in_table = [  # in the order of the families
        f for f in FAMILIES if (p := table.get(f)) and p["tau_p5"] is not None and p["tau_p5"] < p["tau_rand"]
    ]
    out.append(
        _verdict(
            "interpolation",
            robot,
            "τ_p5 falls below τ_rand on exactly the conditions the paper names (Appendix app:interp-disconnected, "
            f'"Hardest conditions": only {everywhere})',
            None,
            None,
            [
                f"{_label(f)}: " + ("below here, not named" if f in below else "named, not below here")
                for f in FAMILIES
                if f in below ^ named
            ],
            holds=below == named,
            caveat=(
                "the paper's Table tab:sensitivity has τ_p5 below τ_rand on " + ", ".join(_label(f) for f in in_table)
                if set(in_table) != named
                else ""
            ),
            measured="below on " + (", ".join(_label(f) for f in FAMILIES if f in below) or "none"),
        )
    )
    return out


BASELINES = ("mle_nn2", "mle_nn10", "pca90", "pca99", "twonn")  # the neighbourhood estimators of Table tab:id-full


def _drift_trend(conditions: list[tuple[str, dict]], key: str, analytic: str) -> float | None:
    """Spearman's rank correlation of the estimator ``key``'s shortfall (n − k minus its estimate) with n − k over
    ``conditions`` ((robot, row of estimates) pairs, n − k under the key ``analytic``); None with fewer than three
    valid conditions or a constant column."""
    pts = [(e[analytic], e[analytic] - e[key]) for _, e in conditions if e.get(key) is not None]
    if len(pts) < 3:
        return None
    rho = spearmanr(*zip(*pts)).statistic
    return None if rho != rho else float(rho)


def pooled_verdicts(id_results: dict, interp_results: dict) -> list[dict]:
    """The paper's statements about all conditions of both arms at once, on the arms that have each results file
    (``id_results`` / ``interp_results``: robot → ``intrinsic_dim.json`` / ``interpolation.json`` contents): the
    medians of ρ_med and ν_med over all conditions within ``FACTOR``× of the paper's (Section sec:interpolation),
    and the neighbourhood baselines' drift as a trend over the ID range (Appendix app:id-full-results: they "drift
    beyond rounding error as the intrinsic dimension grows"): the rank correlation of each baseline's shortfall
    with n − k over all conditions at least ``TREND`` (this project's threshold), beside the same correlation on
    the paper's Table tab:id-full. Each verdict carries ``robot`` None and ``robots``, the arms it pools."""
    out = []
    st = _statements()
    if interp_results:
        robots = list(interp_results)
        for key, name, ref, digits in (
            ("rho_med", "ρ_med", st["rho_pooled_median"], 3),
            ("nu_med", "ν_med", st["nu_pooled_median"], 2),
        ):
            vals = [e[key] for r in robots for e in interp_results[r]["families"].values() if e[key] is not None]
            med = float(np.median(vals))
            ratio = med / ref
            ok = 1 / FACTOR <= ratio <= FACTOR
            out.append(
                {
                    **_verdict(
                        "interpolation",
                        None,
                        f"the median of {name} over all conditions of both arms is within {FACTOR:g}× of the "
                        f"paper's {ref:.{digits}f} (Section sec:interpolation)",
                        None,
                        None,
                        [] if ok else [f"{med:.{digits}f} vs {ref:.{digits}f} (×{ratio:.2f})"],
                        holds=ok,
                        measured=f"{med:.{digits}f} over {len(vals)} conditions, ×{ratio:.2f}",
                    ),
                    "robots": robots,
                }
            )
    if id_results:
        robots = list(id_results)
        ours = [(r, e) for r in robots for e in id_results[r]["families"].values()]
        paper = [(r, e) for r in robots for e in paper_values("intrinsic_dimension_estimates", r).values()]
        trends = {k: (_drift_trend(ours, k, "analytic_id"), _drift_trend(paper, k, "analytic")) for k in BASELINES}
        fmt = lambda v: "–" if v is None else f"{v:.2f}"  # noqa: E731
        miss = [
            f"{ESTIMATOR_LABELS[k]}: {fmt(a)} (paper's table {fmt(b)})"
            for k, (a, b) in trends.items()
            if a is None or a < TREND
        ]
        out.append(
            {
                **_verdict(
                    "intrinsic_dim",
                    None,
                    "the neighbourhood baselines drift as the ID grows (Appendix app:id-full-results): over all "
                    "conditions of both arms, the rank correlation (Spearman) of each baseline's shortfall "
                    f"n − k − estimate with n − k is at least {TREND:g} (this project's threshold)",
                    len(BASELINES) - len(miss),
                    len(BASELINES),
                    miss,
                    measured=", ".join(f"{ESTIMATOR_LABELS[k]} {fmt(a)}" for k, (a, _) in trends.items()),
                ),
                "robots": robots,
            }
        )
    return out


def undertrained_cells(res: dict) -> list[dict]:
    """The size-ablation families of one arm's ``size_ablation.json`` whose largest-N model has not learned its
    family (:func:`ikgeo.analysis.size_ablation.undertrained`: an error more than ``UNDERTRAINED_RATIO`` × the
    jointly-trained model's), each ``{family, size, pos_mm, orn_deg, joint_pos_mm, joint_orn_deg, orn_of_random}``
    at the largest N, ``orn_of_random`` the orientation error over the median angle to a uniformly random
    rotation (:func:`ikgeo.analysis.size_ablation.random_rotation_median_deg`; 1 is no better than random)."""
    rand = random_rotation_median_deg()
    out = []
    for f in undertrained(res):
        e = res["families"][f]
        joint = e["joint"] or {}
        out.append(
            {
                "family": f,
                "size": e["sizes"][-1],
                "pos_mm": e["pos_mm"][-1],
                "orn_deg": e["orn_deg"][-1],
                "joint_pos_mm": joint.get("pos_mm"),
                "joint_orn_deg": joint.get("orn_deg"),
                "orn_of_random": None if e["orn_deg"][-1] is None else e["orn_deg"][-1] / rand,
            }
        )
    return out
