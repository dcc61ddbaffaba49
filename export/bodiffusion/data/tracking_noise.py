"""Tracking as a headset and its controllers give it rather than as motion capture does: the training's
tracking-noise augmentation.

Our conditions are taken from mocap joints, which are exact and sit where the model's wrists are. A
user's controllers are neither: each is held in the hand its own way (a constant offset and turn of
the tracked point against the wrist, per person and per grip), and every reading jitters (inside-out
tracking: well under a millimetre for the headset, a few for controllers). A window drawn for
training gets, with probability NOISY_SHARE, a grip of its own for each hand and a fresh jitter on
every frame; the target stays the motion as captured, so that the model learns to read through them.
Drift is left out: inside-out tracking places the controllers with the headset's own cameras, and
the canonical window frame takes away where the headset itself has drifted to.
"""
from __future__ import annotations

import numpy as np

from ..core.rotations import axis_angle_to_matrix

NOISY_SHARE = 0.5  # the windows that get noise: the rest keep the exact tracking the page's recordings give
GRIP_M = 0.015  # each hand's constant offset (m, per axis of the hand's frame)
GRIP_RAD = np.deg2rad(5.0)  # … and turn (per component of the rotation vector, in the hand's frame)
JITTER_M = np.array([0.0005, 0.002, 0.002])  # per-frame position noise (m, per axis) of head, left, right
JITTER_RAD = np.deg2rad(np.array([0.2, 0.5, 0.5]))  # … and rotation noise (per rotation-vector component)


def noisy_tracking(rng: np.random.Generator, track_rot: np.ndarray, track_pos: np.ndarray,
                   share: float = NOISY_SHARE) -> tuple[np.ndarray, np.ndarray]:
    """Windows of tracking, rotations (N, F, 3, 3, 3) and positions (N, F, 3, 3) of head, left and
    right wrist → the same with a random `share` of the windows held and read as a headset's:
    each hand's grip (constant over the window) and every joint's per-frame jitter. New arrays."""
    rot, pos = np.array(track_rot, dtype=np.float64), np.array(track_pos, dtype=np.float64)
    noisy = np.flatnonzero(rng.random(len(pos)) < share)
    if not len(noisy):
        return rot, pos
    n, frames = len(noisy), pos.shape[1]
    r, p = rot[noisy], pos[noisy]
    # The grip: a point offset and turned in each hand's own frame, the same all window long.
    offset = rng.normal(0.0, GRIP_M, (n, 1, 2, 3))
    p[:, :, 1:] += np.einsum("nfjab,nfjb->nfja", r[:, :, 1:], np.broadcast_to(offset, (n, frames, 2, 3)))
    r[:, :, 1:] = r[:, :, 1:] @ axis_angle_to_matrix(rng.normal(0.0, GRIP_RAD, (n, 1, 2, 3)))
    # The jitter: every frame its own.
    p += rng.normal(0.0, 1.0, p.shape) * JITTER_M[:, None]
    r = r @ axis_angle_to_matrix(rng.normal(0.0, 1.0, (n, frames, 3, 3)) * JITTER_RAD[:, None])
    rot[noisy], pos[noisy] = r, p
    return rot, pos
