"""Endpoint pairs for the interpolation study: pairs of one target's analytic IK solutions at given percentiles of
their pairwise joint-space separations, angle differences wrapped. Torch-free, so that the 3D views re-select the
study's analytic endpoints without loading a model."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["PERCENTILES", "select_pairs", "wrapped_distance"]

PERCENTILES = (10.0, 32.5, 55.0, 77.5, 100.0)


def wrapped_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """ℓ2 joint-space distance with each angle difference wrapped into (−π, π] (broadcasting)."""
    d = np.pi - np.mod(np.pi - (a - b), 2 * np.pi)
    return np.linalg.norm(d, axis=-1)


def select_pairs(
    solutions: np.ndarray,
    percentiles: Sequence[float] = PERCENTILES,
    rng: np.random.Generator | None = None,
    max_points: int = 400,
) -> tuple[np.ndarray, np.ndarray]:
    """Endpoint pairs (P,2,n) at the given percentiles of pairwise separations, and the separations (P,).

    Large solution sets are subsampled to ``max_points`` (seeded) before the O(m²) distances.
    """
    q = np.asarray(solutions)
    if len(q) < 2:
        raise ValueError(f"a target needs at least 2 solutions to interpolate, got {len(q)}")
    if len(q) > max_points:
        rng = rng or np.random.default_rng(0)
        q = q[np.sort(rng.choice(len(q), max_points, replace=False))]
    iu = np.triu_indices(len(q), k=1)
    d = wrapped_distance(q[:, None, :], q[None, :, :])[iu]
    pairs, seps = [], []
    for p in percentiles:
        target = np.percentile(d, p)
        j = int(np.argmin(np.abs(d - target)))
        pairs.append(np.stack([q[iu[0][j]], q[iu[1][j]]]))
        seps.append(d[j])
    return np.stack(pairs), np.asarray(seps)
