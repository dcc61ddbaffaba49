"""Synthetic mocap files built from our own skeleton, whose retargeting result is known exactly.

The BVH uses cgspeed joint names, centimetres, "Zrotation Yrotation Xrotation" channels, and a
rest pose with the arms hanging down (as the 3ds Max conversions have it), so that reading,
unit detection and rest alignment are all exercised.
"""
from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np

from bodiffusion.core.rotations import axis_rotation, euler_to_matrix
from bodiffusion.core.skeleton import JOINT_NAMES, PARENTS, Skeleton

CGSPEED_NAMES = {
    "pelvis": "Hips", "left_hip": "LeftUpLeg", "right_hip": "RightUpLeg", "spine1": "LowerBack",
    "left_knee": "LeftLeg", "right_knee": "RightLeg", "spine2": "Spine", "left_ankle": "LeftFoot",
    "right_ankle": "RightFoot", "spine3": "Spine1", "left_foot": "LeftToeBase", "right_foot": "RightToeBase",
    "neck": "Neck", "left_collar": "LeftShoulder", "right_collar": "RightShoulder", "head": "Head",
    "left_shoulder": "LeftArm", "right_shoulder": "RightArm", "left_elbow": "LeftForeArm",
    "right_elbow": "RightForeArm", "left_wrist": "LeftHand", "right_wrist": "RightHand",
}
# Arms hang down in the file's rest pose: our T-pose arm bones turned by ∓90° about Z.
ARMS_DOWN = {16: -90.0, 18: -90.0, 20: -90.0, 17: 90.0, 19: 90.0, 21: 90.0}
CM = 100.0


def random_motion(frames: int, seed: int = 0, amplitude_deg: float = 35.0) -> tuple[np.ndarray, np.ndarray]:
    """Smooth random local rotations (F, 22, 3, 3) and a walking root path (F, 3), metres."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 1, frames)[:, None, None]
    phase, speed = rng.uniform(0, 2 * np.pi, (1, 22, 3)), rng.uniform(1, 3, (1, 22, 3))
    angles = amplitude_deg * np.sin(2 * np.pi * speed * t + phase)
    angles[:, 0] = [0.0, 40.0, 0.0] + angles[:, 0] * [0.2, 1.0, 0.2]
    local = euler_to_matrix(angles, "ZXY")
    root = np.stack([np.linspace(0, 1.5, frames), 0.95 + 0.02 * np.sin(np.linspace(0, 12, frames)),
                     np.linspace(0, 0.8, frames)], axis=-1)
    return local, root


def _source_globals(skeleton: Skeleton, local: np.ndarray) -> np.ndarray:
    """Global rotations of the file's joints that reproduce our pose with the arms-down rest."""
    glob, _ = skeleton.forward_kinematics(local, np.zeros(local.shape[:-3] + (3,)))
    out = glob.copy()
    for j, deg in ARMS_DOWN.items():
        out[:, j] = glob[:, j] @ axis_rotation("Z", np.deg2rad(-deg))
    return out


def _zyx_degrees(m: np.ndarray) -> np.ndarray:
    """Angles (z, y, x) with R = Rz · Ry · Rx."""
    y = np.arcsin(np.clip(-m[..., 2, 0], -1, 1))
    z = np.arctan2(m[..., 1, 0], m[..., 0, 0])
    x = np.arctan2(m[..., 2, 1], m[..., 2, 2])
    return np.rad2deg(np.stack([z, y, x], axis=-1))


def bvh_text(skeleton: Skeleton, local: np.ndarray, root: np.ndarray, fps: float = 120.0,
             yaw_deg: float = 0.0, shift: tuple[float, float] = (0.0, 0.0)) -> str:
    """A BVH of our pose sequence; yaw_deg/shift move the whole capture rigidly on the floor."""
    yaw = axis_rotation("Y", np.deg2rad(yaw_deg))
    glob = yaw @ _source_globals(skeleton, local)
    root = root @ yaw.T + np.array([shift[0], 0.0, shift[1]])
    offsets = skeleton.offsets.copy()
    for j, deg in ARMS_DOWN.items():
        if PARENTS[j] in ARMS_DOWN:
            offsets[j] = axis_rotation("Z", np.deg2rad(deg)) @ offsets[j]
    src_local = glob.copy()
    for j, p in enumerate(PARENTS):
        if p >= 0:
            src_local[:, j] = np.swapaxes(glob[:, p], -1, -2) @ glob[:, j]
    lines = ["HIERARCHY"]

    def write(j: int, depth: int) -> None:
        pad = "  " * depth
        name = CGSPEED_NAMES[JOINT_NAMES[j]]
        lines.append(f"{pad}{'ROOT' if j == 0 else 'JOINT'} {name}")
        lines.append(pad + "{")
        lines.append(f"{pad}  OFFSET {' '.join(f'{v * CM:.6f}' for v in (offsets[j] if j else np.zeros(3)))}")
        chans = "6 Xposition Yposition Zposition" if j == 0 else "3"
        lines.append(f"{pad}  CHANNELS {chans} Zrotation Yrotation Xrotation")
        kids = [c for c, p in enumerate(PARENTS) if p == j]
        for c in kids:
            write(c, depth + 1)
        if not kids:
            lines.extend([f"{pad}  End Site", pad + "  {", f"{pad}    OFFSET 0 5 0", pad + "  }"])
        lines.append(pad + "}")

    write(0, 0)
    dfs: list[int] = []  # channel order = the order joints appear in the HIERARCHY

    def visit(j: int) -> None:
        dfs.append(j)
        for c, p in enumerate(PARENTS):
            if p == j:
                visit(c)

    visit(0)
    angles = _zyx_degrees(src_local)
    frames = local.shape[0]
    lines += ["MOTION", f"Frames: {frames}", f"Frame Time: {1.0 / fps:.8f}"]
    for f in range(frames):
        vals = list(root[f] * CM)
        for j in dfs:
            vals += list(angles[f, j])
        lines.append(" ".join(f"{v:.6f}" for v in vals))
    return "\n".join(lines) + "\n"


def write_bvh(path: Path, text: str, compress: bool = True) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if compress:
        path.write_bytes(gzip.compress(text.encode()))
    else:
        path.write_text(text)
    return path
