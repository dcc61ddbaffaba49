"""The tracked joints where they are tracked: the head's rotation and each wrist's rotation and
position, by two-bone IK on the arms of a synthesised pose.

The models see the tracking but only approximate it: their wrists land centimetres off the
controllers (Hand PE 6–12 cm), which a user sees at once. This puts them back. Per arm, the elbow
bends until shoulder and wrist are as far apart as shoulder and target (law of cosines, in the
plane of the predicted arm, so the model's elbow direction is kept), then the shoulder swings the
wrist onto the target (the smallest rotation); a target out of reach gets the arm pointing at it.
The wrist and the head then take their tracked world rotations. Nothing else moves: the pelvis
hangs under the head from the spine, which this leaves alone. The TypeScript twin is
web/lib/kinematics/reach.ts.
"""
from __future__ import annotations

import numpy as np

from ..core.skeleton import PARENTS, Skeleton
from .two_bone import two_bone

HEAD = 15
# (shoulder, elbow, wrist, index of the wrist in the tracking, the elbow's hinge in its own frame
# for an arm held straight: bending about it swings the forearm forward from the T-pose)
ARMS = ((16, 18, 20, 1, np.array([0.0, 1.0, 0.0])), (17, 19, 21, 2, np.array([0.0, -1.0, 0.0])))
REACH_MARGIN = 1e-4  # metres: never quite straight, so that the elbow's plane stays defined


def _t(m: np.ndarray) -> np.ndarray:
    return np.swapaxes(m, -1, -2)


def reach_tracking(skeleton: Skeleton, local_rot: np.ndarray, root_pos: np.ndarray,
                   track_rot: np.ndarray, track_pos: np.ndarray) -> np.ndarray:
    """Local rotations (F, 22, 3, 3) of poses at root positions (F, 3) → the same with the head and
    wrists at the tracking (F, 3, 3, 3) rotations and (F, 3, 3) positions (head, left, right)."""
    local = np.array(local_rot, dtype=np.float64)
    glob, pos = skeleton.forward_kinematics(local, root_pos)
    local[:, HEAD] = _t(glob[:, PARENTS[HEAD]]) @ track_rot[:, 0]
    for shoulder, elbow, wrist, k, hinge in ARMS:
        upper, fore = np.linalg.norm(skeleton.offsets[elbow]), np.linalg.norm(skeleton.offsets[wrist])
        bend, swing = two_bone(pos[:, shoulder], pos[:, elbow], pos[:, wrist], glob[:, elbow], hinge,
                               track_pos[:, k], upper, fore, REACH_MARGIN)
        shoulder_glob = swing @ glob[:, shoulder]
        elbow_glob = swing @ bend @ glob[:, elbow]
        local[:, shoulder] = _t(glob[:, PARENTS[shoulder]]) @ shoulder_glob
        local[:, elbow] = _t(glob[:, shoulder]) @ bend @ glob[:, elbow]
        local[:, wrist] = _t(elbow_glob) @ track_rot[:, k]
    return local
