"""Where things live: the repository, results, models and cache (each overridable by env)."""

from __future__ import annotations

import json
import os
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def results_dir(preset: str, robot: str | None = None) -> Path:
    """``$IKGEO_RESULTS`` or ``results/`` in the repo, then ``<preset>/<robot>`` (``<preset>`` for files that cover
    every arm, robot None)."""
    root = Path(os.environ.get("IKGEO_RESULTS", REPO / "results")) / preset
    return root if robot is None else root / robot


def write_json(path: Path, payload, indent: int = 1) -> Path:
    """Write ``payload`` as JSON to ``path`` atomically (temp file + rename): never a half-written file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")  # per process: two writers never share a temp file
    tmp.write_text(json.dumps(payload, indent=indent) + "\n")
    os.replace(tmp, path)
    return path


def write_results(preset: str, robot: str, section: str, payload: dict) -> Path:
    """Write ``results/<preset>/<robot>/<section>.json`` atomically."""
    return write_json(results_dir(preset, robot) / f"{section}.json", payload)


def read_results(preset: str, robot: str, section: str) -> dict | None:
    """``results/<preset>/<robot>/<section>.json`` as written by :func:`write_results`, or None if it is missing."""
    path = results_dir(preset, robot) / f"{section}.json"
    return json.loads(path.read_text()) if path.exists() else None
