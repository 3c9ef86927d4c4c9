"""Latent interpolation between IK solutions (paper Section "Linear latent interpolation",
Appendix "Latent Interpolation").

For a target with analytic solution set Q, endpoint pairs (q_a, q_b) are chosen at given
percentiles of Q's pairwise joint-space separations; both are encoded, partially
DDIM-inverted to t̄ (eq. ``eq:ddim_inv``), interpolated on an α grid (straight line or
slerp), decoded back through g_c (DDIM from t̄ to 0, then atan2), and the constraint
error of every decoded configuration is measured.

Local-flattening diagnostics along the straight path x(α) = (1−α) x_a + α x_b with unit
direction v̂ = (x_b − x_a)/‖x_b − x_a‖ and u(α) = Dg_c(x(α)) v̂ (``torch.func.jvp``
through the whole decode, atan2 included):

* ρ(α) = ‖u(α)‖ (rad per latent unit), ν(α) = ‖x_b − x_a‖ ρ(α) (rad per unit α);
* τ(α) = ‖Π_{ker Dh_c(q(α))} u(α)‖ / ‖u(α)‖, the tangent overlap, against the
  random-direction baseline τ_rand = √((n−k)/n) (E‖Πr‖² = tr Π / n for r uniform on
  the sphere) and Δ_rel = (τ_med − τ_rand)/τ_rand.
"""

from __future__ import annotations

import numpy as np
import torch
from torch.func import jvp

from ikgeo.constraints import Constraint
from ikgeo.diffusion.ddim import decode_from, invert

__all__ = ["PERCENTILES", "select_pairs", "latent_paths", "decode_paths", "directional_derivative",
           "diagnostics", "wrapped_distance"]

PERCENTILES = (10.0, 32.5, 55.0, 77.5, 100.0)


def wrapped_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """ℓ2 joint-space distance with each angle difference wrapped into (−π, π] (broadcasting)."""
    d = np.pi - np.mod(np.pi - (a - b), 2 * np.pi)
    return np.linalg.norm(d, axis=-1)


def select_pairs(solutions: np.ndarray, percentiles=PERCENTILES, rng: np.random.Generator | None = None,
                 max_points: int = 400) -> tuple[np.ndarray, np.ndarray]:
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


def latent_paths(xa: torch.Tensor, xb: torch.Tensor, alphas: torch.Tensor, mode: str = "lin") -> torch.Tensor:
    """Interpolants (P,A,d) between latents xa, xb (P,d) at α (A,): 'lin' straight line, 'slerp' great circle."""
    a = alphas.to(xa.dtype)[None, :, None]
    if mode == "lin":
        return (1 - a) * xa[:, None] + a * xb[:, None]
    if mode != "slerp":
        raise ValueError(f"mode must be 'lin' or 'slerp', got {mode!r}")
    cos = (xa * xb).sum(-1) / (xa.norm(dim=-1) * xb.norm(dim=-1)).clamp_min(1e-12)
    omega = torch.arccos(cos.clamp(-1 + 1e-7, 1 - 1e-7))[:, None, None]
    s = torch.sin(omega)
    return (torch.sin((1 - a) * omega) / s) * xa[:, None] + (torch.sin(a * omega) / s) * xb[:, None]


def decode_paths(tm, x: torch.Tensor, c: torch.Tensor, t_bar: int) -> torch.Tensor:
    """q = atan2 ∘ g_c(x): latents x (B,d) at level t̄ with conditions c (B,15) -> joint angles (B,n) rad."""
    return tm.normalizer.decode(decode_from(tm.denoiser, tm.schedule, x, c, t_bar))


def directional_derivative(tm, x: torch.Tensor, v: torch.Tensor, c: torch.Tensor, t_bar: int):
    """(q, u): decoded q (B,n) and u = Dg_c(x) v (B,n), forward-mode through DDIM and atan2."""
    return jvp(lambda z: decode_paths(tm, z, c, t_bar), (x,), (v,))


@torch.no_grad()
def _invert(tm, q: np.ndarray, c: torch.Tensor, t_bar: int, refine: int) -> torch.Tensor:
    return invert(tm.denoiser, tm.schedule, tm.normalizer.encode(q), c, t_bar, refine=refine)


def diagnostics(tm, robot, constraint: Constraint, pairs: np.ndarray, condition: np.ndarray, t_bar: int,
                n_alpha: int = 21, mode: str = "lin", refine: int = 0, derivatives: bool = True) -> dict:
    """Decode the interpolation of every pair (P,2,n) of one target at t̄ and measure it.

    Returns arrays over (P,A): ``q`` (P,A,n), ``pos_mm``, ``orn_deg``, and with
    ``derivatives`` (straight line only) ``rho``, ``nu``, ``tau`` (NaN where k = n).
    """
    P, _, n = pairs.shape
    c = torch.as_tensor(np.repeat(np.asarray(condition)[None], P, axis=0), dtype=torch.float32)
    xa = _invert(tm, pairs[:, 0], c, t_bar, refine)
    xb = _invert(tm, pairs[:, 1], c, t_bar, refine)
    alphas = torch.linspace(0.0, 1.0, n_alpha)
    x = latent_paths(xa, xb, alphas, mode)  # (P,A,d)
    cc = c[:, None].expand(P, n_alpha, c.shape[-1]).reshape(P * n_alpha, -1)
    flat = x.reshape(P * n_alpha, -1)
    out = {}
    if derivatives:
        if mode != "lin":
            raise ValueError("derivatives are defined along the straight path (mode='lin')")
        delta = xb - xa
        vhat = delta / delta.norm(dim=-1, keepdim=True).clamp_min(1e-12)
        q_t, u_t = directional_derivative(tm, flat, vhat[:, None].expand(P, n_alpha, -1).reshape(P * n_alpha, -1),
                                          cc, t_bar)
        q = q_t.detach().double().numpy()
        u = u_t.detach().double().numpy()
        rho = np.linalg.norm(u, axis=1)
        nu = rho * np.repeat(delta.norm(dim=-1).double().numpy(), n_alpha)
        qw = robot.wrap(q)
        if constraint.k < robot.n:
            Pi = constraint.tangent_projector(robot, qw)
            tau = np.linalg.norm(np.einsum("bij,bj->bi", Pi, u), axis=1) / np.maximum(rho, 1e-300)
        else:
            tau = np.full(len(q), np.nan)
        out.update(rho=rho.reshape(P, n_alpha), nu=nu.reshape(P, n_alpha), tau=tau.reshape(P, n_alpha))
    else:
        with torch.no_grad():
            q = decode_paths(tm, flat, cc, t_bar).double().numpy()
        qw = robot.wrap(q)
    pos, orn = constraint.errors(robot, qw)
    out.update(q=qw.reshape(P, n_alpha, n), pos_mm=pos.reshape(P, n_alpha), orn_deg=orn.reshape(P, n_alpha))
    return out
