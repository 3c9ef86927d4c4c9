"""The one summary statistic the result tables report: a median with a 95 % bootstrap interval that resamples
targets, since the values measured at one target (its samples, or the configurations along its decoded paths)
are not independent of each other."""

from __future__ import annotations

import numpy as np
from scipy.stats import bootstrap

__all__ = ["median_ci"]


def median_ci(errors: np.ndarray, seed: int = 0, n_resamples: int = 2000) -> dict | None:
    """Median of errors (T,S) over all samples with a 95 % bootstrap CI that resamples the T targets; None if
    all NaN (a quantity the family leaves free)."""
    e = np.asarray(errors, dtype=float)
    if np.isnan(e).all():
        return None
    med = float(np.nanmedian(e))
    if len(e) < 2:
        return {"median": med, "ci_low": med, "ci_high": med}
    res = bootstrap(
        (np.arange(len(e)),),
        lambda idx: np.nanmedian(e[idx.astype(int)]),
        vectorized=False,
        n_resamples=n_resamples,
        confidence_level=0.95,
        method="percentile",
        random_state=np.random.default_rng(seed),
    )
    lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
    return {"median": med, "ci_low": min(lo, med), "ci_high": max(hi, med)}
