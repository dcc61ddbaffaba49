"""The 1€ filter (Casiez, Roussel, Vogel, CHI 2012) on a stream of poses, for online synthesis.

Each window of online synthesis is a fresh sample, so its last frame trembles from one window to
the next (jitter ~11 against the ground truth's 0.8). The filter is a low-pass whose cutoff rises
with speed: still poses are smoothed hard, fast ones follow with little lag. Here it runs on each
joint's 6D rotation, one cutoff per joint from the speed of its 6D vector (the vector form of the
filter, so that a joint's six numbers move together); the pelvis is hung under the tracked head
afterwards, so the head never lags. Frames come numbered: the step follows the real gap between
them, and a frame number that does not move forward starts the filter afresh.
The TypeScript twin is web/lib/model/oneEuroFilter.ts, whose DEFAULT_ONE_EURO the shared vectors
hold to the defaults here (`bodiffusion fixtures` writes them into tests/fixtures/synthesis.json).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class OneEuro:
    """The filter's settings. The defaults were chosen on training clips for the x̂0-model at the live
    budget by `scripts/tune_one_euro.py` (docs/one-euro-grid.json): the lowest MPJPE among settings
    whose jitter is within 1.25 × the ground truth's — 2.44 cm, jitter 0.94 (GT 0.78), where the
    ε-model's 1 Hz gave 2.56 / 0.90 and no filter 2.25 / 1.84."""

    min_cutoff: float = 2.0  # Hz, the cutoff of a still joint
    beta: float = 0.5  # cutoff added per unit of 6D speed (1/s)
    d_cutoff: float = 1.0  # Hz, the cutoff of the speed estimate

    def __post_init__(self):
        if not (self.min_cutoff > 0 and self.d_cutoff > 0 and self.beta >= 0):
            raise ValueError(f"1€ filter: cutoffs must be positive and beta not negative, got {self}")


def _alpha(cutoff, dt: float):
    return 1.0 / (1.0 + 1.0 / (2 * math.pi * cutoff * dt))


class OneEuroPoseFilter:
    """Poses (22, 6) in, smoothed poses out, one numbered frame at a time."""

    def __init__(self, fps: float, settings: OneEuro = OneEuro()):
        self.fps, self.settings = fps, settings
        self.frame: int | None = None
        self.value = self.speed = None

    def step(self, sixd: np.ndarray, frame: int) -> np.ndarray:
        sixd = np.array(sixd, dtype=np.float64)  # a copy: the state is the filter's own
        if self.frame is None or frame <= self.frame:
            self.frame, self.value, self.speed = frame, sixd, np.zeros_like(sixd)
            return sixd.copy()
        s = self.settings
        dt = (frame - self.frame) / self.fps
        self.speed = self.speed + _alpha(s.d_cutoff, dt) * ((sixd - self.value) / dt - self.speed)
        cutoff = s.min_cutoff + s.beta * np.linalg.norm(self.speed, axis=-1, keepdims=True)
        self.value = self.value + _alpha(cutoff, dt) * (sixd - self.value)
        self.frame = frame
        return self.value.copy()


def smooth_sequence(sixd: np.ndarray, fps: float, settings: OneEuro = OneEuro()) -> np.ndarray:
    """Consecutive frames (F, 22, 6) through a fresh filter."""
    f = OneEuroPoseFilter(fps, settings)
    return np.stack([f.step(x, i) for i, x in enumerate(sixd)]) if len(sixd) else np.asarray(sixd, np.float64)
