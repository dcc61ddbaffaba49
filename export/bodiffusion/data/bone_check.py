"""How faithfully a retargeted clip follows its source: the angle between each of our bones and
the same bone of the source skeleton, frame by frame."""
from __future__ import annotations

import numpy as np

from ..core.skeleton import PARENTS, Skeleton
from .retarget import Retargeted

_MIN_SOURCE_BONE_M = 0.01  # shorter source bones (a joint on its parent) have no direction


def bone_angles_deg(clip: Retargeted, skeleton: Skeleton, unswung: bool = False) -> np.ndarray:
    """(F, bones) angles in degrees; NaN where the source bone has no length."""
    if unswung:
        glob = clip.unswung_global
        pos = np.zeros(glob.shape[:2] + (3,))
        for j, p in enumerate(PARENTS):
            if p >= 0:
                pos[:, j] = pos[:, p] + glob[:, p] @ skeleton.offsets[j]
    else:
        _, pos = skeleton.forward_kinematics(clip.local_rot, clip.root_pos)
    bones = [j for j, p in enumerate(PARENTS) if p >= 0]
    ours = np.stack([pos[:, j] - pos[:, PARENTS[j]] for j in bones], axis=1)
    theirs = np.stack([clip.source_points[:, j] - clip.source_points[:, PARENTS[j]] for j in bones], axis=1)
    length = np.linalg.norm(theirs, axis=-1)
    cos = np.sum(ours * theirs, axis=-1) / (np.linalg.norm(ours, axis=-1) * np.maximum(length, 1e-12))
    angles = np.rad2deg(np.arccos(np.clip(cos, -1.0, 1.0)))
    angles[:, length.mean(axis=0) < _MIN_SOURCE_BONE_M] = np.nan
    return angles


def clip_mean_angle_deg(clip: Retargeted, skeleton: Skeleton, unswung: bool = False) -> float:
    return float(np.nanmean(bone_angles_deg(clip, skeleton, unswung)))
