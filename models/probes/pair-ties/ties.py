"""How much do the interpolation study's endpoint pairs depend on the last bits of the held-out solutions?

The study (``ikgeo.analysis.interp_study``) takes, at each target, the pairs whose joint-space separations lie
nearest the percentiles of ``PERCENTILES`` (``select_pairs``). This picks them twice with the study's own
targets and seeded subsampling: once from the held-out solutions as built, once from the same solutions with
every coordinate moved by one ulp in a random direction (``np.nextafter``), and counts the pairs that differ.
No model is needed.

    python models/probes/pair-ties/ties.py

Writes ties.json beside this file: per robot and family, ``changed`` and ``pairs``. A few seconds per robot.
The README ("Results files") and the book's discussion read the counts. The committed ties.json was measured
on the Franka's held-out set as the committed results were built (``NPY_DISABLE_CPU_FEATURES="X86_V4
AVX512_ICL"``, see the README); on an AVX-512 build of it the Franka's total reads 75 instead of 72.
"""

from pathlib import Path

import numpy as np

from ikgeo import data
from ikgeo.analysis.interpolation import select_pairs
from ikgeo.constraints import FAMILY_NAMES
from ikgeo.paths import write_json
from ikgeo.presets import get_preset

HERE = Path(__file__).resolve().parent
PRESET = get_preset("cpu")


def count_changed(robot: str, seed: int = 0) -> dict:
    """Per family: how many of the study's pairs another ulp of every solution changes, and of how many."""
    ev = data.build(robot, PRESET, "eval", progress=False)
    as_built, moved = np.random.default_rng(seed), np.random.default_rng(seed)  # the study's one stream, twice
    direction = np.random.default_rng(1)
    out = {}
    for fam in FAMILY_NAMES:
        tids = [t for t in ev.family_targets(fam)[: PRESET.data.eval_targets] if len(ev.solutions_of(t)) >= 2]
        changed = pairs = 0
        for t in tids:
            q = ev.solutions_of(t)
            q_moved = np.nextafter(q, np.where(direction.random(q.shape) < 0.5, -np.inf, np.inf))
            a, _ = select_pairs(q, rng=as_built)
            b, _ = select_pairs(q_moved, rng=moved)
            changed += int((np.abs(a - b).max(axis=(1, 2)) > 1e-9).sum())
            pairs += len(a)
        out[fam] = {"changed": changed, "pairs": pairs}
    return out


if __name__ == "__main__":
    result = {robot: count_changed(robot) for robot in ("ur5", "panda")}
    for robot, fams in result.items():
        total = sum(f["changed"] for f in fams.values()), sum(f["pairs"] for f in fams.values())
        print(robot, {k: f"{v['changed']}/{v['pairs']}" for k, v in fams.items()}, f"all: {total[0]}/{total[1]}")
    write_json(HERE / "ties.json", result)
