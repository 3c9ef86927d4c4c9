"""Near-duplicate removal (paper Appendix "IK solver and solution recovery"): a configuration is kept only if
its ℓ2 distance in raw joint angles to every configuration already kept for its target exceeds the tolerance, in
query order; then each target's set is capped."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["cap_per_target", "dedup_greedy", "greedy_removal"]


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


def cap_per_target(group: np.ndarray, cap: int | None) -> np.ndarray:
    """Mask keeping the first ``cap`` rows of each group (rows sorted by group)."""
    if cap is None or len(group) == 0:
        return np.ones(len(group), bool)
    starts = np.r_[0, np.flatnonzero(np.diff(group)) + 1]
    first = np.repeat(starts, np.diff(np.r_[starts, len(group)]))
    return (np.arange(len(group)) - first) < cap
