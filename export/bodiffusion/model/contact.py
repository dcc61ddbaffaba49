"""The foot-contact estimator: which of the four foot joints (ankles, toes) are planted at the newest
frame of a tracking window, from the same 54-D condition the body models read.

A foot joint is planted when it moves slower than the field's contact speed (0.3 m/s, FCAcc's
threshold) and is near the floor (ankle under 15 cm, toe under 6 cm: on the training clips 97 % and
95 % of the slow frames of each; the rest is a foot held still in the air, which must not be put
on the floor). The network is small and causal: temporal convolutions over the window, read out at
its last frame, so that a live page can run it for the newest frame beside the body model (a few
hundred thousand weights; one forward is a fraction of the body model's). It is trained on its
own, from the window cache, independently of the body model: both shipped models share it.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from ..core.features import CONDITION_DIM
from ..core.skeleton import FOOT_JOINTS, Skeleton

CONTACT_SPEED_M_S = 0.3  # the field's FCAcc threshold (AvatarJLM's 0.005 m per frame at 60 Hz)
CONTACT_HEIGHT_M = np.array([0.15, 0.15, 0.06, 0.06])  # FOOT_JOINTS: left ankle, right ankle, left toe, right toe


def contact_labels(skeleton: Skeleton, local_rot: np.ndarray, root_pos: np.ndarray, fps: float) -> np.ndarray:
    """Poses (..., F + 1, 22, 3, 3) and roots (..., F + 1, 3) → planted (..., F, 4) of FOOT_JOINTS at
    frames 1 … F (the first frame only gives the speed)."""
    _, pos = skeleton.forward_kinematics(local_rot, root_pos)
    feet = pos[..., FOOT_JOINTS, :]
    speed = np.linalg.norm(np.diff(feet, axis=-3), axis=-1) * fps
    return (speed < CONTACT_SPEED_M_S) & (feet[..., 1:, :, 1] < CONTACT_HEIGHT_M)


TRUE_CONTACT = "truth"  # in place of an estimator: the ground truth's own labels (a bound on what an estimate can give)


def true_contact(skeleton: Skeleton, local_rot: np.ndarray, root_pos: np.ndarray, fps: float) -> np.ndarray:
    """Poses (F, 22, 3, 3) and roots (F, 3) → their own planted labels (F, 4) as probabilities (0 or
    1), each frame's from itself and the frame before (causal, as an estimate must be); the first
    frame takes the second's."""
    planted = contact_labels(skeleton, local_rot, root_pos, fps).astype(np.float32)
    return np.concatenate([planted[:1], planted]) if len(planted) else np.zeros((len(local_rot), 4), np.float32)


class _Block(nn.Module):
    def __init__(self, width: int, dilation: int):
        super().__init__()
        self.conv = nn.Conv1d(width, width, 3, padding=0, dilation=dilation)
        self.pad = 2 * dilation  # on the left only: a frame sees itself and the frames before it

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        return h + nn.functional.gelu(self.conv(nn.functional.pad(h, (self.pad, 0))))


SHORT_DILATIONS = (1, 2, 4, 8)  # the first estimator's: a receptive field of 31 frames, within the body models' 41
WIDTH = 128  # its channels


def dilations_for(window: int) -> tuple[int, ...]:
    """Doubling dilations (1, 2, 4, …) of kernel-3 blocks until their receptive field spans `window` frames."""
    dilations = [1]
    while 1 + 2 * sum(dilations) < window:
        dilations.append(2 * dilations[-1])
    return tuple(dilations)


class ContactNet(nn.Module):
    """Conditions (B, W, 54) → logits (B, 4) of FOOT_JOINTS being planted at the window's last frame.
    Causal and convolutional, so any W runs; what it reads is its blocks' receptive field (the
    default's 31 frames, dilations_for(W) for a window of history)."""

    def __init__(self, width: int = WIDTH, dilations: tuple[int, ...] = SHORT_DILATIONS):
        super().__init__()
        self.width, self.dilations = width, tuple(dilations)
        self.register_buffer("mean", torch.zeros(CONDITION_DIM))
        self.register_buffer("std", torch.ones(CONDITION_DIM))
        self.inp = nn.Conv1d(CONDITION_DIM, width, 1)
        self.blocks = nn.ModuleList(_Block(width, d) for d in dilations)
        self.out = nn.Sequential(nn.Linear(width, width), nn.GELU(), nn.Dropout(0.1), nn.Linear(width, len(FOOT_JOINTS)))

    def forward(self, cond: torch.Tensor) -> torch.Tensor:
        h = self.inp(((cond - self.mean) / self.std).transpose(1, 2))
        for block in self.blocks:
            h = block(h)
        return self.out(h[:, :, -1])


def contact_counts(estimate: np.ndarray, truth: np.ndarray) -> dict:
    """True/false positives/negatives of planted estimates against labels (booleans, any shape)."""
    e, t = np.asarray(estimate, bool), np.asarray(truth, bool)
    return {"c_tp": int(np.sum(e & t)), "c_fp": int(np.sum(e & ~t)), "c_fn": int(np.sum(~e & t)), "c_tn": int(np.sum(~e & ~t))}


def contact_scores(counts: dict) -> dict:
    """Balanced accuracy (FCAcc's definition) and F1 of `contact_counts` (pooled as sums), in %."""
    tp, fp, fn, tn = (counts[k] for k in ("c_tp", "c_fp", "c_fn", "c_tn"))
    return {"contact_fcacc": float(50 * (tp / max(tp + fn, 1) + tn / max(tn + fp, 1))),
            "contact_f1": float(100 * 2 * tp / max(2 * tp + fp + fn, 1))}
