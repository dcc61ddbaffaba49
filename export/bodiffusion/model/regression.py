"""The paper's key comparison: the same DiT backbone without diffusion, regressing the motion
directly from the condition (its noisy-motion input held at zero, its timestep at 0)."""
from __future__ import annotations

import torch

from .diffusion import split_output
from .dit import POSE_DIM, BoDiffusionDiT


class RegressionModel(BoDiffusionDiT):
    """condition (B, W, 54) → motion (B, W, 132), 6D per joint."""

    def forward(self, cond: torch.Tensor) -> torch.Tensor:  # type: ignore[override]
        zeros = cond.new_zeros(cond.shape[0], cond.shape[1], POSE_DIM)
        out = super().forward(zeros, cond.new_zeros(cond.shape[0]), cond)
        return split_output(out)[0]


def regression_loss(motion: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Per-sample mean squared error of the predicted 6D rotations."""
    return ((motion - target) ** 2).mean(dim=tuple(range(1, target.dim())))
