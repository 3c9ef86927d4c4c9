"""Neighbourhood estimators of intrinsic dimension on point clouds in joint space, the baselines Score-SVD is
compared with (paper Appendix "Intrinsic Dimension Estimation"): local MLE and TwoNN from scikit-dimension, and
local PCA computed for all points in one batched SVD (the same neighbourhoods and dimensions as
scikit-dimension's ``lPCA``)."""

from __future__ import annotations

import numpy as np

__all__ = ["LOCAL_PCA_NEIGHBOURS", "MIN_POINTS", "baselines", "local_pca_dimensions", "local_pca_spectra"]

# neighbourhood size of the local-PCA baselines
LOCAL_PCA_NEIGHBOURS = 20
# the fewest distinct points the estimates take: MLE with 10 neighbours needs 11 besides the point itself
MIN_POINTS = 12


def local_pca_spectra(q: np.ndarray, n_neighbors: int) -> np.ndarray:
    """Explained variances (N, min(n_neighbors, n)), descending, of each point's neighbourhood in q (N,n): its
    ``n_neighbors`` nearest other points (the point itself excluded), centred. The same neighbourhoods and
    spectra as scikit-dimension's ``lPCA().fit_pw`` (sklearn ``NearestNeighbors``, PCA's
    ``explained_variance_``), for all points in one batched SVD instead of one PCA fit per point."""
    from sklearn.neighbors import NearestNeighbors

    _, idx = NearestNeighbors(n_neighbors=n_neighbors).fit(q).kneighbors()
    nb = q[idx]  # (N,k,n)
    nb = nb - nb.mean(axis=1, keepdims=True)
    return np.linalg.svd(nb, compute_uv=False) ** 2 / (n_neighbors - 1)


def local_pca_dimensions(spectra: np.ndarray, ratio: float) -> np.ndarray:
    """Pointwise local-PCA dimensions (N,) from explained variances (N,m) (:func:`~ikgeo.analysis.neighbourhood.local_pca_spectra`): the
    number of leading components whose cumulative share of the variance first reaches ``ratio`` (scikit-dimension's
    ``lPCA(ver="ratio", alphaRatio=ratio)``)."""
    share = np.cumsum(spectra, axis=1)
    share = share / share.max(axis=1, keepdims=True)
    return (share < ratio).sum(axis=1) + 1


def baselines(q: np.ndarray) -> dict[str, float]:
    """Neighbourhood estimates of one point cloud q (N,n) in joint space: MLE and TwoNN from scikit-dimension,
    local PCA batched (:func:`~ikgeo.analysis.neighbourhood.local_pca_spectra`, the same dimensions as scikit-dimension's ``lPCA``). Every
    estimate is NaN for fewer than ``MIN_POINTS`` distinct points. Duplicates are merged first: a zero distance
    makes MLE and TwoNN undefined, and with them gone and ``MIN_POINTS`` points none of scikit-dimension's
    warnings (neighbours ≥ points, duplicate points) can arise, so none is filtered."""
    import skdim

    q = np.unique(np.round(q, 9), axis=0)
    out = {k: float("nan") for k in ("mle_nn2", "mle_nn10", "pca90", "pca99", "twonn")}
    if len(q) < MIN_POINTS:
        return out
    out["mle_nn2"] = float(skdim.id.MLE().fit(q, n_neighbors=2).dimension_)
    out["mle_nn10"] = float(skdim.id.MLE().fit(q, n_neighbors=10).dimension_)
    spectra = local_pca_spectra(q, min(LOCAL_PCA_NEIGHBOURS, len(q) - 1))
    out["pca90"] = float(np.median(local_pca_dimensions(spectra, 0.90)))
    out["pca99"] = float(np.median(local_pca_dimensions(spectra, 0.99)))
    out["twonn"] = float(skdim.id.TwoNN().fit(q).dimension_)
    return out
