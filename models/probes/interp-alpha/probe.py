"""Where along the path do the Franka's two interpolation misses err? The per-α median orientation error of the
decoded straight-line paths (Plane + Orientation, Line + Orientation) at the study's own t̄, with the paper's
inversion (refine 0) and with 2 fixed-point refinements per inversion step (ikgeo.diffusion.ddim), on the study's
own pairs (seed 0, 30 targets × 5 pairs, 21 α; refine 0 reproduces the study's medians).

    python models/probes/interp-alpha/probe.py [threads]

Reads results/cpu/panda/interpolation.json for t̄; writes result.json beside this file. ≈ 3.5 min on one torch
thread on the 2-core machine. models/README.md ("Where the interpolation misses err") reads the result.
"""

import json
import sys
import time
from pathlib import Path

import numpy as np
import torch

torch.set_num_threads(int(sys.argv[1]) if len(sys.argv) > 1 else 1)
from ikgeo import data  # noqa: E402 (imported after set_num_threads)
from ikgeo.analysis.interpolation import diagnostics, select_pairs  # noqa: E402
from ikgeo.constraints import FAMILY_NAMES  # noqa: E402
from ikgeo.diffusion import load_model  # noqa: E402
from ikgeo.paths import read_results  # noqa: E402
from ikgeo.presets import get_preset  # noqa: E402
from ikgeo.robots import load_robot  # noqa: E402

robot, preset = load_robot("panda"), get_preset("cpu")
tm = load_model("panda", preset)
ev = data.build(robot, preset, "eval", progress=False)
study = read_results(preset.name, robot.name, "interpolation")  # the study whose t̄ and pairs are probed
out = {"checkpoint_step": tm.step, "families": {}}
rng = np.random.default_rng(study["params"]["seed"])
for fam in FAMILY_NAMES:  # as run_interpolation_study draws them: every family's pairs from one generator, in order
    tids = [t for t in ev.family_targets(fam)[: preset.data.eval_targets] if len(ev.solutions_of(t)) >= 2]
    chosen = {t: select_pairs(ev.solutions_of(t), rng=rng) for t in tids}
    if fam not in ("plane+orientation", "line+orientation"):
        continue
    tb = study["families"][fam]["t_bar"]
    pairs = np.stack([chosen[t][0] for t in tids])
    cons, conds = [ev.constraint(t) for t in tids], ev.target_condition[tids]
    for refine in (0, 2):
        s = time.time()
        r = diagnostics(tm, robot, cons, pairs, conds, tb, n_alpha=21, refine=refine, derivatives=False)
        o = r["orn_deg"]  # (G,P,A)
        out["families"].setdefault(fam, {"t_bar": tb})[f"refine{refine}"] = {
            "median": float(np.median(o)),
            "per_alpha": np.median(o.reshape(-1, o.shape[-1]), 0).round(4).tolist(),
            "pos_median": float(np.nanmedian(r["pos_mm"])),
            "seconds": round(time.time() - s, 1),
        }
        print(fam, refine, out["families"][fam][f"refine{refine}"], flush=True)
(Path(__file__).parent / "result.json").write_text(json.dumps(out, indent=1) + "\n")
