"""The BoDiffusion denoiser: a DiT over the frames of a window, in one file.

One token per frame: the noisy motion x_t (22 joints × 6D = 132) concatenated with a linear
embedding of the 54-D 3-point condition (→ 18 · 22 = 396), projected to the hidden size, plus a
sinusoidal encoding of the frame index. N DiT blocks with adaLN-Zero, whose scale, shift and gate
come from the timestep embedding only. Per joint the output has 12 channels: ε (6) and the
variance interpolation v (6). The diffusion math lives in diffusion.py.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import torch
from torch import nn

from ..core.features import CONDITION_DIM
from ..core.skeleton import NUM_JOINTS

POSE_DIM = NUM_JOINTS * 6
COND_EMBED_DIM = 18 * NUM_JOINTS
OUT_CHANNELS = 12


@dataclass(frozen=True)
class ModelConfig:
    depth: int = 4
    hidden: int = 256
    heads: int = 4
    mlp_ratio: float = 4.0
    window: int = 41

    def to_dict(self) -> dict:
        return asdict(self)


MODEL_CONFIGS = {
    "paper": ModelConfig(depth=12, hidden=384, heads=6),
    "web": ModelConfig(depth=3, hidden=256, heads=4),
    "tiny": ModelConfig(depth=2, hidden=64, heads=2),
}


def sinusoidal(positions: torch.Tensor, dim: int, max_period: float = 10000.0) -> torch.Tensor:
    """(N,) float positions → (N, dim) [cos | sin] features, as DiT embeds timesteps."""
    half = dim // 2
    freqs = torch.exp(-math.log(max_period) * torch.arange(half, dtype=torch.float32, device=positions.device) / half)
    args = positions.float()[:, None] * freqs[None]
    return torch.cat([torch.cos(args), torch.sin(args)], dim=-1)


def modulate(x: torch.Tensor, shift: torch.Tensor, scale: torch.Tensor) -> torch.Tensor:
    return x * (1 + scale[:, None]) + shift[:, None]


class TimestepEmbedder(nn.Module):
    def __init__(self, hidden: int, frequency_dim: int = 256):
        super().__init__()
        self.frequency_dim = frequency_dim
        self.mlp = nn.Sequential(nn.Linear(frequency_dim, hidden), nn.SiLU(), nn.Linear(hidden, hidden))

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        return self.mlp(sinusoidal(t, self.frequency_dim))


class DiTBlock(nn.Module):
    def __init__(self, hidden: int, heads: int, mlp_ratio: float, dropout: float = 0.0):
        super().__init__()
        self.norm1 = nn.LayerNorm(hidden, elementwise_affine=False, eps=1e-6)
        self.attn = nn.MultiheadAttention(hidden, heads, batch_first=True)
        self.norm2 = nn.LayerNorm(hidden, elementwise_affine=False, eps=1e-6)
        mlp = int(hidden * mlp_ratio)
        self.mlp = nn.Sequential(nn.Linear(hidden, mlp), nn.GELU(approximate="tanh"), nn.Linear(mlp, hidden))
        self.adaLN_modulation = nn.Sequential(nn.SiLU(), nn.Linear(hidden, 6 * hidden))
        self.drop = nn.Dropout(dropout)  # on each residual branch, in training only (no weights: checkpoints unchanged)

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        shift_msa, scale_msa, gate_msa, shift_mlp, scale_mlp, gate_mlp = self.adaLN_modulation(c).chunk(6, dim=1)
        h = modulate(self.norm1(x), shift_msa, scale_msa)
        x = x + gate_msa[:, None] * self.drop(self.attn(h, h, h, need_weights=False)[0])
        return x + gate_mlp[:, None] * self.drop(self.mlp(modulate(self.norm2(x), shift_mlp, scale_mlp)))


class FinalLayer(nn.Module):
    def __init__(self, hidden: int, out: int):
        super().__init__()
        self.norm = nn.LayerNorm(hidden, elementwise_affine=False, eps=1e-6)
        self.linear = nn.Linear(hidden, out)
        self.adaLN_modulation = nn.Sequential(nn.SiLU(), nn.Linear(hidden, 2 * hidden))

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        shift, scale = self.adaLN_modulation(c).chunk(2, dim=1)
        return self.linear(modulate(self.norm(x), shift, scale))


class BoDiffusionDiT(nn.Module):
    """x_t (B, W, 132), timestep (B,) float, condition (B, W, 54) → (B, W, 22 · 12). `dropout`: of the
    blocks' residual branches while training (a regulariser; DiT has none), not part of the model."""

    def __init__(self, config: ModelConfig, dropout: float = 0.0):
        super().__init__()
        self.config = config
        self.cond_embed = nn.Linear(CONDITION_DIM, COND_EMBED_DIM)
        self.input_proj = nn.Linear(POSE_DIM + COND_EMBED_DIM, config.hidden)
        self.t_embedder = TimestepEmbedder(config.hidden)
        self.blocks = nn.ModuleList(DiTBlock(config.hidden, config.heads, config.mlp_ratio, dropout) for _ in range(config.depth))
        self.final_layer = FinalLayer(config.hidden, NUM_JOINTS * OUT_CHANNELS)
        self._initialize()

    def _initialize(self) -> None:
        def basic(module):
            if isinstance(module, nn.Linear):
                nn.init.xavier_uniform_(module.weight)
                if module.bias is not None:
                    nn.init.zeros_(module.bias)
        self.apply(basic)
        nn.init.normal_(self.t_embedder.mlp[0].weight, std=0.02)
        nn.init.normal_(self.t_embedder.mlp[2].weight, std=0.02)
        for block in self.blocks:  # adaLN-Zero: every block starts as the identity
            nn.init.zeros_(block.adaLN_modulation[-1].weight)
            nn.init.zeros_(block.adaLN_modulation[-1].bias)
        nn.init.zeros_(self.final_layer.adaLN_modulation[-1].weight)
        nn.init.zeros_(self.final_layer.adaLN_modulation[-1].bias)
        nn.init.zeros_(self.final_layer.linear.weight)
        nn.init.zeros_(self.final_layer.linear.bias)

    def forward(self, x_t: torch.Tensor, timestep: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        frames = torch.arange(x_t.shape[1], device=x_t.device)
        tokens = self.input_proj(torch.cat([x_t, self.cond_embed(cond)], dim=-1))
        tokens = tokens + sinusoidal(frames, self.config.hidden)[None]
        c = self.t_embedder(timestep)
        for block in self.blocks:
            tokens = block(tokens, c)
        return self.final_layer(tokens, c)


def parameter_count(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
