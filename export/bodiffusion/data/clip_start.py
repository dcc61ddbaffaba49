"""Windows as a clip's first second is shown online: the training's clip-start augmentation.

Online, the window ending at a clip's frame j < W reaches back before the clip's first frame, and
inference (synthesis/inference.py `_front_padded`, the page alike) fills those frames with the
first one held: a person who stood frozen, then began to move. The window cache holds whole windows
only, so the models never saw such a window, yet a fifth of the validation split's frames are in
one (Bandai's clips are 3 s long, HDM05's 2 s: 30 % and 55 % of their frames). A window drawn for
training gets, with probability START_SHARE, its first n frames (n uniform in 1 … W, the number a
clip's frame W − n has) replaced by the frame after them, as if the clip began there.
"""
from __future__ import annotations

import numpy as np

START_SHARE = 0.25  # the windows cut as a clip start: about the validation split's share of such frames


def as_clip_starts(rng: np.random.Generator, rot: np.ndarray, root: np.ndarray,
                   share: float = START_SHARE) -> tuple[np.ndarray, np.ndarray]:
    """Windows of W + 1 frames, local rotations (N, W + 1, 22, 3, 3) and roots (N, W + 1, 3) → the
    same with a random `share` of them front-padded as inference pads a clip's first frames: window
    k's first n_k frames (n_k uniform in 1 … W) hold its frame n_k. New arrays."""
    rot, root = np.array(rot), np.array(root)
    frames = rot.shape[1]
    chosen = np.flatnonzero(rng.random(len(rot)) < share)
    held = rng.integers(1, frames, len(chosen))  # frames held before the clip's "first": 1 … W
    for k, n in zip(chosen, held):
        rot[k, :n], root[k, :n] = rot[k, n], root[k, n]
    return rot, root
