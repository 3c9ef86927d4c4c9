"""Sample quality: constraint errors of DDIM samples on held-out targets, per family."""

from __future__ import annotations

import numpy as np
import torch

from ikgeo import data
from ikgeo.config import Preset
from ikgeo.constraints import FAMILIES, FAMILY_NAMES
from ikgeo.diffusion import TrainedModel
from ikgeo.diffusion.ddim import decode_from
from ikgeo.diffusion.encoding import Normalizer
from ikgeo.diffusion.schedule import Schedule
from ikgeo.reference import paper_values
from ikgeo.robots import Robot

__all__ = [
    "error_statistics",
    "sample_errors",
    "sample_targets",
    "samples_report",
    "start_noise",
    "target_errors",
    "target_row_errors",
]


def start_noise(count: int, dim: int, seed: int, chunk: int = 4096) -> torch.Tensor:
    """The N(0, I) starts x_{T−1} (count,dim) float32 of :func:`sample_targets`' chains for ``seed`` (drawn on the
    CPU, one draw per ``chunk`` chains), so another measurement can reuse the very same noise."""
    gen = torch.Generator(device="cpu").manual_seed(seed)
    return torch.cat([torch.randn(min(chunk, count - s), dim, generator=gen) for s in range(0, count, chunk)])


@torch.no_grad()
def sample_targets(
    denoiser: torch.nn.Module,
    normalizer: Normalizer,
    schedule: Schedule,
    conditions: np.ndarray,
    samples_per_target: int,
    seed: int,
    device: str | torch.device = "cpu",
    chunk: int = 4096,
    start: torch.Tensor | None = None,
) -> np.ndarray:
    """Joint-space DDIM samples (T,S,n) rad for target conditions (T,15), S per target, the chains started from
    ``start`` (T·S,d), x_{T−1} of each chain in target order, or by default from :func:`start_noise` of ``seed``."""
    c = torch.as_tensor(np.repeat(conditions, samples_per_target, axis=0), dtype=torch.float32, device=device)
    x_start = start_noise(len(c), denoiser.dim, seed, chunk) if start is None else start
    x_start = x_start.to(device=device, dtype=torch.float32)
    out = []
    for s in range(0, len(c), chunk):
        x0 = decode_from(denoiser, schedule, x_start[s : s + chunk], c[s : s + chunk], schedule.T - 1)
        out.append(normalizer.decode(x0).cpu().numpy().astype(np.float64))
    q = np.concatenate(out)
    return q.reshape(len(conditions), samples_per_target, -1)


def target_errors(robot: Robot, ev: data.Dataset, targets: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Constraint errors of configurations q (T,S,n) rad at the eval-split ``targets`` (T,): position (T·S,) mm and
    orientation (T·S,) deg, NaN where the target's family does not constrain it (one vectorised call per target)."""
    errs = [ev.constraint(t).errors(robot, robot.wrap(qt)) for t, qt in zip(targets, q)]
    return np.concatenate([e[0] for e in errs]), np.concatenate([e[1] for e in errs])


def target_row_errors(robot: Robot, ev: data.Dataset, targets: np.ndarray, q: np.ndarray) -> np.ndarray:
    """:meth:`Constraint.row_errors` (T·S,k) mm / deg of configurations q (T,S,n) at the eval-split
    ``targets`` (T,) of one family (one vectorised call per target)."""
    return np.concatenate([ev.constraint(t).row_errors(robot, robot.wrap(qt)) for t, qt in zip(targets, q)])


def error_statistics(errors: np.ndarray) -> dict | None:
    """Median, mean and 90th percentile of the errors of one family's samples (the paper's tables do not say which
    statistic they hold); None where the family leaves the quantity free (all NaN)."""
    e = np.asarray(errors, dtype=float)
    if np.isnan(e).all():
        return None
    return {"median": float(np.median(e)), "mean": float(np.mean(e)), "p90": float(np.percentile(e, 90))}


def sample_errors(
    denoiser: torch.nn.Module,
    normalizer: Normalizer,
    schedule: Schedule,
    robot: str | Robot,
    preset: str | Preset,
    samples_per_target: int = 10,
    device: str | torch.device = "cpu",
    progress: bool = False,
    seed: int = 0,
) -> dict:
    """Per family: median position error (mm) and orientation error (deg) of DDIM samples.

    Targets: every held-out target of the ``eval`` split; ``None`` where the family does not
    constrain that quantity. Also returns the sample count per family and ``rows``: the
    median |h_r| of each residual row by its label (mm / deg, :func:`target_row_errors`),
    which says along which constraint the samples err.
    """
    ev = data.build(robot, preset, "eval", progress=progress)
    denoiser.eval()
    q = sample_targets(denoiser, normalizer, schedule, ev.target_condition, samples_per_target, seed, device)
    out = {}
    for fi, fam in enumerate(FAMILY_NAMES):
        tids = np.flatnonzero(ev.target_family == fi)
        pos, orn = target_errors(robot, ev, tids, q[tids])
        rows = np.median(target_row_errors(robot, ev, tids, q[tids]), axis=0)
        out[fam] = {
            "pos_mm": None if np.isnan(pos).all() else float(np.median(pos)),
            "orn_deg": None if np.isnan(orn).all() else float(np.median(orn)),
            "statistics": {"pos_mm": error_statistics(pos), "orn_deg": error_statistics(orn)},
            "samples": int(len(pos)),
            "rows": dict(zip(FAMILIES[fam].residual_labels, map(float, rows))),
        }
    return out


def samples_report(
    tm: TrainedModel, robot: Robot, preset: Preset, samples_per_target: int = 10, seed: int = 0, progress: bool = False
) -> dict:
    """The contents of ``results/<preset>/<robot>/samples.json`` for the trained model ``tm``: robot, preset,
    checkpoint_step, samples_per_target and per family ``pos_mm``, ``orn_deg`` (medians, mm / deg, None where
    the family leaves it free), ``statistics`` (their median, mean and 90th percentile, :func:`error_statistics`),
    ``samples``, ``rows`` (:func:`sample_errors`) and the paper's jointly-trained
    values ``paper_pos_mm``, ``paper_orn_deg`` (Table tab:size-sweep-compare)."""

    res = sample_errors(
        tm.denoiser,
        tm.normalizer,
        tm.schedule,
        robot,
        preset,
        samples_per_target=samples_per_target,
        progress=progress,
        seed=seed,
    )
    ref = paper_values("size_sweep_compare", robot.name)
    report = {
        "robot": robot.name,
        "preset": preset.name,
        "checkpoint_step": tm.step,
        "samples_per_target": samples_per_target,
        "families": {},
    }
    for fam in FAMILY_NAMES:
        r, p = res[fam], ref[fam]["joint"]
        report["families"][fam] = {
            "pos_mm": r["pos_mm"],
            "orn_deg": r["orn_deg"],
            "statistics": r["statistics"],
            "samples": r["samples"],
            "paper_pos_mm": p["pos_mm"],
            "paper_orn_deg": p["orn_deg"],
            "rows": r["rows"],
        }
    return report
