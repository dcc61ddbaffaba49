"""Bodies of other proportions: a motion posed on our skeleton with some parts longer or shorter, its
three tracked points taken from that body and scaled by head height as the page's calibration does.

All the data is retargeted to one skeleton, but every user has their own arms and legs. Posing a
motion (the same local rotations) on a varied body gives the tracking such a person would produce;
the calibration then scales it by the model's standing head height over theirs; what the model
should answer is the same motion on our skeleton walking the calibrated path. Both the measurement
(`bodiffusion proportions`) and the training's bone-length augmentation are made this way.
The root path is scaled with the legs (a longer-legged body stands higher and strides further), as
the retargeting scales a source's root translation by leg length.
"""
from __future__ import annotations

import numpy as np

from ..core.features import tracked_from_pose
from ..core.skeleton import TRACKED, Skeleton

# The bones each part scales (offsets of these joints from their parents).
PARTS = {
    "arms": (18, 19, 20, 21),  # upper arms and forearms
    "legs": (4, 5, 7, 8),  # thighs and shins
    "shoulders": (16, 17),  # collar to shoulder: the shoulders' width
    "torso": (3, 6, 9, 12, 13, 14, 15),  # pelvis to neck and head, and up to the collars
}
# Half-widths of the training augmentation's uniform draws, per part: adult proportions vary by about
# this much against a body of the same height (and the measurement's variants lie inside them).
AUGMENT_RANGE = {"arms": 0.08, "legs": 0.07, "shoulders": 0.15, "torso": 0.08}


def proportioned(skeleton: Skeleton, scales: dict[str, np.ndarray | float]) -> Skeleton:
    """A body per motion: our offsets with each part's bones multiplied by its scale ((...,) or a number)."""
    shape = np.broadcast_shapes(*(np.shape(v) for v in scales.values())) if scales else ()
    offsets = np.broadcast_to(skeleton.offsets, shape + skeleton.offsets.shape).copy()
    for part, factor in scales.items():
        if part not in PARTS:
            raise ValueError(f"unknown body part {part!r}; known: {', '.join(PARTS)}")
        offsets[..., list(PARTS[part]), :] *= np.asarray(factor, dtype=np.float64)[..., None, None]
    return Skeleton(offsets)


def standing_head_height(skeleton: Skeleton) -> np.ndarray:
    """Height of the head joint over the lowest joint in the rest pose (the calibration's measure), (...)."""
    rest = skeleton.forward_kinematics(np.broadcast_to(np.eye(3), skeleton.offsets.shape[:-1] + (3, 3)),
                                       np.zeros(skeleton.offsets.shape[:-2] + (3,)))[1]
    return rest[..., TRACKED[0], 1] - rest[..., :, 1].min(axis=-1)


def calibrated_tracking(skeleton: Skeleton, body: Skeleton, local_rot: np.ndarray, root_pos: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The motion (..., F, 22, 3, 3), (..., F, 3) on `body` (offsets (..., 22, 3) or (22, 3)) → the
    tracking it gives, calibrated to `skeleton`: rotations (..., F, 3, 3, 3), positions (..., F, 3, 3),
    and the root path (..., F, 3) that the same motion walks on `skeleton` after the calibration."""
    legs = lambda s: np.linalg.norm(s.offsets[..., 4, :], axis=-1) + np.linalg.norm(s.offsets[..., 7, :], axis=-1)  # noqa: E731
    stride = (legs(body) / legs(skeleton))[..., None, None]
    track_rot, track_pos = tracked_from_pose(_per_frame(body), local_rot, root_pos * stride)
    calibration = (standing_head_height(skeleton) / standing_head_height(body))[..., None, None]
    return track_rot, track_pos * calibration[..., None], root_pos * stride * calibration


def _per_frame(body: Skeleton) -> Skeleton:
    """A body per motion ((..., 22, 3)) made to broadcast over the motion's frames."""
    return body if body.offsets.ndim == 2 else Skeleton(body.offsets[..., None, :, :])


def random_scales(rng: np.random.Generator, size: int) -> dict[str, np.ndarray]:
    """Each part's scale for `size` bodies, uniform within AUGMENT_RANGE, parts independent."""
    return {part: 1 + rng.uniform(-r, r, size) for part, r in AUGMENT_RANGE.items()}
