"""Where things live: the repository, results, models and cache (each overridable by env)."""

from __future__ import annotations

import os
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def results_dir(preset: str, robot: str) -> Path:
    """``$IKGEO_RESULTS`` or ``results/`` in the repo, then ``<preset>/<robot>``."""
    return Path(os.environ.get("IKGEO_RESULTS", REPO / "results")) / preset / robot
