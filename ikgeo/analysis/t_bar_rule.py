"""The paper's rule for the inversion level t̄ of the interpolation tables, read off this run's ID study.

The paper's Fig. fig:error-svd-tmid-lineplots-main marks with a dotted line "the noise level at which the estimated
ID begins to diverge from the analytical ID", and its Fig. fig:interp-noise-ablation says the same dotted line marks
the t̄ of Table tab:interp-full. This project reads "begins to diverge" as the first level of the ID study's t sweep,
at or above the canonical t, whose Score-SVD† estimate (a median over targets) lies ``CLOSE`` (half a dimension) or more from
n − k: the first level after the run of exact levels that holds the canonical t. The rule looks at the dimension
estimate only, never at an interpolation error.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["CLOSE", "divergence_level", "divergence_levels", "table_levels"]

CLOSE = 0.5  # an ID estimate (a median over targets) counts as exact within this of n − k


def divergence_level(
    values: Sequence[int], estimates: Sequence[float | None], analytic: float, t_canonical: int
) -> int | None:
    """The noise level where a Score-SVD† sweep over t leaves the analytic ID: the first swept t at or above the
    canonical ``t_canonical`` whose estimate (a median over targets) lies ``CLOSE`` or more from ``analytic``
    (n − k), i.e. the first t after the run of exact levels that contains the canonical t. ``values``: the swept
    t, ascending; ``estimates``: one per t (None counts as not exact). None when the estimate stays exact to the
    end of the sweep."""
    for t, d in zip(values, estimates):
        if t >= t_canonical and (d is None or abs(d - analytic) >= CLOSE):
            return t
    return None


def divergence_levels(id_result: dict) -> dict[str, int | None]:
    """:func:`divergence_level` of every family of an ID study's result (``intrinsic_dim.json``), on its t sweep
    (family → level, None where Score-SVD† never leaves n − k)."""
    sweep, t0 = id_result["t_sweep"], id_result["params"]["t"]
    return {
        f: divergence_level(
            sweep["values"],
            [r["median"] for r in e["score_svd_dagger"]],
            id_result["families"][f]["analytic_id"],
            t0,
        )
        for f, e in sweep["families"].items()
    }


def table_levels(id_result: dict, T: int) -> dict[str, int]:
    """The t̄ of each family's interpolation table: its :func:`~ikgeo.analysis.t_bar_rule.divergence_levels` level, at most T − 1, and T − 1
    (full inversion) where the estimate never leaves n − k on the sweep."""
    return {f: min(T - 1, T - 1 if t is None else t) for f, t in divergence_levels(id_result).items()}
