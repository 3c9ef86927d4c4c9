"""The claim of the paper's Fig. fig:error-svd-tmid-lineplots-main and Section sec:interpolation that two noise
levels coincide: where the Score-SVD† estimate leaves the analytic ID on the t sweep, and where the decoded
straight-line paths' error reaches its floor on the t̄ sweep. The levels of each condition, and the verdict on one
arm; and how clearly that sweep picks its lowest-error level (:func:`t_bar_margins`)."""

from __future__ import annotations

from collections.abc import Sequence

from ikgeo.analysis._verdicts import _label, _verdict
from ikgeo.analysis.t_bar_rule import divergence_level

__all__ = ["FLOOR_FACTOR", "error_floor_level", "fig2_levels", "paper_rule_verdicts", "t_bar_margins"]

FLOOR_FACTOR = 1.5  # this project's threshold: a path error at its floor is within 1.5× of its lowest on the t̄ grid


def error_floor_level(
    grid: Sequence[int], medians: Sequence[Sequence[float]], factor: float = FLOOR_FACTOR
) -> int | None:
    """The lowest inversion level t̄ of ``grid`` (ascending) at which the path error has reached its floor for all
    pairs: every separation percentile's median error (``medians``: one row per t̄, one column per percentile)
    within ``factor`` × its own lowest value over the grid, the paper's "interpolation error drops to near zero
    across all pairs" (Section sec:interpolation). None for an empty grid."""
    if not len(grid):
        return None
    cols = list(zip(*medians))
    floor = [min(c) for c in cols]
    for i, t in enumerate(grid):
        if all(row <= factor * low for row, low in zip(medians[i], floor)):
            return t
    return None


def fig2_levels(id_res: dict, interp_res: dict) -> list[dict]:
    """Per condition of one arm, the two levels the paper's Fig. fig:error-svd-tmid-lineplots-main says coincide:
    ``{family, divergence}`` (:func:`divergence_level` on the t sweep of ``intrinsic_dim.json``), ``floor``
    (:func:`error_floor_level` on the t̄ sweep of ``interpolation.json``), ``window`` (the t̄ grid levels one step
    below and above the floor) and ``coincide`` (the divergence level inside that window; None where Score-SVD†
    never leaves n − k on the sweep, or the t̄ sweep has fewer than two levels)."""
    sweep, t0 = id_res["t_sweep"], id_res["params"]["t"]
    rows = []
    for f, e in interp_res["families"].items():
        if f not in sweep["families"]:
            continue
        est = [r["median"] for r in sweep["families"][f]["score_svd_dagger"]]
        div = divergence_level(sweep["values"], est, id_res["families"][f]["analytic_id"], t0)
        grid = list(e["sweep"]["t_bar"])
        floor = error_floor_level(grid, e["sweep"]["median"]) if len(grid) > 1 else None
        window = None
        if floor is not None:
            i = grid.index(floor)
            window = (grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)])
        rows.append(
            {
                "family": f,
                "divergence": div,
                "floor": floor,
                "window": window,
                "coincide": None if div is None or window is None else window[0] <= div <= window[1],
            }
        )
    return rows


def paper_rule_verdicts(id_res: dict, interp_res: dict, robot: str) -> list[dict]:
    """Fig. fig:error-svd-tmid-lineplots-main and Section sec:interpolation on one arm: the level where Score-SVD†
    leaves n − k coincides with the level where the linear-path error reaches its floor, within one step of the
    t̄ grid (:func:`fig2_levels`). Conditions where either level is undefined are named in the caveat and not
    counted. Empty when the t̄ sweep has a single level (nothing to compare)."""
    rows = fig2_levels(id_res, interp_res)
    if not rows or all(r["floor"] is None for r in rows):
        return []
    used = [r for r in rows if r["coincide"] is not None]
    skipped = [r for r in rows if r["coincide"] is None]
    return [
        _verdict(
            "interpolation",
            robot,
            "the noise level where Score-SVD† leaves n − k coincides with the level where the linear-path error "
            "reaches its floor (Fig. fig:error-svd-tmid-lineplots-main): within one step of the t̄ grid, the floor "
            f"being the lowest t̄ with every pair percentile within {FLOOR_FACTOR:g}× of its lowest error (this "
            "project's threshold)",
            sum(r["coincide"] for r in used),
            len(used),
            [
                f"{_label(r['family'])}: leaves at t = {r['divergence']}, floor at t̄ = {r['floor']}"
                for r in used
                if not r["coincide"]
            ],
            caveat="; ".join(
                f"{_label(r['family'])}: "
                + ("Score-SVD† never leaves n − k on the sweep" if r["divergence"] is None else "no t̄ sweep")
                + ", not counted"
                for r in skipped
            ),
            measured="leaves / floor: "
            + ", ".join(f"{_label(r['family'])} {r['divergence'] or '–'} / {r['floor'] or '–'}" for r in rows),
        )
    ]


def t_bar_margins(res: dict) -> list[dict]:
    """How clearly the t̄ sweep of ``interpolation.json`` picks each family's lowest-error level
    (``lowest_error.t_bar``, chosen on the sweep's targets): one row per family with ``family``, ``t_bar`` (the
    table's level), ``lowest_error`` (the lowest-error level), ``runner_up`` (the other grid level with the
    lowest sweep median) and ``margin``, the runner-up's sweep median (``sweep.all``) over the lowest-error one's
    minus 1 (0.05 = 5 % higher). ``lowest_error``, ``runner_up`` and ``margin`` are None where the family has no
    lowest-error comparison or its sweep has a single level."""
    rows = []
    for f, e in res["families"].items():
        medians = {int(k): v for k, v in e["sweep"]["all"].items()}
        best = (e.get("lowest_error") or {}).get("t_bar")
        others = sorted((t for t in medians if t != best), key=medians.get)
        weighed = best in medians and bool(others)
        rows.append(
            {
                "family": f,
                "t_bar": e["t_bar"],
                "lowest_error": best,
                "runner_up": others[0] if weighed else None,
                "margin": medians[others[0]] / medians[best] - 1 if weighed and medians[best] else None,
            }
        )
    return rows
