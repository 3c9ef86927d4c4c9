"""ν across the two inversion levels (ikgeo.analysis.nu_comparison.level_effect), on hand-made rows whose answers
are known."""

import pytest

from ikgeo.analysis.nu_comparison import comparison_rows, level_effect
from ikgeo.reference import paper_reference


def _row(family: str, t_bar: int, low_t: int, table: tuple, low: tuple) -> dict:
    """One condition: (ν_med, ρ_med, ‖x_b − x_a‖) at the table's level and at the lowest-error level."""
    return {
        "family": family,
        "t_bar": t_bar,
        "lowest": {
            "t_bar": low_t,
            **dict(zip(("nu", "rho", "latent_distance"), low)),
            **dict(zip(("table_nu", "table_rho", "table_latent_distance"), table)),
        },
    }


def test_level_effect_counts_and_factors():
    hi = paper_reference()["interpolation_statements"]["nu_range"][1]
    rows = [
        _row("plane", 60, 99, (1.0, 0.5, 2.0), (3.0, 0.5, 6.0)),  # ν ×3 from the separation
        _row("line", 70, 70, (1.2, 0.5, 2.4), (1.2, 0.5, 2.4)),  # levels coincide
        _row("se3", 99, 50, (hi + 1, 0.4, 2.0), (hi + 0.5, 0.2, 2.0 * (hi + 0.5) / (hi + 1) / 0.5)),  # ν lower
        {"family": "position", "t_bar": 60, "lowest": None},  # no comparison: left out
    ]
    e = level_effect(rows)
    assert [r["family"] for r in e["tested"]] == ["plane", "line", "se3"]
    assert [r["family"] for r in e["same"]] == ["line"]
    assert [r["family"] for r in e["differ"]] == ["plane", "se3"] and e["levels"] == [50, 99]
    assert [r["family"] for r in e["larger"]] == ["plane"] and [r["family"] for r in e["larger_separation"]] == [
        "plane"
    ]
    assert e["factors"]["rho"] == pytest.approx((1.0 + 0.5) / 2)
    assert e["factors"]["nu"] == pytest.approx((3.0 + (hi + 0.5) / (hi + 1)) / 2)
    assert e["inside"] == {"table": 2, "lowest": 1} and e["above"] == {"table": 1, "lowest": 2}
    assert e["median_nu"] == {"table": pytest.approx(1.2), "lowest": pytest.approx(hi + 0.5)}
    assert [r["family"] for r in e["outside_both"]] == ["se3"]
    assert [r["family"] for r in e["outside_lowest_only"]] == ["plane"]
    assert level_effect(rows[3:]) is None


def test_comparison_rows_read_the_lowest_error_entry():
    summary = {"rho_med": 0.5, "nu_med": 1.0, "latent_distance_med": 2.0}
    res = {"families": {"plane": {"t_bar": 60, "lowest_error": {"t_bar": 99, **summary, "at_table_t_bar": summary}},
                        "line": {"t_bar": 70}}}  # fmt: skip
    rows = comparison_rows(res)
    assert rows[0]["lowest"] == {"t_bar": 99, "nu": 1.0, "rho": 0.5, "latent_distance": 2.0, "table_nu": 1.0,
                                 "table_rho": 0.5, "table_latent_distance": 2.0}  # fmt: skip
    assert rows[1] == {"family": "line", "t_bar": 70, "lowest": None}
