"""The 54-D 3-point condition, the canonical window frame and the model's targets.

Per frame and tracked joint (head, left wrist, right wrist), grouped per joint as the paper
writes it: [position (3), rotation 6D (6), linear velocity m/s (3), angular velocity 6D of
R[t-1]ᵀR[t] (6)], all in the window's canonical frame: translated so the head at the window's
last frame is at x = z = 0 and turned about +Y so that the head's heading there faces +Z.
A window of W frames is computed from W + 1 tracking frames: the first only gives velocities.
The canonical frame is mirror-equivariant: the conditions and targets of a motion's mirror image
(Skeleton.mirror) are the original's mirrored in the canonical frame (`mirror_condition`, `mirror_motion`).
The TypeScript twin is web/lib/kinematics/features.ts.
"""
from __future__ import annotations

import numpy as np

from .rotations import matrix_to_6d, sixd_to_matrix, yaw_rotation
from .skeleton import FLIP_X, MIRROR_JOINTS, NUM_JOINTS, TRACKED, Skeleton

FEATURES_PER_JOINT = 18
CONDITION_DIM = FEATURES_PER_JOINT * len(TRACKED)
HEAD_VELOCITY = slice(9, 12)  # the head's linear velocity in the condition (the head's features come first)
# Reflected in the x = 0 plane, a vector's x changes sign and a rotation is conjugated (FLIP_X R FLIP_X),
# which changes the sign of these of its 6D entries; the tracked joints swap hands.
FLIP_6D = matrix_to_6d(np.outer(FLIP_X, FLIP_X))
_FLIP_FEATURES = np.concatenate([FLIP_X, FLIP_6D, FLIP_X, FLIP_6D])  # position, rotation, velocity, angular velocity
_MIRROR_TRACKED = [TRACKED.index(MIRROR_JOINTS[j]) for j in TRACKED]


def heading(head_rot: np.ndarray) -> np.ndarray:
    """Yaw angle (radians about +Y, 0 = facing +Z) of the head, (..., 3, 3) → (...).

    Forward is the head's +Z; tilting it up or down leans on its +Y, so the heading stays
    defined (and continuous) when the user looks straight at the floor or the ceiling.
    """
    z, y = head_rot[..., :, 2], head_rot[..., :, 1]
    forward = z - z[..., 1:2] * y
    return np.arctan2(forward[..., 0], forward[..., 2])


def canonical_frame(head_rot: np.ndarray, head_pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation (..., 3, 3) and translation (..., 3): canonical = R · (world − t)."""
    rot = yaw_rotation(-heading(head_rot))
    trans = head_pos * np.array([1.0, 0.0, 1.0])
    return rot, trans


def condition(track_rot: np.ndarray, track_pos: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tracking of W + 1 frames → (…, W, 54) condition, and the canonical frame (R, t).

    track_rot (..., W+1, 3, 3, 3), track_pos (..., W+1, 3, 3): world rotations and positions of
    head, left wrist, right wrist.
    """
    rot_c, trans_c = canonical_frame(track_rot[..., -1, 0, :, :], track_pos[..., -1, 0, :])
    r = rot_c[..., None, None, :, :]
    pos = np.einsum("...ij,...tkj->...tki", rot_c, track_pos - trans_c[..., None, None, :])
    rot = r @ track_rot
    vel = (pos[..., 1:, :, :] - pos[..., :-1, :, :]) * fps
    ang = np.swapaxes(rot[..., :-1, :, :, :], -1, -2) @ rot[..., 1:, :, :, :]
    feats = np.concatenate([pos[..., 1:, :, :], matrix_to_6d(rot[..., 1:, :, :, :]), vel, matrix_to_6d(ang)], axis=-1)
    return feats.reshape(feats.shape[:-2] + (CONDITION_DIM,)), rot_c, trans_c


def mirror_condition(cond: np.ndarray) -> np.ndarray:
    """Conditions (..., 54) → those of the tracking's mirror image (left and right swapped)."""
    per_joint = cond.reshape(cond.shape[:-1] + (len(TRACKED), FEATURES_PER_JOINT))[..., _MIRROR_TRACKED, :]
    return (per_joint * _FLIP_FEATURES).reshape(cond.shape).astype(cond.dtype)


def mirror_motion(motion: np.ndarray) -> np.ndarray:
    """Motions (..., 132): 6D local rotations, the root's canonical → their mirror image's."""
    per_joint = motion.reshape(motion.shape[:-1] + (NUM_JOINTS, 6))[..., MIRROR_JOINTS, :]
    return (per_joint * FLIP_6D).reshape(motion.shape).astype(motion.dtype)


def tracked_from_pose(skeleton: Skeleton, local_rot: np.ndarray, root_pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World rotations (..., 3, 3, 3) and positions (..., 3, 3) of the tracked joints."""
    glob_r, glob_p = skeleton.forward_kinematics(local_rot, root_pos)
    return glob_r[..., TRACKED, :, :], glob_p[..., TRACKED, :]


def window_sample(skeleton: Skeleton, local_rot: np.ndarray, root_pos: np.ndarray, fps: float,
                  tracking: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A training pair from W + 1 frames of pose: condition (…, W, 54), target (…, W, 22, 6).

    The target is the 6D local rotation of every joint, the root's taken in the canonical frame.
    `tracking` (rotations, positions): the condition's own, where it is not this pose's on `skeleton`
    (the pose on a body of other proportions, calibrated: data/proportions.py).
    """
    track_rot, track_pos = tracking if tracking is not None else tracked_from_pose(skeleton, local_rot, root_pos)
    cond, rot_c, _ = condition(track_rot, track_pos, fps)
    local = local_rot[..., 1:, :, :, :].copy()
    local[..., 0, :, :] = rot_c[..., None, :, :] @ local[..., 0, :, :]
    return cond, matrix_to_6d(local)


def pose_from_prediction(skeleton: Skeleton, target_6d: np.ndarray, head_pos: np.ndarray, rot_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A predicted window back in the world: local rotations (…, W, 22, 3, 3) and root (…, W, 3).

    The root rotation is mapped out of the canonical frame; the pelvis position hangs under the
    tracked head position (world) through the predicted chain, as the method prescribes.
    """
    local = sixd_to_matrix(target_6d)
    local[..., 0, :, :] = np.swapaxes(rot_c, -1, -2)[..., None, :, :] @ local[..., 0, :, :]
    glob_r, _ = skeleton.forward_kinematics(local, np.zeros(local.shape[:-3] + (3,)))
    root = head_pos + skeleton.head_to_pelvis(glob_r)
    return local, root
