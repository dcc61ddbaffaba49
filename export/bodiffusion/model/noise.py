"""The diffusion model's noise for numbered frames, the same in Python and TypeScript
(web/lib/model/frameNoise.ts; the shared vectors in tests/fixtures/sampler.json pin both).

Counter-based, so that any frame's values can be made alone, in any order and batch: a frame's
key is a hash of (seed, sample, frame number), its i-th uniform is splitmix32's i-th output from
that key (the murmur3 finaliser of key + (i + 1)·golden ratio, all modulo 2³²), and uniforms pair
up through Box–Muller (float64, rounded to float32 at the end). Draw d of a frame holds values
d·132 … d·132 + 131, so x_T is the same however many step draws follow it.
"""
from __future__ import annotations

import numpy as np
import torch

from .dit import POSE_DIM

_GOLDEN = np.uint32(0x9E3779B9)


def _mix32(h: np.ndarray) -> np.ndarray:
    """murmur3's 32-bit finaliser on uint32 arrays (wrapping arithmetic)."""
    h = h ^ (h >> np.uint32(16))
    h = h * np.uint32(0x85EBCA6B)
    h = h ^ (h >> np.uint32(13))
    h = h * np.uint32(0xC2B2AE35)
    return h ^ (h >> np.uint32(16))


def _frame_keys(seed: int, sample: int, numbers: np.ndarray) -> np.ndarray:
    stream = _mix32(_mix32(np.array([seed & 0xFFFFFFFF], np.uint32)) + np.uint32(sample & 0xFFFFFFFF))
    return _mix32(stream + (numbers.astype(np.int64) & 0xFFFFFFFF).astype(np.uint32))


def frame_noise(seed: int, frames: np.ndarray, draws: int, sample: int = 0) -> torch.Tensor:
    """`draws` standard normal poses for each frame number in `frames` (any shape, any integers)
    → (draws, *frames.shape, 132); a frame's values depend on (seed, sample, number) only."""
    frames = np.asarray(frames)
    numbers, inverse = np.unique(frames, return_inverse=True)
    counters = (np.arange(draws * POSE_DIM, dtype=np.uint32) + np.uint32(1)) * _GOLDEN
    bits = _mix32(_frame_keys(seed, sample, numbers)[:, None] + counters[None])
    u = bits.astype(np.float64) / 2.0 ** 32
    radius, angle = np.sqrt(-2.0 * np.log(1.0 - u[:, 0::2])), 2.0 * np.pi * u[:, 1::2]
    values = np.empty(u.shape, np.float64)
    values[:, 0::2], values[:, 1::2] = radius * np.cos(angle), radius * np.sin(angle)
    table = values.astype(np.float32).reshape(len(numbers), draws, POSE_DIM).transpose(1, 0, 2)
    return torch.from_numpy(np.ascontiguousarray(table[:, inverse.reshape(frames.shape)]))
