"""Where the training history keeps each checkpoint's three results, and when it reads them back: one file per
checkpoint (:func:`stored_results_file`), each result under a key (:func:`study_keys`) and beside the
fingerprints of the code that measured it (``study_code``, :mod:`ikgeo.code_keys`). A kept result is read back
(:func:`read_stored`) only while its key matches and the package still holds every recorded fingerprint."""

from __future__ import annotations

import hashlib
import json
import warnings
from pathlib import Path

from ikgeo.analysis.checkpoints import Checkpoint
from ikgeo.code_keys import current_fingerprints, missing
from ikgeo.data import DATA_VERSION
from ikgeo.paths import cache_dir, read_sealed_json, results_dir, write_sealed_json

__all__ = ["STUDIES", "current_code", "read_code", "read_stored", "stored_results_file", "study_keys", "write_stored"]

# the three studies measured at every checkpoint, by the name of their results file
STUDIES = ("samples", "intrinsic_dim", "interpolation")


def study_keys(ck: Checkpoint, seed: int, kw: dict) -> dict[str, str]:
    """Cache key of each of one checkpoint's three results (study name → key): its sha256, the seed, that study's
    parameters and the data version. The code each result was measured with is kept beside it (``study_code``) and
    checked on reading (:func:`read_stored`)."""
    return {
        study: hashlib.sha256(
            json.dumps([ck.sha256, seed, kw.get(study, {}), DATA_VERSION], sort_keys=True, default=list).encode()
        ).hexdigest()[:16]
        for study in STUDIES
    }


def stored_results_file(
    robot: str, preset: str, ck: Checkpoint, seed: int = 0, study_parameters: dict | None = None
) -> Path:
    """Where one checkpoint's three results are kept. At the default study (seed 0, no ``study_parameters``) they
    are committed beside the run's results, ``results/<preset>/<robot>/history/<step>-<sha256[:12]>.json``, so a
    fresh clone does not measure the earlier checkpoints again (tens of minutes each at ``cpu``); any other
    study's go to the cache, ``$IKGEO_CACHE/history/<robot>-<preset>/results-<hash>.json``
    (the hash of the checkpoint's sha256, the seed and the parameters)."""

    if seed == 0 and not study_parameters:
        return results_dir(preset, robot) / "history" / f"{ck.step:07d}-{ck.sha256[:12]}.json"
    name = hashlib.sha256(json.dumps([ck.sha256, seed, study_parameters], sort_keys=True, default=list).encode())
    return cache_dir() / "history" / f"{robot}-{preset}" / f"results-{name.hexdigest()[:16]}.json"


def read_stored(path: Path, keys: dict[str, str], current: set[str] | None = None) -> dict:
    """The results kept at ``path`` (study name → result) of the studies whose kept key equals ``keys``' and whose
    recorded code (``study_code``: the fingerprints of every function the study ran, :mod:`ikgeo.code_keys`) the
    package still holds (``current``, default :func:`ikgeo.code_keys.current_fingerprints`). The others are
    missing: their checkpoint, parameters, data version or code differ, so they must be measured again. Empty
    when there is no file, and when the file no longer matches the content hash recorded when it was written
    (:func:`ikgeo.paths.read_sealed_json`, which says so in one line)."""
    kept = read_sealed_json(path, "kept training-history result")
    if kept is None:
        return {}
    current = current_fingerprints() if current is None else current
    code = kept.get("study_code", {})
    return {
        name: kept[name]
        for name in STUDIES
        if kept.get("study_keys", {}).get(name) == keys[name] and name in code and not missing(code[name], current)
    }


def read_code(path: Path) -> dict[str, list[str]]:
    """The ``study_code`` kept at ``path`` (study name → fingerprints), empty when there is no (intact) file."""
    return (_read_quietly(path) or {}).get("study_code", {})


def _read_quietly(path: Path) -> dict | None:
    """:func:`ikgeo.paths.read_sealed_json` without its warning (:func:`read_stored` gives it once per file)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return read_sealed_json(path)


def write_stored(path: Path, keys: dict[str, str], ck: Checkpoint, res: dict, code: dict[str, list[str]]) -> None:
    """Keep one checkpoint's three results ``res`` at ``path`` with their ``keys`` and ``code`` (sealed: a later
    edit or damage makes :func:`read_stored` measure them again)."""
    write_sealed_json(
        path,
        {
            "study_keys": keys,
            "study_code": {k: code[k] for k in STUDIES},
            "step": ck.step,
            "sha256": ck.sha256,
            **{k: res[k] for k in STUDIES},
        },
    )


def current_code(robot: str, preset: str, study: str, current: set[str]) -> list[str] | None:
    """A ``study_code`` record of ``study`` kept for ``robot`` at ``preset`` (committed or cached) that the package's
    code still holds: what the study runs today, for a result read from a section's results file (measured by the
    page, not under a trace). None when no kept record is current."""
    folders = (results_dir(preset, robot) / "history", cache_dir() / "history" / f"{robot}-{preset}")
    for file in (f for folder in folders if folder.exists() for f in sorted(folder.glob("*.json"))):
        code = read_code(file).get(study)
        if code and not missing(code, current):
            return code
    return None
