"""The shape of one verdict of :mod:`ikgeo.analysis.scorecard` and the tolerances its tests share, kept apart so
that the scorecard's per-section tests and :mod:`ikgeo.analysis.paper_statements` both build on them."""

from __future__ import annotations

from collections.abc import Sequence

from ikgeo.analysis.t_bar_rule import CLOSE
from ikgeo.constraints import FAMILIES

__all__ = ["CLOSE", "FACTOR", "inside_paper_range"]

_UNIT = {"pos_mm": " mm", "orn_deg": "°"}
_NAME = {"pos_mm": "position", "orn_deg": "orientation"}
FACTOR = 2.0  # an error "within 2× of the paper": this run ≤ FACTOR × the paper's value


def _verdict(
    section: str,
    robot: str | None,
    claim: str,
    passed: int | None,
    total: int | None,
    misses: list[str],
    holds: bool | None = None,
    caveat: str = "",
    measured: str = "",
) -> dict:
    return {
        "section": section,
        "robot": robot,
        "claim": claim,
        "passed": passed,
        "total": total,
        "holds": (passed == total) if holds is None else holds,
        "misses": misses,
        "caveat": caveat,
        "measured": measured,
    }


def _label(fam: str) -> str:
    return FAMILIES[fam].label


def inside_paper_range(value: float, bounds: Sequence[float], digits: int = 2) -> bool:
    """``value`` inside the paper's range ``bounds`` (low, high) to the paper's rounding: half a unit of its last
    (``digits``-th) decimal either side, so that a value the paper would print as its end point counts as inside."""
    half = 0.5 * 10.0**-digits
    return bounds[0] - half <= value < bounds[1] + half
