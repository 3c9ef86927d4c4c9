"""The intrinsic-dimension study's Score-SVD and local-PCA parts, each against a baseline in the same process.

* Score-SVD: ``ikgeo.analysis.score_svd`` on the study's own selection (``select_samples``: 15 held-out
  targets × 5 analytic solutions per family, t = 15, K = 50) for all seven families, against bare forward
  passes of the same rows (75 × 50 per family) through the denoiser, without the noising and the SVD.
  Issue #5 asks for at most 30 s per robot for the seven families.
* Local PCA: the baselines' pointwise local PCA (20 neighbours, 90 % and 99 %) on the point clouds the
  study gives it, the valid DDIM samples of a target (``--targets`` targets per family, 400 samples each, drawn
  and filtered as ``run_id_study`` does), batched (``local_pca_spectra`` and ``local_pca_dimensions``)
  against scikit-dimension's ``lPCA(ver="ratio").fit_pw``, one PCA fit per point, which the study called
  before. Both must give the same dimension at every point (the script fails otherwise).

    python benchmarks/bench_id.py [--robot ur5] [--threads 1] [--targets 2] [--repeat 3] [--json FILE]
"""

from __future__ import annotations

import argparse
import platform
import resource
import time
import warnings
from pathlib import Path

import numpy as np
import torch

import ikgeo
from ikgeo import data
from ikgeo.analysis import id_study, neighbourhood
from ikgeo.analysis.score_svd import score_svd
from ikgeo.constraints import FAMILY_NAMES, Constraint
from ikgeo.diffusion import load_model
from ikgeo.diffusion.evaluate import sample_targets
from ikgeo.paths import write_json


def best(fn, repeat: int):
    """Smallest wall time (s) of ``repeat`` calls of fn, and its last result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def selections(robot, preset, tm, ev):
    """Per family: the study's encoded selection x0 (75, 2n) and conditions c (75, 15), seed 0."""
    rng, out = np.random.default_rng(0), {}
    dp = preset.data
    for fam in FAMILY_NAMES:
        tids, q = id_study.select_samples(ev, fam, dp.id_targets, dp.id_samples_per_target, rng)
        _, S, n = q.shape
        x0 = tm.normalizer.encode(q.reshape(-1, n))
        c = torch.as_tensor(np.repeat(ev.target_condition[tids], S, axis=0), dtype=torch.float32)
        out[fam] = (x0, c)
    return out


def valid_clouds(robot, tm, ev, targets: int, samples: int = 400) -> list[np.ndarray]:
    """The valid DDIM samples (N,n) rad of the first ``targets`` held-out targets of every family, as the
    study's baselines see them (wrapped, within ``VALID_POS_MM`` / ``VALID_ORN_DEG``, rounded duplicates dropped)."""
    clouds = []
    for fi, fam in enumerate(FAMILY_NAMES):
        tids = np.flatnonzero(ev.target_family == fi)[:targets]
        qs = sample_targets(tm.denoiser, tm.normalizer, tm.schedule, ev.target_condition[tids], samples, 0)
        for tid, q in zip(tids, qs):
            q, ok = id_study.valid_samples(robot, Constraint(fam, ev.target_p[tid], ev.target_R[tid]), q)
            cloud = np.unique(np.round(q[ok], 9), axis=0)
            if len(cloud) >= 12:
                clouds.append(cloud)
    return clouds


def skdim_local_pca(q: np.ndarray, ratio: float) -> np.ndarray:
    import skdim

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nn = min(neighbourhood.LOCAL_PCA_NEIGHBOURS, len(q) - 1)
        return skdim.id.lPCA(ver="ratio", alphaRatio=ratio).fit_pw(q, n_neighbors=nn).dimension_pw_


def batched_local_pca(q: np.ndarray, ratio: float) -> np.ndarray:
    nn = min(neighbourhood.LOCAL_PCA_NEIGHBOURS, len(q) - 1)
    return neighbourhood.local_pca_dimensions(neighbourhood.local_pca_spectra(q, nn), ratio)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", default="ur5", choices=sorted(ikgeo.ROBOTS), help="which robot (default ur5)")
    ap.add_argument("--preset", default="cpu", choices=["smoke", "cpu", "paper"], help="which model (default cpu)")
    ap.add_argument("--threads", type=int, default=1, help="torch threads (default 1, as `ikgeo run` runs a page)")
    ap.add_argument("--targets", type=int, default=2, help="targets per family for the local-PCA part (default 2)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs of each, best kept (default 3)")
    ap.add_argument("--json", type=Path, default=None, help="write the numbers here")
    args = ap.parse_args(argv)
    if min(args.threads, args.targets, args.repeat) < 1:
        ap.error("--threads, --targets and --repeat must be ≥ 1")
    torch.set_num_threads(args.threads)
    robot, preset = ikgeo.load_robot(args.robot), ikgeo.get_preset(args.preset)
    tm = load_model(robot.name, preset)
    ev = data.build(robot, preset, "eval", progress=False)
    sel = selections(robot, preset, tm, ev)
    t, K = 15, 50

    def svd_all():
        gen = torch.Generator().manual_seed(0)
        return [score_svd(tm.denoiser, tm.schedule, x0, c, t=t, K=K, generator=gen) for x0, c in sel.values()]

    @torch.no_grad()
    def bare_all():
        for x0, c in sel.values():
            x = x0.repeat_interleave(K, 0)
            tm.denoiser(x, torch.full((len(x),), t), c.repeat_interleave(K, 0))

    t_svd, _ = best(svd_all, args.repeat)
    t_bare, _ = best(bare_all, args.repeat)
    clouds = valid_clouds(robot, tm, ev, args.targets)
    t_sk = t_ours = 0.0
    for q in clouds:
        for ratio in (0.90, 0.99):
            ts, ref = best(lambda q=q, r=ratio: skdim_local_pca(q, r), 1)
            to, got = best(lambda q=q, r=ratio: batched_local_pca(q, r), args.repeat)
            if not np.array_equal(ref, got):
                raise SystemExit(f"local PCA at {ratio:.0%} differs from scikit-dimension's on a cloud of {len(q)}")
            t_sk, t_ours = t_sk + ts, t_ours + to
    n_clouds = len(FAMILY_NAMES) * preset.data.id_targets
    out = {
        "machine": f"{platform.processor() or platform.machine()}, CPython {platform.python_version()}",
        "robot": robot.name,
        "preset": preset.name,
        "threads": args.threads,
        "t": t,
        "K": K,
        "score_svd_rows": sum(len(x0) for x0, _ in sel.values()) * K,
        "score_svd_seconds": t_svd,
        "bare_forward_seconds": t_bare,
        "score_svd_over_bare": t_svd / t_bare,
        "clouds": len(clouds),
        "cloud_points": [len(q) for q in clouds],
        "skdim_local_pca_seconds": t_sk,
        "batched_local_pca_seconds": t_ours,
        "local_pca_speedup": t_sk / t_ours,
        "study_clouds": n_clouds,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }
    print(
        f"{robot.name}, {args.threads} thread(s): Score-SVD, 7 families × 75 samples × K = {K}: {t_svd:.1f} s "
        f"(bare forward passes of the same rows {t_bare:.1f} s, ratio {t_svd / t_bare:.2f})"
    )
    print(
        f"local PCA (90 % and 99 %) on {len(clouds)} clouds of valid samples ({min(out['cloud_points'])}–"
        f"{max(out['cloud_points'])} points): scikit-dimension {t_sk:.2f} s, batched {t_ours:.3f} s "
        f"({t_sk / t_ours:.0f}× faster), same dimension at every point; the study has {n_clouds} clouds"
    )
    print(f"peak resident memory {out['peak_rss_mb']:.0f} MB")
    if args.json:
        write_json(args.json, out, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
