"""Datasets: per-family target sampling, pooled IK, near-duplicate removal, hashed cache.

Paper: Appendix "Task-space target sampling", Tables ``tab:workspace-bounds`` and
``tab:target-sampling``, Appendix "IK solver and solution recovery".

Every target fixes the constrained DoFs of its family; the free DoFs are sampled or swept
to make full-pose IK queries whose in-limit solutions, pooled per target, populate the
target's manifold:

=================  ==========================================  ==========================================
family             target (fixed)                              queries (free DoFs)
=================  ==========================================  ==========================================
plane              p_z* on a uniform grid over [z_min, z_max]  (p_x, p_y) uniform in the shell, R(q_rand)
line               (p_y*, p_z*) of a point uniform in shell    p_x along the line inside the shell, R(q_rand)
position           p* uniform in the shell                     R(q_rand)
orientation        R* = R(q_seed)                              grid ball of positions about p(q_seed) ∩ shell
plane+orientation  p_z*, R* of a seed pose f(q_seed)           (p_x, p_y) uniform in the shell
line+orientation   p_y*, p_z*, R* e_z of f(q_seed)             30 × 30 grid: p_x along the line × rotation about e_z
se3                f(q_seed)                                   the target itself (every branch)
=================  ==========================================  ==========================================

Seeds q_seed are uniform in-limit configurations whose flange lies in the shell. Pooled
solutions of a target are filtered to the joint limits (by the IK), thinned greedily in
query order — a configuration is kept only if its ℓ2 distance in raw joint angles to every
configuration already kept exceeds 0.05 rad — and capped. SE(3) keeps every branch. A
target that no query reaches is replaced by a fresh draw, so each family has the table's
number of targets. The
``eval`` split draws new targets from another random stream (plane heights uniformly at
random rather than on the training grid) and keeps each target's complete, uncapped
solution set.
"""

from __future__ import annotations

import hashlib
import json
import warnings
import zipfile
import zlib
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path

import numpy as np
from filelock import FileLock
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation
from tqdm.auto import tqdm

from ikgeo._checks import check_choice
from ikgeo.constraints import FAMILY_NAMES, Constraint, encode_conditions, get_family
from ikgeo.paths import atomic_write, cache_dir, writable_dir, write_json
from ikgeo.presets import content_hash, get_preset
from ikgeo.robots import PAPER_ROBOTS, load_robot

__all__ = ["Dataset", "build", "SPLITS", "DATA_VERSION", "sample_shell", "dedup_greedy", "queries_per_round"]

SPLITS = ("train", "eval")
DATA_VERSION = 4  # bump when the generating code changes what it produces


@dataclass(frozen=True)
class Dataset:
    """Configurations and their targets.

    Per configuration (N rows): ``q`` (N,n) rad, ``family`` (N,) index into
    :data:`ikgeo.FAMILY_NAMES`, ``target`` (N,) index into the target arrays, ``condition``
    (N,15) the encoded target. Per target (T rows): ``target_family`` (T,), ``target_p``
    (T,3) m, ``target_R`` (T,3,3) (entries the family leaves free are placeholders: p 0,
    R identity), ``target_condition`` (T,15). For ``eval`` every target's rows are its
    complete solution set.
    """

    robot: str
    split: str
    q: np.ndarray
    family: np.ndarray
    target: np.ndarray
    condition: np.ndarray
    target_family: np.ndarray
    target_p: np.ndarray
    target_R: np.ndarray
    target_condition: np.ndarray

    ARRAYS = ("q", "family", "target", "condition", "target_family", "target_p", "target_R", "target_condition")

    def counts(self) -> dict[str, int]:
        """Configurations per family name."""
        c = np.bincount(self.family, minlength=len(FAMILY_NAMES))
        return {name: int(c[i]) for i, name in enumerate(FAMILY_NAMES)}

    def solutions_of(self, target: int) -> np.ndarray:
        """Configurations (m,n) of one target."""
        return self.q[self.target == target]

    def constraint(self, target: int) -> Constraint:
        """The :class:`ikgeo.Constraint` of one target."""
        return Constraint(int(self.target_family[target]), self.target_p[target], self.target_R[target])

    def family_targets(self, family) -> np.ndarray:
        """Target indices (T_f,) of one family."""
        return np.flatnonzero(self.target_family == FAMILY_NAMES.index(get_family(family).name))


# ---------------------------------------------------------------------------- sampling
def sample_shell(rng: np.random.Generator, count: int, workspace) -> np.ndarray:
    """Positions (count,3) m uniform in the cylindrical shell r∈[r_min,r_max], z∈[z_min,z_max]."""
    r_min, r_max, z_min, z_max = workspace
    r = np.sqrt(rng.uniform(r_min**2, r_max**2, count))
    th = rng.uniform(-np.pi, np.pi, count)
    return np.stack([r * np.cos(th), r * np.sin(th), rng.uniform(z_min, z_max, count)], axis=1)


def in_shell(p: np.ndarray, workspace) -> np.ndarray:
    """Mask (B,) of positions (B,3) inside the shell."""
    r_min, r_max, z_min, z_max = workspace
    r = np.hypot(p[:, 0], p[:, 1])
    return (r >= r_min) & (r <= r_max) & (p[:, 2] >= z_min) & (p[:, 2] <= z_max)


def random_orientations(robot, rng: np.random.Generator, count: int) -> np.ndarray:
    """Orientations R(q_rand) (count,3,3) of uniform in-limit configurations."""
    return robot.fk(robot.random_configurations(count, rng))[1]


def seed_poses(robot, rng: np.random.Generator, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Poses f(q_seed) (count,3), (count,3,3) of in-limit configurations whose flange is in the shell."""
    ps, Rs, have = [], [], 0
    while have < count:
        p, R = robot.fk(robot.random_configurations(2 * (count - have) + 16, rng))
        ok = in_shell(p, robot.spec.workspace)
        ps.append(p[ok])
        Rs.append(R[ok])
        have += int(ok.sum())
    return np.concatenate(ps)[:count], np.concatenate(Rs)[:count]


def _line_x(rng, y: np.ndarray, count: int, workspace) -> np.ndarray:
    """p_x (T,count) uniform on the part of the line {y, z fixed} inside the annulus."""
    r_min, r_max = workspace[:2]
    lo = np.sqrt(np.maximum(r_min**2 - y**2, 0.0))[:, None]
    hi = np.sqrt(np.maximum(r_max**2 - y**2, 0.0))[:, None]
    mag = rng.uniform(size=(len(y), count)) * (hi - lo) + lo
    return mag * rng.choice([-1.0, 1.0], size=(len(y), count))


RANDOM_QUERY_FAMILIES = ("plane", "line", "position", "plane+orientation")  # queried in rounds until the cap binds


def _sample_targets(robot, family: str, rng, count: int, heights: np.ndarray | None = None):
    """Targets of ``family``: p* (T,3), R* (T,3,3) and the seed / sampled point (T,3) queries start from.

    Plane heights are ``heights`` (T,) when given (the training grid), else uniform.
    """
    ws = robot.spec.workspace
    z_min, z_max = ws[2:]
    eye = np.broadcast_to(np.eye(3), (count, 3, 3)).copy()
    if family == "plane":
        z = heights if heights is not None else rng.uniform(z_min, z_max, count)
        point = np.stack([np.zeros(count), np.zeros(count), z], axis=1)
        return point, eye, point
    if family == "line":
        point = sample_shell(rng, count, ws)
        return point * np.array([0.0, 1.0, 1.0]), eye, point
    if family == "position":
        point = sample_shell(rng, count, ws)
        return point, eye, point
    point, R = seed_poses(robot, rng, count)
    keep = {"orientation": (0, 0, 0), "plane+orientation": (0, 0, 1), "line+orientation": (0, 1, 1), "se3": (1, 1, 1)}[
        family
    ]
    return point * np.array(keep, dtype=float), R, point


def queries_per_round(family: str, data) -> int | str:
    """IK queries issued per target and round of ``family`` under DataPreset ``data``: its ``queries`` for the
    random-query families, "grid" for the two whose queries are a fixed grid (Orientation, Line+Orientation),
    1 for SE(3) (the target pose itself)."""
    if family in ("orientation", "line+orientation"):
        return "grid"
    return 1 if family == "se3" else data.sampling(family).queries


def _sample_queries(robot, family: str, data, rng, tp, tR, point, rows: np.ndarray, nq: int):
    """Full-pose IK queries for the targets ``rows``: p (Q,3), R (Q,3,3), owning target (Q,).

    Random-query families draw ``nq`` per target; the grid families (orientation,
    line+orientation) and se3 ignore ``nq``. Queries outside the shell are dropped.
    """
    ws = robot.spec.workspace
    r_max = ws[1]
    T = len(rows)
    tp, tR, point = tp[rows], tR[rows], point[rows]
    if family in ("plane", "plane+orientation"):
        qp = sample_shell(rng, T * nq, ws)
        qp[:, 2] = np.repeat(point[:, 2], nq)
    elif family == "line":
        x = _line_x(rng, point[:, 1], nq, ws)
        qp = np.stack([x.ravel(), np.repeat(point[:, 1], nq), np.repeat(point[:, 2], nq)], axis=1)
    elif family == "position":
        qp = np.repeat(point, nq, axis=0)
    elif family == "orientation":
        g = np.linspace(-data.ball_radius, data.ball_radius, data.ball_points_per_axis)
        grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
        grid = grid[np.linalg.norm(grid, axis=1) <= data.ball_radius + 1e-12]
        nq = len(grid)
        qp = (point[:, None, :] + grid[None]).reshape(-1, 3)
        qR = np.repeat(tR, nq, axis=0)
    elif family == "line+orientation":
        nx, npsi = data.line_orientation_grid
        nq = nx * npsi
        xmax = np.sqrt(np.maximum(r_max**2 - point[:, 1] ** 2, 0.0))
        x = np.linspace(-1.0, 1.0, nx)[None, :] * xmax[:, None]  # points inside r_min are dropped below
        psi = np.linspace(0.0, 2 * np.pi, npsi, endpoint=False)
        Rz = Rotation.from_euler("z", psi[:, None]).as_matrix()  # (npsi,3,3)
        shape = (T, nx, npsi)
        qp = np.stack(
            [
                np.broadcast_to(x[:, :, None], shape),
                np.broadcast_to(point[:, 1, None, None], shape),
                np.broadcast_to(point[:, 2, None, None], shape),
            ],
            axis=-1,
        ).reshape(-1, 3)
        qR = np.broadcast_to((tR[:, None] @ Rz[None])[:, None], shape + (3, 3)).reshape(-1, 3, 3)
    else:  # se3
        nq = 1
        qp, qR = point.copy(), tR.copy()
    if family in ("plane", "line", "position"):
        qR = random_orientations(robot, rng, T * nq)
    elif family == "plane+orientation":
        qR = np.repeat(tR, nq, axis=0)
    owner = np.repeat(rows, nq)
    keep = in_shell(qp, ws)
    return qp[keep], qR[keep], owner[keep]


def dedup_greedy(q: np.ndarray, group: np.ndarray, tol: float) -> np.ndarray:
    """Mask (N,) of rows kept by greedy near-duplicate removal within each group.

    Rows are visited in order; a row is kept iff its ℓ2 distance to every kept earlier row
    of the same group exceeds ``tol``. One KD-tree over all groups (the group index is an
    extra coordinate, spaced far beyond ``tol``) finds each row's nearest other row; only
    the few rows that have one within ``tol`` can remove or be removed, and their close
    pairs are then listed exactly (a nearest-neighbour query prunes far better than a pair
    search over all rows: 2.2× faster on a Franka Line+Orientation chunk, benchmarks/bench_data.py).
    """
    if len(q) == 0:
        return np.zeros(0, bool)
    pts = np.concatenate([q, (group.astype(float) * (10.0 * tol + 100.0))[:, None]], axis=1)
    nearest, _ = cKDTree(pts).query(pts, k=2, distance_upper_bound=np.nextafter(tol, np.inf))
    close = np.flatnonzero(nearest[:, 1] <= tol)  # sorted, so pairs stay (earlier, later)
    pairs = close[cKDTree(pts[close]).query_pairs(tol, output_type="ndarray")] if len(close) else np.zeros((0, 2), int)
    return ~greedy_removal(pairs, len(q))


def greedy_removal(pairs: np.ndarray, n: int) -> np.ndarray:
    """Mask (n,) of rows removed by the greedy pass over close pairs (P,2) of (earlier, later) row indices:
    visited in row order, a row still kept removes every later row it is close to."""
    removed = np.zeros(n, bool)
    if len(pairs):
        pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
        rm = bytearray(n)
        for i, j in zip(pairs[:, 0].tolist(), pairs[:, 1].tolist()):
            if not rm[i]:
                rm[j] = 1
        removed = np.frombuffer(bytes(rm), dtype=np.uint8).astype(bool)
    return removed


def _cap(group: np.ndarray, cap: int | None) -> np.ndarray:
    """Mask keeping the first ``cap`` rows of each group (rows sorted by group)."""
    if cap is None or len(group) == 0:
        return np.ones(len(group), bool)
    starts = np.r_[0, np.flatnonzero(np.diff(group)) + 1]
    first = np.repeat(starts, np.diff(np.r_[starts, len(group)]))
    return (np.arange(len(group)) - first) < cap


def _solve(robot, qp, qR, owner, chunk: int):
    """Every in-limit solution of the queries, ordered by target, then query, then branch."""
    Qs, ts = [], []
    for start in range(0, len(qp), chunk):
        Q, idx = robot.ik_batch(qp[start : start + chunk], qR[start : start + chunk])
        Qs.append(Q)
        ts.append(owner[start : start + chunk][idx])
    Q, tgt = np.concatenate(Qs), np.concatenate(ts)
    order = np.argsort(tgt, kind="stable")
    return Q[order], tgt[order]


def _family_rows(robot, family: str, data, rng, split: str, progress: bool):
    """Targets of one family and their kept configurations (sorted by target).

    Candidate targets are drawn and solved in chunks of ``data.chunk_targets`` (memory
    stays bounded) until ``count`` targets have at least one in-limit solution: a target
    that no query reaches (e.g. a position at the shell's far edge, beyond the arm's
    reach) is replaced by a fresh draw, so the family has the table's number of targets.
    Training plane heights come from the uniform grid (replacements uniformly at random).
    Within a chunk, random-query families run rounds of queries until every target's cap
    binds (at most ``max_rounds``; ``eval_rounds`` for the uncapped eval split).
    """
    sampling = data.sampling(family)
    count = sampling.targets if split == "train" else data.eval_targets
    cap = sampling.cap if split == "train" else None
    rounds = (data.max_rounds if split == "train" else data.eval_rounds) if family in RANDOM_QUERY_FAMILIES else 1
    grid = np.linspace(*robot.spec.workspace[2:], count) if (family == "plane" and split == "train") else None
    tps, tRs, out_q, out_t = [], [], [], []
    have = drawn = 0
    bar = tqdm(total=count, desc=f"{robot.name} {split} {family}", unit="target", disable=not progress, leave=False)
    while have < count and drawn < data.max_target_draws * count:
        m = min(data.chunk_targets, count - have)
        heights = grid[drawn : drawn + m] if grid is not None and drawn + m <= count else None
        tp, tR, point = _sample_targets(robot, family, rng, m, heights)
        drawn += m
        active = np.arange(m)
        Q, tgt = np.zeros((0, robot.n)), np.zeros(0, np.int64)
        for _ in range(rounds):
            qp, qR, owner = _sample_queries(robot, family, data, rng, tp, tR, point, active, sampling.queries)
            Qn, tn = _solve(robot, qp, qR, owner, data.chunk_queries)
            if cap is not None:
                # new rows in random order: the cap then keeps a uniform subset of each target's solutions,
                # not the first queries of a grid (which would cover only one end of the Line+Orientation
                # line). The uncapped eval split keeps every solution and needs no shuffle.
                perm = rng.permutation(len(tn))
                Qn, tn = Qn[perm], tn[perm]
            # kept rows stay first within each target, so greedy removal never drops what it kept before
            Q, tgt = np.concatenate([Q, Qn]), np.concatenate([tgt, tn])
            order = np.argsort(tgt, kind="stable")
            Q, tgt = Q[order], tgt[order]
            if family != "se3":
                keep = dedup_greedy(Q, tgt, data.dedup_tol)
                Q, tgt = Q[keep], tgt[keep]
            keep = _cap(tgt, cap)
            Q, tgt = Q[keep], tgt[keep]
            if cap is not None:
                done = np.bincount(tgt, minlength=m)[active] >= cap
                active = active[~done]
                if len(active) == 0:
                    break
        solved = np.unique(tgt)  # targets with at least one solution, renumbered after those kept so far
        remap = np.full(m, -1)
        remap[solved] = np.arange(len(solved)) + have
        tps.append(tp[solved])
        tRs.append(tR[solved])
        out_q.append(Q)
        out_t.append(remap[tgt])
        have += len(solved)
        bar.update(len(solved))
    bar.close()
    return np.concatenate(tps), np.concatenate(tRs), np.concatenate(out_q), np.concatenate(out_t)


def _generate(robot, preset, split: str, seed: int, progress: bool) -> Dataset:
    data = preset.data
    # the paper's arms keep their historical stream indices; another arm gets one from its name
    robot_index = (
        sorted(PAPER_ROBOTS).index(robot.name)
        if robot.name in PAPER_ROBOTS
        else 2 + zlib.crc32(robot.name.encode()) % 1_000_000
    )
    parts = {k: [] for k in Dataset.ARRAYS}
    offset = 0
    for fi, family in enumerate(FAMILY_NAMES):
        rng = np.random.default_rng([seed, robot_index, SPLITS.index(split), fi])
        tp, tR, Q, tgt = _family_rows(robot, family, data, rng, split, progress)
        tcond = encode_conditions(robot, family, tp, tR)
        parts["q"].append(Q)
        parts["family"].append(np.full(len(Q), fi, np.int8))
        parts["target"].append((tgt + offset).astype(np.int32))
        parts["condition"].append(tcond[tgt].astype(np.float32))
        parts["target_family"].append(np.full(len(tp), fi, np.int8))
        parts["target_p"].append(tp)
        parts["target_R"].append(tR)
        parts["target_condition"].append(tcond.astype(np.float32))
        offset += len(tp)
    return Dataset(robot=robot.name, split=split, **{k: np.concatenate(v) for k, v in parts.items()})


# ---------------------------------------------------------------------------- cache
def _library_versions() -> dict[str, str]:
    out = {"numpy": np.__version__}
    for dist in ("ikgeo", "scipy", "EAIK", "pin", "example-robot-data"):
        try:
            out[dist] = version(dist)
        except Exception:  # pragma: no cover
            out[dist] = "unknown"
    return out


def dataset_key(robot: str, preset, split: str, seed: int) -> str:
    """Cache key: hash of every input of the dataset."""
    return content_hash(
        {"data": content_hash(preset.data), "robot": robot, "split": split, "seed": seed, "version": DATA_VERSION}
    )


def _sha256(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()


def build(
    robot, preset="cpu", split: str = "train", seed: int | None = None, *, progress: bool = True, use_cache: bool = True
) -> Dataset:
    """The dataset of ``robot`` ('ur5', 'panda' or a Robot) at ``preset`` for ``split``.

    ``split``: 'train' (capped per-target sets) or 'eval' (held-out targets, complete
    solution sets). ``seed`` defaults to the preset's. Cached under
    :func:`cache_dir`/datasets by a key of every input; a cached file is reused only when
    every input matches and its arrays match the sha256 its manifest recorded (a damaged file is rebuilt).
    """
    robot = load_robot(robot) if isinstance(robot, str) or robot is None else robot
    preset = get_preset(preset)
    check_choice(split, SPLITS, "split")
    seed = preset.seed if seed is None else seed
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    seed = int(seed)
    key = dataset_key(robot.name, preset, split, seed)
    root = cache_dir() / "datasets"
    stem = f"{robot.name}-{split}-{key}"  # presets with the same data part share the file
    npz, manifest = root / f"{stem}.npz", root / f"{stem}.json"
    cached = _load_verified(npz, manifest, robot.name, split) if use_cache else None
    if cached is not None:
        return cached
    writable_dir(root)
    # one builder per file: a second process asking for the same dataset (two test workers, two runs) waits
    # for the first and then reads its file instead of generating it again
    with FileLock(writable_dir(cache_dir() / "locks") / f"{stem}.lock"):
        cached = _load_verified(npz, manifest, robot.name, split) if use_cache else None
        if cached is not None:
            return cached
        return _generate_and_write(robot, preset, split, seed, key, npz, manifest, progress)


def _load_verified(npz: Path, manifest: Path, robot: str, split: str) -> Dataset | None:
    """The cached dataset when both files exist and every array's sha256 is the one its manifest recorded; None
    (with a one-line warning when a file is there but damaged) when it must be built again."""
    if not (npz.exists() and manifest.exists()):
        return None
    try:
        recorded = json.loads(manifest.read_text())["sha256"]
        ds = _load(npz, robot, split)
        damaged = [k for k in Dataset.ARRAYS if _sha256(getattr(ds, k)) != recorded.get(k)]
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as e:
        damaged = [f"unreadable ({type(e).__name__})"]
    if damaged:
        warnings.warn(
            f"cached dataset {npz.name} does not match its manifest ({', '.join(damaged)}); rebuilding it", stacklevel=3
        )
        return None
    return ds


def _load(npz: Path, robot: str, split: str) -> Dataset:
    with np.load(npz) as f:
        return Dataset(robot=robot, split=split, **{k: f[k] for k in Dataset.ARRAYS})


def _savez(path: Path, arrays: dict) -> None:
    with open(path, "wb") as f:  # a file object: np.savez would append ".npz" to the temporary's name
        np.savez(f, **arrays)


def _generate_and_write(
    robot, preset, split: str, seed: int, key: str, npz: Path, manifest: Path, progress: bool
) -> Dataset:
    ds = _generate(robot, preset, split, seed, progress)
    arrays = {k: getattr(ds, k) for k in Dataset.ARRAYS}
    atomic_write(npz, lambda tmp: _savez(tmp, arrays))
    meta = {
        "robot": robot.name,
        "split": split,
        "preset": preset.name,
        "seed": seed,
        "key": key,
        "data_version": DATA_VERSION,
        "counts": ds.counts(),
        "targets": {name: int((ds.target_family == i).sum()) for i, name in enumerate(FAMILY_NAMES)},
        "sha256": {k: _sha256(v) for k, v in arrays.items()},
        "libraries": _library_versions(),
    }
    write_json(manifest, meta, indent=2)
    return ds
