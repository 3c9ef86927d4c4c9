"""The denoiser ε̂_θ(x_t, t, c): a residual MLP with FiLM conditioning.

Paper, Appendix "Network and training details": input projection to width 512; 10
residual blocks, each pre-LayerNorm → FiLM (scale, shift) → two-layer MLP with 4× inner
width and Mish; final LayerNorm + linear. The time step is embedded sinusoidally and
passed through a two-layer MLP, the 15-D condition through a three-layer MLP, both of
width 384, and their sum drives every block's FiLM. At paper sizes: 25.6M parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from torch import nn

__all__ = ["ModelConfig", "Denoiser", "build_denoiser"]


@dataclass(frozen=True)
class ModelConfig:
    """Sizes of the denoiser: hidden ``width``, residual ``depth``, MLP ``expansion``, embedding ``emb``."""

    width: int = 512
    depth: int = 10
    expansion: int = 4
    emb: int = 384


def sinusoidal_embedding(t: torch.Tensor, dim: int, max_period: float = 10_000.0) -> torch.Tensor:
    """Sinusoidal features (B,dim) of integer steps t (B,)."""
    half = dim // 2
    freqs = torch.exp(-math.log(max_period) * torch.arange(half, device=t.device, dtype=torch.float32) / half)
    args = t.float()[:, None] * freqs[None]
    return torch.cat([torch.cos(args), torch.sin(args)], dim=1)


class FiLMBlock(nn.Module):
    """x + MLP(FiLM(LayerNorm(x); mod)), FiLM(h) = h · (1 + scale) + shift."""

    def __init__(self, width: int, expansion: int, emb: int):
        super().__init__()
        self.norm = nn.LayerNorm(width, elementwise_affine=False)
        self.film = nn.Linear(emb, 2 * width)
        self.mlp = nn.Sequential(nn.Linear(width, expansion * width), nn.Mish(), nn.Linear(expansion * width, width))
        nn.init.zeros_(self.film.weight)
        nn.init.zeros_(self.film.bias)
        nn.init.zeros_(self.mlp[2].weight)
        nn.init.zeros_(self.mlp[2].bias)

    def forward(self, x: torch.Tensor, mod: torch.Tensor) -> torch.Tensor:
        scale, shift = self.film(mod).chunk(2, dim=1)
        return x + self.mlp(self.norm(x) * (1 + scale) + shift)


class Denoiser(nn.Module):
    """ε̂_θ(x_t (B,d), t (B,) int, c (B,15)) → (B,d)."""

    def __init__(self, dim: int, cond_dim: int = 15, config: ModelConfig = ModelConfig()):
        super().__init__()
        w, e = config.width, config.emb
        self.dim, self.cond_dim, self.config = dim, cond_dim, config
        self.inp = nn.Linear(dim, w)
        self.time_mlp = nn.Sequential(nn.Linear(e, e), nn.Mish(), nn.Linear(e, e))
        self.cond_mlp = nn.Sequential(nn.Linear(cond_dim, e), nn.Mish(), nn.Linear(e, e), nn.Mish(), nn.Linear(e, e))
        self.act = nn.Mish()
        self.blocks = nn.ModuleList(FiLMBlock(w, config.expansion, e) for _ in range(config.depth))
        self.out_norm = nn.LayerNorm(w)
        self.out = nn.Linear(w, dim)

    def forward(self, x: torch.Tensor, t: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        return self.trunk(x, self.embed(t, c, x.dtype))

    def embed(self, t: torch.Tensor, c: torch.Tensor, dtype: torch.dtype = torch.float32) -> torch.Tensor:
        """The FiLM input (B,emb) of every block from steps t (B,) int and conditions c (B,15)."""
        return self.act(self.time_mlp(sinusoidal_embedding(t, self.config.emb).to(dtype)) + self.cond_mlp(c))

    def trunk(self, x: torch.Tensor, mod: torch.Tensor) -> torch.Tensor:
        """ε̂ (B,d) from x_t (B,d) and the FiLM input ``mod`` (B,emb) of :meth:`embed`."""
        h = self.inp(x)
        for block in self.blocks:
            h = block(h, mod)
        return self.out(self.out_norm(h))


def build_denoiser(robot, preset="cpu") -> Denoiser:
    """The denoiser for ``robot`` (input 2n: φ(q) = (sin q, cos q)) at the sizes of ``robot``'s run at ``preset``
    (:meth:`ikgeo.presets.Preset.for_robot`)."""
    from ikgeo.presets import get_preset
    from ikgeo.robots import load_robot

    robot = load_robot(robot) if isinstance(robot, str) else robot
    return Denoiser(2 * robot.n, 15, get_preset(preset).for_robot(robot.name).model)
