"""Geometric losses on a predicted motion, as MDM adds them on x̂0: joint positions by forward
kinematics of the fixed skeleton, and their velocities — what MPJPE, Hand PE and MPJVE measure,
where an MSE on 6D rotations weighs every joint alike (a hip error moves the foot far more than a
wrist error moves anything).

Positions are taken relative to the head: the method hangs the pelvis under the tracked head, so
a body's error in the world is its error about the head. The foot contact loss (MDM's) is in the
world: a planted foot's speed is the tracked head's plus its own about the head.
"""
from __future__ import annotations

import torch

from ..core.features import HEAD_VELOCITY
from ..core.skeleton import FOOT_JOINTS, NUM_JOINTS, PARENTS, TRACKED, Skeleton

HEAD = TRACKED[0]


def sixd_to_matrix_torch(d6: torch.Tensor) -> torch.Tensor:
    """(..., 6) [first column, second column] → (..., 3, 3) by Gram–Schmidt (as core/rotations.py)."""
    a, b = d6[..., 0:3], d6[..., 3:6]
    x = torch.nn.functional.normalize(a, dim=-1, eps=1e-8)
    y = torch.nn.functional.normalize(b - (x * b).sum(-1, keepdim=True) * x, dim=-1, eps=1e-8)
    return torch.stack([x, y, torch.linalg.cross(x, y)], dim=-1)


class PoseLosses:
    """Per-sample losses of predicted raw 6D motions (B, W, 132) against the true ones: 'pos' the
    mean squared joint position error (m², per coordinate), 'vel' the same of their velocities
    ((m/s)², `fps` frames a second)."""

    def __init__(self, skeleton: Skeleton, fps: float):
        self.offsets = torch.as_tensor(skeleton.offsets, dtype=torch.float32)
        self.fps = fps

    def head_relative_positions(self, six: torch.Tensor) -> torch.Tensor:
        """(B, W, 132) → (B, W, 22, 3): every joint's position minus the head's."""
        rot = sixd_to_matrix_torch(six.reshape(*six.shape[:-1], NUM_JOINTS, 6))
        offsets = self.offsets.to(six.device)
        glob_r, glob_p = [rot[..., 0, :, :]], [torch.zeros_like(rot[..., 0, :, 0])]
        for j in range(1, NUM_JOINTS):
            p = PARENTS[j]
            glob_r.append(glob_r[p] @ rot[..., j, :, :])
            glob_p.append(glob_p[p] + glob_r[p] @ offsets[j])
        pos = torch.stack(glob_p, dim=-2)
        return pos - pos[..., HEAD:HEAD + 1, :]

    def __call__(self, predicted: torch.Tensor, target: torch.Tensor) -> dict[str, torch.Tensor]:
        p, q = self.head_relative_positions(predicted), self.head_relative_positions(target)
        dims = tuple(range(1, p.dim()))
        vel = (torch.diff(p, dim=1) - torch.diff(q, dim=1)) * self.fps
        return {"pos": ((p - q) ** 2).mean(dim=dims), "vel": (vel ** 2).mean(dim=dims)}

    def planted_foot_speed(self, predicted: torch.Tensor, cond: torch.Tensor, planted: torch.Tensor) -> torch.Tensor:
        """Per-sample mean over frames and FOOT_JOINTS of the predicted joint's squared world speed
        ((m/s)²) where the true one is planted (`planted` (B, W, 4), model/contact.py's labels), else 0:
        a foot the truth holds still that the prediction slides is what the foot stage cannot undo."""
        feet = self.head_relative_positions(predicted)[..., FOOT_JOINTS, :]
        speed = torch.diff(feet, dim=1) * self.fps + cond[:, 1:, None, HEAD_VELOCITY]
        return (planted[:, 1:] * (speed ** 2).sum(-1)).mean(dim=(1, 2))
