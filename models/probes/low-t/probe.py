"""The low-noise-emphasis probe (models/README.md, "A low-noise cycle: the probe"): continue a robot's
committed 280k-step state for one more cosine cycle (warm restart at 1e-4, 20,000 steps) and measure it.

    python models/probes/low-t/probe.py train panda lowt      # or: control (uniform t, as the preset)
    python models/probes/low-t/probe.py measure panda lowt    # ID (t = 15, K = 50, t sweep) and sample errors
    python models/probes/low-t/probe.py interpolate panda lowt

'lowt' draws each sample's noise level from U{0..29} half of the time and from U{0..99} otherwise
(TrainConfig.low_t = (280_000, 30, 0.5), the cpu preset's last cycle); 'control' keeps the uniform
draw of the earlier cycles. The runs go to
$IKGEO_CACHE/probes/low-t/<robot>-<variant>/; the measurements to <robot>-<variant>-*.json beside this file.
One torch thread; ≈ 42-48 min of training and ≈ 11 + 16 min of measuring per variant on the 2-core machine.
"""

import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import torch

from ikgeo.paths import write_json

HERE = Path(__file__).resolve().parent


def run_dir(robot, variant):
    from ikgeo.paths import cache_dir

    return cache_dir() / "probes" / "low-t" / f"{robot}-{variant}"


def config(variant):
    from ikgeo.presets import CPU_TRAIN

    # the preset's schedule up to 280k (the state the probe continues), then the probed cycle; the preset
    # itself ends with the lowt cycle, so the control is built from the cut schedule, not from it
    base = CPU_TRAIN.cut_at(280_000)
    cfg = replace(
        base, steps=300_000, restarts=base.restarts + ((280_000, 1e-4),), eval_every=0, checkpoint_every=5_000
    )
    return replace(cfg, low_t=(280_000, 30, 0.5)) if variant == "lowt" else cfg


def train(robot, variant):
    from ikgeo.diffusion.train import train as run

    out = run_dir(robot, variant)
    out.mkdir(parents=True, exist_ok=True)
    if not (out / "resume.pt").exists():  # the committed 280k-step state (models/README.md, "Continuing a run")
        blob = subprocess.run(
            ["git", "show", f"ddc3dc7:models/{robot}-cpu/resume.pt"], cwd=HERE, check=True, capture_output=True
        ).stdout
        (out / "resume.pt").write_bytes(blob)
    run(robot, "cpu", resume=True, train_config=config(variant), out_dir=out)


def measure(robot, variant):
    import ikgeo
    from ikgeo.analysis.id_study import run_id_study
    from ikgeo.diffusion import load_model
    from ikgeo.diffusion.evaluate import samples_report

    tm = load_model(robot, "cpu", path=run_dir(robot, variant) / "ema.pt")
    t0 = time.time()
    res = run_id_study(robot, "cpu", model=tm, write=False, progress=False, K_sweep=(50,))
    out = {
        "step": tm.step,
        "id_seconds": round(time.time() - t0, 1),
        "families": {
            f: {
                "analytic_id": e["analytic_id"],
                "score_svd": e["score_svd"],
                "score_svd_dagger": e["score_svd_dagger"],
                "exact_fraction": e["exact_fraction"],
                "per_target_dagger": e["per_target"]["score_svd_dagger"],
            }
            for f, e in res["families"].items()
        },
        "t_sweep": {
            "t": res["t_sweep"]["values"],
            **{f: [x["median"] for x in s["score_svd_dagger"]] for f, s in res["t_sweep"]["families"].items()},
        },
    }
    sr = samples_report(tm, ikgeo.load_robot(robot), ikgeo.get_preset("cpu"))
    out["samples"] = {f: {"pos_mm": e["pos_mm"], "orn_deg": e["orn_deg"]} for f, e in sr["families"].items()}
    write_json(HERE / f"{robot}-{variant}-id-samples.json", out)


def interpolate(robot, variant):
    from ikgeo.analysis.id_study import run_id_study
    from ikgeo.analysis.interp_study import run_interpolation_study
    from ikgeo.diffusion import load_model

    tm = load_model(robot, "cpu", path=run_dir(robot, variant) / "ema.pt")
    id_res = run_id_study(robot, "cpu", model=tm, write=False, progress=False)  # the paper's t̄ rule reads it
    res = run_interpolation_study(robot, "cpu", model=tm, id_result=id_res, write=False, progress=False)
    keep = ("t_bar", "lin", "sph", "rho_med", "nu_med", "tau_med", "tau_rand")
    out = {f: {k: e[k] for k in keep} for f, e in res["families"].items()}
    write_json(HERE / f"{robot}-{variant}-interpolation.json", out)


if __name__ == "__main__":
    torch.set_num_threads(1)
    action, robot, variant = sys.argv[1:4]
    if (
        action not in ("train", "measure", "interpolate")
        or robot not in ("ur5", "panda")
        or variant not in ("lowt", "control")
    ):
        sys.exit(__doc__)
    {"train": train, "measure": measure, "interpolate": interpolate}[action](robot, variant)
