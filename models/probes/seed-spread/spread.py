"""How much does a Score-SVD† verdict depend on the random draws? The ID study's estimate (t = 15, K = 50, median
over 5 samples at each of 15 held-out targets, then over targets) repeated with other seeds on the same weights:

* ``perturbations``: the study's own samples (its selection seed 0), 20 perturbation seeds (1000 … 1019);
* ``both``: 20 seeds for the sample selection (100 … 119) and the perturbations (1000 … 1019).

    python models/probes/seed-spread/spread.py panda                      # the committed checkpoint
    python models/probes/seed-spread/spread.py panda old-ema.pt -280k     # another one, e.g. from git history

Writes <robot><tag>.json beside this file: per family, each seed's median and per-target medians. One torch
thread, ≈ 4 min per robot on the 2-core machine. models/README.md ("How much a verdict depends on the draws")
reads the results.
"""

import sys
from pathlib import Path

import numpy as np
import torch

import ikgeo
from ikgeo import data
from ikgeo.analysis import score_svd
from ikgeo.analysis.id_study import select_samples
from ikgeo.constraints import FAMILY_NAMES
from ikgeo.paths import write_json
from ikgeo.presets import get_preset

torch.set_num_threads(1)
HERE = Path(__file__).resolve().parent
robot = ikgeo.load_robot(sys.argv[1])
preset = get_preset("cpu")
tm = ikgeo.load_model(robot.name, "cpu", path=sys.argv[2]) if len(sys.argv) > 2 else ikgeo.load_model(robot.name, "cpu")
tag = sys.argv[3] if len(sys.argv) > 3 else ""
ev = data.build(robot, preset, "eval", progress=False)
dp = preset.data
out = {"robot": robot.name, "step": tm.step, "families": {}}


def estimate(fam, rng, gen):
    tids, q = select_samples(ev, fam, dp.id_targets, dp.id_samples_per_target, rng)
    T, S, n = q.shape
    x0 = tm.normalizer.encode(q.reshape(-1, n)).reshape(T * S, -1)
    c = torch.as_tensor(ev.target_condition[tids], dtype=torch.float32)[:, None].expand(T, S, 15).reshape(T * S, 15)
    res = score_svd(tm.denoiser, tm.schedule, x0, c, t=15, K=50, generator=gen)
    return np.median(res["d_score_svd_dagger"].reshape(T, S), axis=1)


for mode in ("perturbations", "both"):
    rows = {f: [] for f in FAMILY_NAMES}
    for s in range(20):
        rng = np.random.default_rng(0 if mode == "perturbations" else 100 + s)
        for fam in FAMILY_NAMES:  # the study's order, so selection seed 0 reproduces its samples
            per_target = estimate(fam, rng, torch.Generator().manual_seed(1000 + s))
            rows[fam].append((float(np.median(per_target)), per_target.tolist()))
    for fam in FAMILY_NAMES:
        out["families"].setdefault(fam, {})[mode] = {
            "medians": [m for m, _ in rows[fam]],
            "per_target": [p for _, p in rows[fam]],
        }
write_json(HERE / f"{robot.name}{tag}.json", out, indent=None)
print(robot.name)
for fam, v in out["families"].items():
    print(f"  {fam:18s}", {m: " ".join(f"{x:g}" for x in v[m]["medians"]) for m in v})
