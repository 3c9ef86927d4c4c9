"""Which of the paper's claims hold in this run: one verdict per claim and arm (or per claim over both arms), read
from the results files.

:func:`scorecard` reads ``results/<preset>/<robot>/{intrinsic_dim,interpolation,samples,size_ablation}.json``
(written by the sections' pages) and returns a list of verdicts, each a dict with

* ``section``: the results file it rests on (``intrinsic_dim``, ``interpolation``, ``samples``,
  ``size_ablation``); ``robot`` (None for a claim over all conditions of both arms, whose verdict also has
  ``robots``, the arms it pools);
* ``claim``: the paper's claim in this project's words, with the test applied;
* ``passed`` / ``total``: conditions that meet it, of those it applies to (None for a claim about the arm as
  a whole);
* ``holds``: True / False, or None where the results file is missing;
* ``misses``: the conditions that do not meet it, named ("Line + Orientation: 4 vs 3");
* ``caveat``: what the verdict rests on where that weakens it (the size ablation's undertrained models), or "";
* ``measured``: the arm-specific value the test used or found ("K ≤ 24", "×42.7"), or "";
* ``status`` (added by :func:`scorecard` only): "" for a verdict the headline counts, or why it is set aside:
  :data:`UNTESTABLE` (a size-ablation claim resting on cells that have not learned their family) or
  :data:`TO_EXPLAIN` (a sample error far below the paper's).

The tests of :func:`id_verdicts`, :func:`interp_verdicts` and :func:`sample_verdicts` (which the training
history also applies to every checkpoint) are those the issues set as goals: Score-SVD† equal to n − k on every
condition, Score-SVD on the positive-dimensional ones, the canonical t inside the range of exact recovery,
saturation at n − k once K passes twice the ambient dimension, the baselines' drift at the highest and lowest
ID, linear-interpolation errors within 2× of the paper, τ above a random direction, the UR5 SE(3) ρ at least
10× (this project's threshold: the paper states none) below the arm's other conditions, and sample errors
within 2× of the paper. :func:`ablation_verdicts` holds the size-ablation findings of
:func:`ikgeo.analysis.size_ablation.findings`. The scorecard adds the paper's own statements, tested by
:mod:`ikgeo.analysis.paper_statements` and :mod:`ikgeo.analysis.level_coincidence` (whose functions it also
offers): :func:`sensitivity_verdicts` (the ν range, the range of linear-path errors, straight-line against spherical
paths, τ_p5 against τ_rand), :func:`paper_rule_verdicts` (Fig. fig:error-svd-tmid-lineplots-main: the level
where the ID estimate leaves n − k against the level where path errors reach their floor) and
:func:`pooled_verdicts` (the medians of ρ and ν over both arms, the baselines' drift as a trend over the ID
range).
"""

from __future__ import annotations

from collections.abc import Sequence

from ikgeo.analysis._verdicts import _NAME, _UNIT, CLOSE, FACTOR, _label, _verdict
from ikgeo.analysis.id_study import ESTIMATOR_LABELS
from ikgeo.analysis.level_coincidence import (
    FLOOR_FACTOR,
    error_floor_level,
    fig2_levels,
    paper_rule_verdicts,
    t_bar_margins,
)
from ikgeo.analysis.nu_comparison import nu_rows
from ikgeo.analysis.paper_statements import (
    TREND,
    pooled_verdicts,
    sensitivity_verdicts,
    undertrained_cells,
)
from ikgeo.analysis.size_ablation import findings
from ikgeo.analysis.t_bar_rule import divergence_level
from ikgeo.paths import read_results, results_dir, write_json
from ikgeo.presets import get_preset
from ikgeo.reference import paper_values
from ikgeo.robots import PAPER_ROBOTS, load_robot

__all__ = [
    "CLOSE",
    "FACTOR",
    "FLOOR_FACTOR",
    "PAGES",
    "RHO_GAP",
    "TO_EXPLAIN",
    "TREND",
    "UNTESTABLE",
    "divergence_level",
    "error_floor_level",
    "error_ratios",
    "fig2_levels",
    "nu_rows",
    "paper_rule_verdicts",
    "pooled_verdicts",
    "scorecard",
    "sensitivity_verdicts",
    "t_bar_margins",
    "undertrained_cells",
]

RHO_GAP = 10.0  # this project's threshold: a discrete condition's ρ_med this many times below the arm's others
UNTESTABLE = "not testable at `{preset}`"  # status of a verdict resting on undertrained size-ablation cells
TO_EXPLAIN = "a difference to explain"  # status of a sample-error verdict with an error far below the paper's


def id_verdicts(res: dict, robot: str) -> list[dict]:
    """Claims of Section "Recovering ID" on one arm's ``intrinsic_dim.json``."""
    fams, t = res["families"], res["params"]["t"]
    out = []
    for key, name, positive in (("score_svd_dagger", "Score-SVD†", False), ("score_svd", "Score-SVD", True)):
        use = {f: e for f, e in fams.items() if not positive or e["analytic_id"] > 0}
        miss = [
            f"{_label(f)}: {e[key]:g} vs {e['analytic_id']}"
            for f, e in use.items()
            if abs(e[key] - e["analytic_id"]) >= CLOSE
        ]
        scope = "positive-dimensional condition" if positive else "condition"
        out.append(
            _verdict(
                "intrinsic_dim",
                robot,
                f"{name} (median over targets) equals n − k on every {scope}",
                len(use) - len(miss),
                len(use),
                miss,
                measured=f"t = {t}, K = {res['params']['K']}",
            )
        )
    tv, miss = res["t_sweep"]["values"], []
    for f, s in res["t_sweep"]["families"].items():
        ok = [v for v, r in zip(tv, s["score_svd_dagger"]) if abs(r["median"] - fams[f]["analytic_id"]) < CLOSE]
        if t not in ok:
            miss.append(f"{_label(f)}: exact at t = " + (f"{min(ok)}–{max(ok)}" if ok else "none of the sweep"))
    out.append(
        _verdict(
            "intrinsic_dim",
            robot,
            "the canonical t lies inside the range of t where Score-SVD† is exact",
            len(fams) - len(miss),
            len(fams),
            miss,
            measured=f"t = {t}",
        )
    )
    kv = res["K_sweep"]["values"]
    ambient = len(next(iter(fams.values()))["spectrum_mean"])
    by = min((k for k in kv if k >= 2 * ambient), default=max(kv))
    miss = []
    for f, s in res["K_sweep"]["families"].items():
        exact = [abs(r["median"] - fams[f]["analytic_id"]) < CLOSE for r in s["score_svd_dagger"]]
        start = next((k for i, k in enumerate(kv) if all(exact[i:])), None)
        if start is None or start > by:
            miss.append(f"{_label(f)}: " + (f"exact from K = {start}" if start else "not exact at the largest K"))
    out.append(
        _verdict(
            "intrinsic_dim",
            robot,
            "Score-SVD† settles at n − k once K reaches twice the ambient "
            "dimension (the first K of the sweep at or above it) and stays there",
            len(fams) - len(miss),
            len(fams),
            miss,
            measured=f"K ≥ {by}",
        )
    )
    high = max(fams, key=lambda f: fams[f]["analytic_id"])
    low = min(fams, key=lambda f: fams[f]["analytic_id"])
    checks = [("mle_nn10", high, -1), ("pca90", high, -1), ("pca99", low, +1)]  # (estimator, family, direction)
    miss = []
    for key, f, sign in checks:
        v, a = fams[f][key], fams[f]["analytic_id"]
        if v is None or sign * (v - a) < CLOSE:
            miss.append(
                f"{ESTIMATOR_LABELS[key]} on {_label(f)}: " + ("no valid samples" if v is None else f"{v:g} vs {a}")
            )
    out.append(
        _verdict(
            "intrinsic_dim",
            robot,
            "the neighbourhood baselines drift: MLE and PCA (90 %) "
            "underestimate the highest dimension, PCA (99 %) overestimates the lowest",
            len(checks) - len(miss),
            len(checks),
            miss,
        )
    )
    return out


def error_ratios(section: str, res: dict, robot: str) -> list[dict]:
    """This run's median errors against the paper's, one row per family and metric the paper reports:
    ``{robot, section, family, metric ("pos_mm" / "orn_deg"), ours, paper, ratio}``. ``section``: "samples"
    (``samples.json`` against the paper's jointly-trained model) or "interpolation" (the linear paths of
    ``interpolation.json`` against Table tab:interp-full)."""

    if section not in ("samples", "interpolation"):
        raise ValueError(f"section must be 'samples' or 'interpolation', got {section!r}")
    table = paper_values("interpolation_errors", robot) if section == "interpolation" else None
    rows = []
    for f, e in res["families"].items():
        for metric in ("pos_mm", "orn_deg"):
            if section == "samples":
                ours, ref = e.get(metric), e.get(f"paper_{metric}")
            else:
                ours = (e["lin"].get(metric) or {}).get("median")
                ref = ((table.get(f) or {}).get("lin", {}).get(metric) or [None])[0]
            if ours is not None and ref:
                rows.append(
                    {
                        "robot": robot,
                        "section": section,
                        "family": f,
                        "metric": metric,
                        "ours": ours,
                        "paper": ref,
                        "ratio": ours / ref,
                    }
                )
    return rows


def _over_factor(ratios: list[dict], value_digits: int, ratio_digits: int) -> list[str]:
    """The rows of :func:`error_ratios` more than ``FACTOR``× the paper's, named ("Plane position: 1.23 vs 0.5 mm
    (×2.5)"), this run's error to ``value_digits`` and the ratio to ``ratio_digits`` decimals."""
    return [
        f"{_label(r['family'])} {_NAME[r['metric']]}: {r['ours']:.{value_digits}f} vs {r['paper']:g}"
        f"{_UNIT[r['metric']]} (×{r['ratio']:.{ratio_digits}f})"
        for r in ratios
        if r["ratio"] > FACTOR
    ]


def interp_verdicts(res: dict, robot: str) -> list[dict]:
    """Claims of Section "Linear latent interpolation" on one arm's ``interpolation.json``."""
    fams, out = res["families"], []
    ratios = error_ratios("interpolation", res, robot)
    miss = _over_factor(ratios, value_digits=2, ratio_digits=1)
    out.append(
        _verdict(
            "interpolation",
            robot,
            f"the median error of linear interpolation is within {FACTOR:g}× of the paper's on every condition",
            len(ratios) - len(miss),
            len(ratios),
            miss,
        )
    )
    pos = {f: e for f, e in fams.items() if e["analytic_id"] > 0}
    miss = [
        f"{_label(f)}: τ {e['tau_med']:.3f} vs random {e['tau_rand']:.3f}"
        for f, e in pos.items()
        if not (e["tau_med"] is not None and e["tau_med"] > e["tau_rand"])
    ]
    out.append(
        _verdict(
            "interpolation",
            robot,
            "the decoded motion lies in the tangent space: median τ above a "
            "random direction's √((n−k)/n) on every positive-dimensional condition",
            len(pos) - len(miss),
            len(pos),
            miss,
        )
    )
    discrete = [f for f, e in fams.items() if e["analytic_id"] == 0]
    for f in discrete:
        others = {g: e["rho_med"] for g, e in fams.items() if g != f}
        ratio = min(others.values()) / fams[f]["rho_med"] if fams[f]["rho_med"] else float("inf")
        out.append(
            _verdict(
                "interpolation",
                robot,
                "on a discrete (ID 0) condition the decoder is nearly constant: "
                f"ρ at least {RHO_GAP:g}× (this project's threshold) below every other condition of the arm",
                None,
                None,
                [] if ratio >= RHO_GAP else [f"{_label(f)}: ×{ratio:.1f}"],
                holds=bool(ratio >= RHO_GAP),
                measured=f"×{ratio:.1f}",
            )
        )
    return out


def sample_verdicts(res: dict, robot: str) -> list[dict]:
    """The sample-quality goal on one arm's ``samples.json`` (paper: Table tab:size-sweep-compare, joint). The test
    compares this run's median with the paper's value; the caveat says so, since the paper does not state which
    statistic its table holds, and, where ``samples.json`` holds each family's ``statistics`` (median, mean,
    90th percentile), on how many of the errors the paper's value lies above this run's mean and 90th percentile
    as well, where this run's error is lower whichever of the three the table holds."""
    ratios = error_ratios("samples", res, robot)
    miss = _over_factor(ratios, value_digits=1, ratio_digits=2)
    caveat = (
        "the test compares this run's median with the paper's value; Table tab:size-sweep-compare does not state "
        "whether its values are medians, means or another statistic"
    )
    stats = [(r["paper"], (res["families"][r["family"]].get("statistics") or {}).get(r["metric"])) for r in ratios]
    known = [(p, st) for p, st in stats if st is not None]
    if known:
        above = sum(p > max(st["median"], st["mean"], st["p90"]) for p, st in known)
        caveat += (
            f" (on {above} of {len(known)} errors the paper's value lies above this run's mean and 90th percentile too)"
        )
    return [
        _verdict(
            "samples",
            robot,
            f"the median error of DDIM samples is within {FACTOR:g}× of the paper's "
            "jointly-trained model on every family",
            len(ratios) - len(miss),
            len(ratios),
            miss,
            caveat=caveat,
        )
    ]


def ablation_verdicts(res: dict, robot: str) -> list[dict]:
    """The training-set-size findings of :func:`ikgeo.analysis.size_ablation.findings`."""
    return [
        _verdict(
            "size_ablation",
            robot,
            f["claim"],
            None,
            None,
            [] if f["holds"] else [f["evidence"]],
            holds=bool(f["holds"]),
            caveat=(
                "undertrained per-family models: " + ", ".join(_label(g) for g in f["undertrained"])
                if f["undertrained"]
                else ""
            ),
        )
        for f in findings(res)
    ]


def _set_aside(v: dict, res: dict, preset: str) -> dict:
    """``v`` with its ``status``: :data:`UNTESTABLE` for a size-ablation verdict resting on a family whose
    largest-N cell has not learned it (its caveat names them), :data:`TO_EXPLAIN` for a sample-error verdict
    with an error below 1 / ``FACTOR`` × the paper's (a smaller model far better than the paper's is a
    difference to explain, not a reproduction), named in its caveat."""
    status, caveat = "", v["caveat"]
    if v["section"] == "size_ablation" and v["caveat"]:
        status = UNTESTABLE.format(preset=preset)
    elif v["section"] == "samples" and v["holds"] is not None:
        low = [r for r in error_ratios("samples", res, v["robot"]) if r["ratio"] < 1 / FACTOR]
        note = ""
        if low and v["holds"]:  # a miss stays a miss; a pass with such an error is not counted as one
            status = TO_EXPLAIN
            note = (
                f"{len(low)} error{'s are' if len(low) > 1 else ' is'} below 1/{FACTOR:g} of the paper's ("
                + ", ".join(f"{_label(r['family'])} {_NAME[r['metric']]} ×{r['ratio']:.2f}" for r in low)
                + ")"
            )
        caveat = "; ".join(x for x in (caveat, note) if x)
    return {**v, "status": status, "caveat": caveat}


# results file -> the function that turns it into verdicts (file contents, robot)
VERDICTS = {
    "intrinsic_dim": id_verdicts,
    "interpolation": interp_verdicts,
    "samples": sample_verdicts,
    "size_ablation": ablation_verdicts,
}


# results file -> the book page (``book/results/<page>_<robot>``) that shows its evidence
PAGES = {
    "intrinsic_dim": "intrinsic_dimension",
    "interpolation": "interpolation",
    "samples": "diffusion",
    "size_ablation": "size_ablation",
}


def scorecard(preset: str = "cpu", robots: Sequence[str] | None = None, write: bool = False) -> list[dict]:
    """Every verdict for ``robots`` (a list of names; default: the paper's two) at ``preset``: per arm, those of
    :data:`VERDICTS` section by section, then :func:`sensitivity_verdicts` and :func:`paper_rule_verdicts`; then
    :func:`pooled_verdicts` over the arms; each with its ``status`` (:func:`_set_aside`). A missing results file
    gives one verdict with ``holds`` None for its section. ``write``: also save them, with the preset and robots,
    to ``results/<preset>/summary.json``."""

    get_preset(preset)
    if isinstance(robots, str) or (robots is not None and not len(robots)):
        raise ValueError(f"robots must be a non-empty list of robot names, got {robots!r}")
    robots = list(PAPER_ROBOTS if robots is None else robots)
    out, kept = [], {section: {} for section in VERDICTS}
    for robot in robots:
        load_robot(robot)
        for section, make in VERDICTS.items():
            res = read_results(preset, robot, section)
            if res is None:
                missing = _verdict(section, robot, f"(no {section}.json: run this section first)", None, None, [])
                out.append({**missing, "holds": None, "status": ""})
                continue
            kept[section][robot] = res
            out.extend(_set_aside(v, res, preset) for v in make(res, robot))
        interp, ids = kept["interpolation"].get(robot), kept["intrinsic_dim"].get(robot)
        if interp is not None:
            out.extend({**v, "status": ""} for v in sensitivity_verdicts(interp, robot))
            if ids is not None:
                out.extend({**v, "status": ""} for v in paper_rule_verdicts(ids, interp, robot))
    out.extend({**v, "status": ""} for v in pooled_verdicts(kept["intrinsic_dim"], kept["interpolation"]))
    if write:
        write_json(
            results_dir(preset) / "summary.json", {"preset": preset, "robots": robots, "verdicts": out}, indent=2
        )
    return out
