"""ν, the decoded paths' joint speed per unit α, of this run beside the paper's (Table tab:sensitivity and the
range of Section sec:interpolation), split into the pieces ν = ρ ‖x_b − x_a‖, and across the two inversion
levels the interpolation study compares on its held-out targets (the paper's t̄ rule and the lowest-error level).
The summary's ν evidence and the interpolation page's comparison of the two levels both read these rows."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ikgeo.analysis._verdicts import inside_paper_range
from ikgeo.reference import paper_reference, paper_values

__all__ = ["comparison_rows", "level_effect", "nu_rows"]


def _statements() -> dict:
    """The interpolation study's numbers as the paper's text states them (``paper.yaml``)."""
    return paper_reference()["interpolation_statements"]


def _separation(rho: float | None, nu: float | None) -> float | None:
    """ν_med / ρ_med: close to the median latent separation ‖x_b − x_a‖ of the endpoint pairs, since
    ν = ρ ‖x_b − x_a‖ at every sample of a path; None where ρ_med is 0 or missing."""
    return nu / rho if rho and nu is not None else None


def nu_rows(res: dict, robot: str) -> list[dict]:
    """ν_med of every condition of one arm's ``interpolation.json`` beside the paper's (Table tab:sensitivity), with
    the pieces ν = ρ ‖x_b − x_a‖ splits into: ``{robot, family, t_bar, nu, paper_nu, rho, paper_rho, sep,
    paper_sep, latent_distance, inside, lowest}``, ``sep`` = ν_med / ρ_med (:func:`_separation`, the paper's too),
    ``latent_distance`` the measured median ‖x_b − x_a‖, ``inside``: ν_med within the paper's per-condition range
    (Section sec:interpolation, to its rounding), and ``lowest`` the lowest-error comparison on the held-out targets
    (``{t_bar, nu, latent_distance, rho, table_nu, table_latent_distance, table_rho}``; None where the study ran
    without it)."""
    table, bounds = paper_values("interpolation_sensitivity", robot), _statements()["nu_range"]
    rows = []
    for f, e in res["families"].items():
        p = table.get(f) or {}
        rows.append(
            {
                "robot": robot,
                "family": f,
                "t_bar": e["t_bar"],
                "nu": e["nu_med"],
                "paper_nu": p.get("nu_med"),
                "rho": e["rho_med"],
                "paper_rho": p.get("rho_med"),
                "sep": _separation(e["rho_med"], e["nu_med"]),
                "paper_sep": _separation(p.get("rho_med"), p.get("nu_med")),
                "latent_distance": e.get("latent_distance_med"),
                "inside": e["nu_med"] is not None and inside_paper_range(e["nu_med"], bounds),
                "lowest": _lowest(e.get("lowest_error")),
            }
        )
    return rows


def _lowest(low: dict | None) -> dict | None:
    """The ν pieces of one condition's lowest-error comparison (``lowest_error`` of ``interpolation.json``)."""
    if low is None:
        return None
    table = low["at_table_t_bar"]
    return {
        "t_bar": low["t_bar"],
        "nu": low["nu_med"],
        "rho": low["rho_med"],
        "latent_distance": low["latent_distance_med"],
        "table_nu": table["nu_med"],
        "table_rho": table["rho_med"],
        "table_latent_distance": table["latent_distance_med"],
    }


def comparison_rows(res: dict) -> list[dict]:
    """``{family, t_bar, lowest}`` of every condition of one arm's ``interpolation.json``: the fields of
    :func:`nu_rows` that :func:`level_effect` reads, without the paper's table (any robot)."""
    return [
        {"family": f, "t_bar": e["t_bar"], "lowest": _lowest(e.get("lowest_error"))} for f, e in res["families"].items()
    ]


def level_effect(rows: Sequence[dict]) -> dict | None:
    """What moving t̄ from the table's level to the lowest-error level does to ν on the held-out targets of the
    lowest-error comparison, over the rows (of :func:`nu_rows` or :func:`comparison_rows`) that carry one; None
    where none does. ``tested``, ``same`` and ``differ``: the rows, those whose two levels coincide and the others;
    ``levels``: the lowest-error levels where they differ; ``factors``: the median over ``differ`` of the
    per-condition ratios lowest-error / table of ν_med (``nu``), ‖x_b − x_a‖ (``latent_distance``) and ρ_med
    (``rho``), None without a positive ratio; ``larger``: the ``differ`` rows whose ν_med is larger at the
    lowest-error level, ``larger_separation`` those of them whose separation is larger too; per level (``table``,
    ``lowest``): ``inside`` and ``above``, how many ν_med lie inside the paper's per-condition range (to its
    rounding) and above its upper end, and ``median_nu``; ``outside_both`` and ``outside_lowest_only``: the rows
    whose ν_med lies outside the range at both levels, and at the lowest-error level only."""
    tested = [r for r in rows if r.get("lowest") is not None]
    if not tested:
        return None
    bounds = _statements()["nu_range"]
    differ = [r for r in tested if r["lowest"]["t_bar"] != r["t_bar"]]
    keys = {"table": "table_nu", "lowest": "nu"}

    def factor(key: str) -> float | None:
        pairs = [(r["lowest"][f"table_{key}"], r["lowest"][key]) for r in differ]
        ratios = [b / a for a, b in pairs if a and b is not None and b / a > 0]
        return float(np.median(ratios)) if ratios else None

    def out_at(r: dict, level: str) -> bool:
        return not inside_paper_range(r["lowest"][keys[level]], bounds)

    larger = [r for r in differ if r["lowest"]["nu"] > r["lowest"]["table_nu"]]
    return {
        "tested": tested,
        "same": [r for r in tested if r["lowest"]["t_bar"] == r["t_bar"]],
        "differ": differ,
        "levels": sorted({r["lowest"]["t_bar"] for r in differ}),
        "factors": {k: factor(k) for k in ("nu", "latent_distance", "rho")},
        "larger": larger,
        "larger_separation": [
            r for r in larger if r["lowest"]["latent_distance"] > r["lowest"]["table_latent_distance"]
        ],
        "inside": {lv: sum(not out_at(r, lv) for r in tested) for lv in keys},
        "above": {lv: sum(r["lowest"][k] > bounds[1] for r in tested) for lv, k in keys.items()},
        "median_nu": {lv: float(np.median([r["lowest"][k] for r in tested])) for lv, k in keys.items()},
        "outside_both": [r for r in tested if out_at(r, "lowest") and out_at(r, "table")],
        "outside_lowest_only": [r for r in tested if out_at(r, "lowest") and not out_at(r, "table")],
    }
