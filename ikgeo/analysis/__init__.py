"""Analyses of the trained model: intrinsic dimension (Score-SVD, Score-SVD†, baselines)."""

from ikgeo.analysis.score_svd import gap_estimate, score_matrix, score_svd

__all__ = ["score_matrix", "gap_estimate", "score_svd"]
