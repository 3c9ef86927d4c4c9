"""The numbers the paper reported, as data (``paper.yaml``), for side-by-side tables."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import yaml

__all__ = ["paper_reference"]


@lru_cache(maxsize=1)
def paper_reference() -> dict:
    """The parsed contents of ``ikgeo/reference/paper.yaml`` (read once)."""
    with open(Path(__file__).with_name("paper.yaml"), encoding="utf-8") as f:
        return yaml.safe_load(f)
