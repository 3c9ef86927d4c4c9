"""The book's scenes, written from the committed results files and the cached eval split.

* ``path``: one decoded straight-line path of the interpolation study (``interpolation.json``) per
  family, with the two analytic endpoints of its pair as ghost arms. The results file keeps, for every
  family, the decoded joint angles of one target's five paths (``example.q``) and their flange positions
  (``example.ee_positions``); the arm follows the stored angles (:func:`path_angles`), once their flanges
  are checked against the stored positions to :data:`MATCH_TOLERANCE`, so that a results file whose two
  keys disagree (written from another checkpoint, or edited by hand) stops the build with an error.
* ``solutions``: a few analytic solutions of the first held-out target of each family (the eval
  split), ordered so that consecutive frames are near in joint space; SE(3) shows every solution (the
  Panda's self-motion, the UR5's discrete branches).

The results file does not keep the analytic endpoints; they are re-selected as the study selects them
(:func:`endpoint_pairs`, the same rule and random stream as :func:`ikgeo.analysis.interpolation.select_pairs`,
without importing torch). Nothing here imports torch or reads a checkpoint.
"""

from __future__ import annotations

from collections.abc import Iterable
from functools import cache

import numpy as np

from ikgeo import data
from ikgeo.constraints import FAMILY_NAMES, Family, get_family
from ikgeo.endpoints import select_pairs, wrapped_distance
from ikgeo.paths import REPO, read_results, results_dir
from ikgeo.presets import PRESETS
from ikgeo.robots import load_robot
from ikgeo.view.scene import scene

__all__ = [
    "KINDS",
    "MATCH_TOLERANCE",
    "endpoint_pairs",
    "path_angles",
    "path_scene",
    "solutions_scene",
    "scenes",
    "order_solutions",
]

KINDS = ("path", "solutions")
MAX_POINTS = 400  # select_pairs' subsample size
MATCH_TOLERANCE = 1e-6  # m: the largest gap between the stored angles' flanges and the stored positions accepted


def interpolation_results(robot: str, preset: str) -> dict:
    """The interpolation results of ``robot`` at ``preset``; a clear error where the file is missing."""
    res = read_results(preset, robot, "interpolation")
    if res is None:
        have = [p for p in PRESETS if read_results(p, robot, "interpolation") is not None]
        raise FileNotFoundError(
            f"no interpolation results for {robot} at preset {preset} (valid: {', '.join(have) or 'none yet'}; "
            "the interpolation page writes them)"
        )
    return res


@cache
def eval_split(robot: str, preset: str) -> data.Dataset:
    """The held-out split of ``robot`` at ``preset`` (from the dataset cache; built there if missing), loaded once."""
    return data.build(robot, preset, "eval", progress=False)


@cache
def endpoint_pairs(robot: str, preset: str) -> dict[str, np.ndarray]:
    """Per family, the endpoint pairs (P,2,n) rad of the example target of the interpolation study, re-selected
    from the eval split with the study's seed, target count and percentiles.

    The study draws one random subsample per target with more than :data:`MAX_POINTS` solutions, every target of
    every family in turn from one stream; the same draws are made here, in the same order, and the pairs are
    computed for each family's first target only (the example)."""
    res = interpolation_results(robot, preset)
    params = res["params"]
    ev = eval_split(robot, preset)
    sizes = np.bincount(ev.target, minlength=len(ev.target_family))
    rng = np.random.default_rng(params["seed"])
    out = {}
    for fam in FAMILY_NAMES:
        tids = [t for t in ev.family_targets(fam)[: params["targets"]] if sizes[t] >= 2]
        for i, t in enumerate(tids):
            if i == 0:
                out[fam] = select_pairs(ev.solutions_of(t), params["percentiles"], rng, MAX_POINTS)[0]
            elif sizes[t] > MAX_POINTS:  # the study's subsample draw for this target: advances the stream alike
                rng.choice(int(sizes[t]), MAX_POINTS, replace=False)
    return out


def _results_name(robot: str, preset: str) -> str:
    """The interpolation results file of ``robot`` at ``preset``, relative to the repository where it lies there."""
    path = results_dir(preset, robot) / "interpolation.json"
    return str(path.relative_to(REPO)) if path.is_relative_to(REPO) else str(path)


def path_angles(robot: str, family: Family | str | int, preset: str = "cpu", res: dict | None = None) -> np.ndarray:
    """The decoded joint angles (P,A,n) rad (wrapped) of the example target's P straight-line paths of ``family``,
    as the interpolation results of ``robot`` at ``preset`` store them (``example.q``; ``res`` those results, read
    from the file when not given).

    Raises ValueError naming the file and the family where the results lack ``example.q`` (a file of an older
    schema: re-execute the interpolation page) or where the angles' flanges
    (:meth:`ikgeo.Robot.fk`) lie farther than :data:`MATCH_TOLERANCE` from the stored ``example.ee_positions``
    (a file from another checkpoint, or edited by hand)."""
    fam = get_family(family)
    res = interpolation_results(robot, preset) if res is None else res
    example = res["families"][fam.name]["example"]
    where = f"{_results_name(robot, preset)}, family {fam.name}"
    if "q" not in example:
        raise ValueError(
            f"{where}: the results keep no decoded joint angles (example.q), which the path view draws; "
            "re-execute the interpolation page (notebooks/interpolation.md) to rewrite the file"
        )
    r = load_robot(robot)
    q = np.asarray(example["q"], dtype=float)
    positions = np.asarray(example["ee_positions"], dtype=float)
    if q.shape != (*positions.shape[:2], r.n):
        raise ValueError(
            f"{where}: example.q has shape {q.shape}, not that of example.ee_positions "
            f"{positions.shape} with {r.n} joints"
        )
    p, _ = r.fk(q.reshape(-1, r.n))
    gap = float(np.abs(p.reshape(positions.shape) - positions).max())
    if not gap <= MATCH_TOLERANCE:
        raise ValueError(
            f"{where}: the flanges of example.q lie up to {gap * 1e6:.3g} µm from example.ee_positions "
            f"(accepted: {MATCH_TOLERANCE * 1e6:g} µm); the two keys come from different runs or the file was "
            "edited; re-execute the interpolation page to rewrite it"
        )
    return q


def path_scene(robot: str, family: str, preset: str = "cpu", percentile: int = -1) -> dict:
    """The scene of the example target's decoded straight-line path of ``family`` at the ``percentile``-th
    separation percentile (index into the study's percentiles; default the widest), endpoints as ghosts.

    The arm follows the path's stored joint angles (:func:`path_angles`, checked against the stored flange
    positions); the trace is the stored flange positions."""
    fam = get_family(family)
    res = interpolation_results(robot, preset)
    example = res["families"][fam.name]["example"]
    percentiles = res["params"]["percentiles"]
    index = range(len(percentiles))[percentile]
    configurations = path_angles(robot, fam.name, preset, res)[index]
    ev = eval_split(robot, preset)
    constraint = ev.constraint(example["target"])
    ghosts = endpoint_pairs(robot, preset)[fam.name][index]
    r = load_robot(robot)
    trace = np.asarray(example["ee_positions"])[index]
    n_alpha = len(trace)
    alphas = np.linspace(0.0, 1.0, n_alpha)
    errors = np.asarray(example["pos_mm"])[index]
    labels = [
        f"α = {a:.2f}" + (f", position error {e:.2f} mm" if fam.position_axes else "") for a, e in zip(alphas, errors)
    ]
    title = (
        f"{r.spec.label}, {fam.label}: decoded straight-line path between the {percentiles[index]:g}th-percentile pair"
    )
    return scene(robot, configurations, constraint, ghosts=ghosts, trace=trace, labels=labels, title=title)


def order_solutions(solutions: np.ndarray, count: int | None) -> np.ndarray:
    """Indices of up to ``count`` solutions (m,n) rad spread over the set (farthest-point sampling from the
    first), in a nearest-neighbour tour so that consecutive frames are near in joint space (wrapped)."""
    q = np.asarray(solutions, dtype=float)
    m = len(q)
    k = m if count is None else min(count, m)
    chosen = [0]
    dist = wrapped_distance(q, q[0])
    while len(chosen) < k:
        j = int(np.argmax(dist))
        chosen.append(j)
        dist = np.minimum(dist, wrapped_distance(q, q[j]))
    left = list(chosen[1:])
    tour = [chosen[0]]
    while left:
        d = wrapped_distance(q[left], q[tour[-1]])
        tour.append(left.pop(int(np.argmin(d))))
    return np.array(tour)


def solutions_scene(robot: str, family: str, preset: str = "cpu", count: int = 12) -> dict:
    """The scene of up to ``count`` analytic solutions (every one for SE(3)) of the first held-out target of
    ``family``, the arm stepping through them."""
    fam = get_family(family)
    ev = eval_split(robot, preset)
    target = int(ev.family_targets(fam.name)[0])
    sols = ev.solutions_of(target)
    order = order_solutions(sols, None if fam.name == "se3" else count)
    r = load_robot(robot)
    if fam.name == "se3" and r.spec.redundant_joint is not None:  # the self-motion, swept along its joint
        order = np.argsort(sols[:, r.spec.redundant_joint], kind="stable")
    q = sols[order]
    whole = "" if len(q) == len(sols) else f" shown ({len(sols)} in the set)"
    labels = [f"solution {i + 1} of {len(q)}{whole}" for i in range(len(q))]
    title = f"{r.spec.label}, {fam.label}: analytic solutions of one held-out target"
    return scene(robot, q, ev.constraint(target), trace=None, labels=labels, title=title)


def scenes(
    kind: str, robot: str, families: Iterable[Family | str | int] | None = None, preset: str = "cpu"
) -> list[dict]:
    """The scenes of ``kind`` ('path' or 'solutions') of ``robot``, one per family (default all seven)."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {list(KINDS)}, got {kind!r}")
    load_robot(robot)
    families = FAMILY_NAMES if families is None else [get_family(f).name for f in families]
    if kind == "solutions":
        return [solutions_scene(robot, f, preset) for f in families]
    widest = len(interpolation_results(robot, preset)["params"]["percentiles"]) - 1
    return [path_scene(robot, f, preset, widest) for f in families]
