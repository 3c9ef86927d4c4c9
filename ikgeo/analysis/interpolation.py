"""Latent interpolation between IK solutions (paper Section "Linear latent interpolation",
Appendix "Latent Interpolation").

For a target with analytic solution set Q, endpoint pairs (q_a, q_b) are chosen at given
percentiles of Q's pairwise joint-space separations; both are encoded, partially
DDIM-inverted to t̄ (eq. ``eq:ddim_inv``), interpolated on an α grid (straight line or
slerp), decoded back through g_c (DDIM from t̄ to 0, then atan2), and the constraint
error of every decoded configuration is measured.

Local-flattening diagnostics along the straight path x(α) = (1−α) x_a + α x_b with unit
direction v̂ = (x_b − x_a)/‖x_b − x_a‖ and u(α) = Dg_c(x(α)) v̂ (``torch.func.jvp``
through the whole decode, atan2 included, with the network's weights held constant:
:mod:`ikgeo.diffusion.forward_mode`):

* ρ(α) = ‖u(α)‖ (rad per latent unit), ν(α) = ‖x_b − x_a‖ ρ(α) (rad per unit α);
* τ(α) = ‖Π_{ker Dh_c(q(α))} u(α)‖ / ‖u(α)‖, the tangent overlap, against the
  random-direction baseline τ_rand = √((n−k)/n) (E‖Πr‖² = tr Π / n for r uniform on
  the sphere) and Δ_rel = (τ_med − τ_rand)/τ_rand.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import torch

from ikgeo.constraints import Constraint
from ikgeo.diffusion import TrainedModel
from ikgeo.diffusion.ddim import decode_from, invert
from ikgeo.diffusion.forward_mode import constant_weight_copy, jvp_in_input
from ikgeo.endpoints import PERCENTILES, select_pairs, wrapped_distance
from ikgeo.robots import Robot

__all__ = [
    "PERCENTILES",
    "select_pairs",
    "latent_paths",
    "decode_paths",
    "directional_derivative",
    "diagnostics",
    "wrapped_distance",
]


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


def decode_paths(tm: TrainedModel, x: torch.Tensor, c: torch.Tensor, t_bar: int) -> torch.Tensor:
    """q = atan2 ∘ g_c(x): latents x (B,d) at level t̄ with conditions c (B,15) -> joint angles (B,n) rad."""
    return tm.normalizer.decode(decode_from(tm.denoiser, tm.schedule, x, c, t_bar))


def directional_derivative(
    tm: TrainedModel, x: torch.Tensor, v: torch.Tensor, c: torch.Tensor, t_bar: int
) -> tuple[torch.Tensor, torch.Tensor]:
    """(q, u): decoded q (B,n) and u = Dg_c(x) v (B,n), forward-mode (``torch.func.jvp``) through DDIM and
    atan2; q is bit-identical to :func:`~ikgeo.analysis.interpolation.decode_paths`."""
    constant = dataclasses.replace(tm, denoiser=constant_weight_copy(tm.denoiser))
    return jvp_in_input(lambda z: decode_paths(constant, z, c, t_bar), x, v)


def _chunked(fn: Callable[..., torch.Tensor | tuple[torch.Tensor, ...]], *arrays, chunk: int):
    """fn applied to row chunks of equally long tensors, outputs concatenated (bounds peak memory)."""
    outs = [fn(*(a[i : i + chunk] for a in arrays)) for i in range(0, arrays[0].shape[0], chunk)]
    if isinstance(outs[0], tuple):
        return tuple(torch.cat(parts) for parts in zip(*outs))
    return torch.cat(outs)


@torch.no_grad()
def _invert(tm: TrainedModel, q: np.ndarray, c: torch.Tensor, t_bar: int, refine: int, chunk: int) -> torch.Tensor:
    return _chunked(
        lambda x, cc: invert(tm.denoiser, tm.schedule, x, cc, t_bar, refine=refine),
        tm.normalizer.encode(q),
        c,
        chunk=chunk,
    )


def diagnostics(
    tm: TrainedModel,
    robot: Robot,
    constraint: Constraint | list[Constraint],
    pairs: np.ndarray,
    condition: np.ndarray,
    t_bar: int,
    n_alpha: int = 21,
    mode: str = "lin",
    refine: int = 0,
    derivatives: bool = True,
    chunk: int = 4096,
) -> dict:
    """Decode the interpolation of every endpoint pair and measure it; batched over targets.

    One target: ``constraint`` a :class:`~ikgeo.Constraint`, ``pairs`` (P,2,n) rad, ``condition``
    (15,); returns arrays over (P,A). Several targets at once: a list of G constraints,
    pairs (G,P,2,n), conditions (G,15); returns arrays over (G,P,A). All network passes
    (inversion, decode, jvp) run on the G·P·A rows together in chunks of ``chunk`` rows.

    Keys: ``q`` (…,A,n) rad, ``pos_mm``, ``orn_deg``, ``latent_distance`` (…,) the endpoints' ‖x_b − x_a‖, and
    with ``derivatives`` (straight
    line only) ``rho`` (rad per latent unit), ``nu`` (rad per unit α), ``tau`` (NaN where k = n).
    """
    single = isinstance(constraint, Constraint)
    constraints = [constraint] if single else list(constraint)
    pairs = np.asarray(pairs)[None] if single else np.asarray(pairs)
    conds = np.asarray(condition, dtype=float).reshape(len(constraints), -1)
    if pairs.ndim != 4 or pairs.shape[0] != len(constraints) or pairs.shape[2] != 2:
        raise ValueError(
            f"pairs must be (P,2,n) for one constraint or (G,P,2,n) for G constraints, "
            f"got {pairs.shape} for {len(constraints)} constraint(s)"
        )
    if derivatives and mode != "lin":
        raise ValueError("derivatives are defined along the straight path (mode='lin')")
    G, P, _, n = pairs.shape
    A = n_alpha
    c = torch.as_tensor(np.repeat(conds, P, axis=0), dtype=torch.float32)  # (G·P,15)
    xa = _invert(tm, pairs[:, :, 0].reshape(G * P, n), c, t_bar, refine, chunk)
    xb = _invert(tm, pairs[:, :, 1].reshape(G * P, n), c, t_bar, refine, chunk)
    alphas = torch.linspace(0.0, 1.0, A)
    flat = latent_paths(xa, xb, alphas, mode).reshape(G * P * A, -1)
    cc = c[:, None].expand(G * P, A, c.shape[-1]).reshape(G * P * A, -1)
    delta = xb - xa
    out = {"latent_distance": delta.norm(dim=-1).double().numpy().reshape(G, P)}
    if derivatives:
        vhat = delta / delta.norm(dim=-1, keepdim=True).clamp_min(1e-12)
        v = vhat[:, None].expand(G * P, A, -1).reshape(G * P * A, -1)
        q_t, u_t = _chunked(lambda x, vv, ci: directional_derivative(tm, x, vv, ci, t_bar), flat, v, cc, chunk=chunk)
        q = q_t.detach().double().numpy()
        u = u_t.detach().double().numpy()
        rho = np.linalg.norm(u, axis=1)
        out["rho"] = rho.reshape(G, P, A)
        out["nu"] = (rho * np.repeat(delta.norm(dim=-1).double().numpy(), A)).reshape(G, P, A)
    else:
        with torch.no_grad():
            q = _chunked(lambda x, ci: decode_paths(tm, x, ci, t_bar), flat, cc, chunk=chunk).double().numpy()
    qw = robot.wrap(q).reshape(G, P * A, n)
    pos = np.empty((G, P * A))
    orn = np.empty((G, P * A))
    tau = np.full((G, P * A), np.nan)
    for g, con in enumerate(constraints):  # cheap NumPy per target; each call is vectorised over P·A
        pos[g], orn[g] = con.errors(robot, qw[g])
        if derivatives and con.k < robot.n:
            ug = u.reshape(G, P * A, n)[g]
            Pi = con.tangent_projector(robot, qw[g])
            tau[g] = np.linalg.norm(np.einsum("bij,bj->bi", Pi, ug), axis=1) / np.maximum(rho.reshape(G, -1)[g], 1e-300)
    if derivatives:
        out["tau"] = tau.reshape(G, P, A)
    out.update(q=qw.reshape(G, P, A, n), pos_mm=pos.reshape(G, P, A), orn_deg=orn.reshape(G, P, A))
    return {k: v[0] for k, v in out.items()} if single else out
