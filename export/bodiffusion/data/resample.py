"""Resampling a pose sequence to another frame rate: slerp for rotations, lerp for the root."""
from __future__ import annotations

import numpy as np

from ..core.rotations import matrix_to_quat, quat_slerp, quat_to_matrix


def resample(local_rot: np.ndarray, root_pos: np.ndarray, fps_in: float, fps_out: float) -> tuple[np.ndarray, np.ndarray]:
    """(F, J, 3, 3), (F, 3) at fps_in → the same span sampled at fps_out, from the first frame."""
    frames = local_rot.shape[0]
    if frames < 2 or abs(fps_in - fps_out) < 1e-6:
        return local_rot.copy(), root_pos.copy()
    duration = (frames - 1) / fps_in
    t = np.arange(int(np.floor(duration * fps_out + 1e-9)) + 1) / fps_out * fps_in
    i0 = np.minimum(np.floor(t).astype(int), frames - 2)
    frac = t - i0
    q = matrix_to_quat(local_rot)
    rot = quat_to_matrix(quat_slerp(q[i0], q[i0 + 1], frac[:, None]))
    root = root_pos[i0] * (1 - frac[:, None]) + root_pos[i0 + 1] * frac[:, None]
    return rot, root
