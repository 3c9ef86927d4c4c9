"""Where the learned score points: its strength along the analytic normal and tangent
directions of the constraint manifold, in the model's coordinates.

The model works in x = (φ(q) − μ)/s, φ(q) = [sin q | cos q] ∈ R^{2n}, so at a solution q
of a constraint with Jacobian Dh_c (k,n) the 2n directions of x split three ways:

* **off-torus** (n): orthogonal to the image of dx/dq (the column space of J_φ (2n,n));
  the training data never leaves the torus, so an ideal score restores these;
* **constraint rows** (k): the gradient of each residual row h_r along the torus,
  g_r = (Dh_c J_φ⁺)_r, normalised; an ideal score restores these too;
* **tangent** (n − k): an orthonormal basis of J_φ · ker Dh_c, along which the data
  spreads; an ideal score at small t is weak here.

Score-SVD reads the dimension off the gap between the normal block (n + k directions)
and the tangent block, so the ratio of the weakest normal strength to the strongest
tangent strength (the *contrast*) says how safely a sample's gap sits where it should.
Strength along a unit direction u is the RMS of uᵀs over the K perturbations.
"""

from __future__ import annotations

import numpy as np

__all__ = ["score_anatomy"]


def _phi_jacobian(q: np.ndarray, std: np.ndarray) -> np.ndarray:
    """J_φ (B,2n,n) = dx/dq of the standardised encoding at q (B,n)."""
    B, n = q.shape
    J = np.zeros((B, 2 * n, n))
    idx = np.arange(n)
    J[:, idx, idx] = np.cos(q)
    J[:, n + idx, idx] = -np.sin(q)
    return J / np.asarray(std, dtype=np.float64)[None, :, None]


def score_anatomy(S: np.ndarray, q: np.ndarray, Dh: np.ndarray, std: np.ndarray) -> dict:
    """Score strength along the analytic directions at B samples.

    S (B,2n,K): score matrices (columns = scores at K perturbations, model coordinates);
    q (B,n) rad: the clean samples; Dh (B,k,n): the constraint Jacobian at q (position rows
    in m/rad, orientation rows in rad/rad); std (2n,): the normaliser's per-coordinate std.

    Returns ``constraint_rows`` (B,k), ``off_torus`` (B,n), ``tangent`` (B,n−k) RMS
    strengths and ``contrast`` (B,): min over the n + k normal strengths divided by the
    max tangent strength (inf where k = n, no tangent direction).
    """
    S = np.asarray(S, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    Dh = np.asarray(Dh, dtype=np.float64)
    B, n = q.shape
    if S.shape[:2] != (B, 2 * n) or Dh.shape[0] != B or Dh.shape[2] != n:
        raise ValueError(
            f"shapes disagree: S {S.shape}, q {q.shape}, Dh {Dh.shape}; expected S (B,2n,K), q (B,n), Dh (B,k,n)"
        )
    k = Dh.shape[1]
    J = _phi_jacobian(q, std)
    U, _, _ = np.linalg.svd(J, full_matrices=True)  # (B,2n,2n): first n span the torus tangent
    off = U[:, :, n:]
    G = Dh @ np.linalg.pinv(J)  # (B,k,2n)
    G = G / np.linalg.norm(G, axis=2, keepdims=True)

    def rms(basis_t: np.ndarray) -> np.ndarray:  # basis_t (B,m,2n) → (B,m)
        return np.sqrt(np.mean((basis_t @ S) ** 2, axis=2))

    rows, off_rms = rms(G), rms(np.swapaxes(off, 1, 2))
    tan = np.zeros((B, 0))
    if k < n:
        _, _, Vt = np.linalg.svd(Dh, full_matrices=True)  # rows k… of Vt span ker Dh
        tangent, _ = np.linalg.qr(J @ np.swapaxes(Vt[:, k:, :], 1, 2))  # (B,2n,n−k)
        tan = rms(np.swapaxes(tangent, 1, 2))
    normal_min = np.minimum(rows.min(axis=1) if k else np.inf, off_rms.min(axis=1))
    contrast = normal_min / tan.max(axis=1) if k < n else np.full(B, np.inf)
    return {"constraint_rows": rows, "off_torus": off_rms, "tangent": tan, "contrast": contrast}
