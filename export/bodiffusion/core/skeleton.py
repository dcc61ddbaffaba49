"""The project's one 22-joint skeleton (SMPL joint layout, bone offsets derived from the data).

Rest pose = T-pose facing +Z, left side at +X, +Y up; all local rotations identity. The offsets
live in skeleton.json at the package's root (export/bodiffusion/skeleton.json, one folder up),
where the browser reads it too (web/lib/kinematics).
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

JOINT_NAMES = [
    "pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2",
    "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot", "neck", "left_collar",
    "right_collar", "head", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
    "left_wrist", "right_wrist",
]
PARENTS = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19]
NUM_JOINTS = 22
TRACKED = [15, 20, 21]  # head, left wrist, right wrist
HAND_JOINTS = [20, 21]
UPPER_BODY = [3, 6, 9, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21]
LOWER_BODY = [0, 1, 2, 4, 5, 7, 8, 10, 11]
FOOT_JOINTS = [7, 8, 10, 11]

SKELETON_JSON = Path(__file__).parents[1] / "skeleton.json"  # the package root: web/ imports it from there
SKELETON_FORMAT = 1
FLIP_X = np.array([-1.0, 1.0, 1.0])  # the reflection that swaps the body's left (+X) and right


def children(joint: int) -> list[int]:
    return [j for j, p in enumerate(PARENTS) if p == joint]


def mirror_joint(joint: int) -> int:
    """The same joint on the other side of the body (itself for the spine and head)."""
    name = JOINT_NAMES[joint]
    for a, b in (("left_", "right_"), ("right_", "left_")):
        if name.startswith(a):
            return JOINT_NAMES.index(b + name[len(a):])
    return joint


MIRROR_JOINTS = [mirror_joint(j) for j in range(NUM_JOINTS)]  # each joint's mirror joint


@dataclass(frozen=True)
class Skeleton:
    offsets: np.ndarray  # (22, 3) metres, offset of each joint from its parent in the T-pose (or (..., 22, 3):
    # a body per motion, for forward kinematics of motions posed on bodies of other proportions)

    @classmethod
    def load(cls, path: str | Path = SKELETON_JSON) -> "Skeleton":
        data = json.loads(Path(path).read_text())
        if data.get("format") != SKELETON_FORMAT:
            raise ValueError(f"{path}: skeleton format {data.get('format')!r}, expected {SKELETON_FORMAT}")
        names = [j["name"] for j in data["joints"]]
        if names != JOINT_NAMES or [j["parent"] for j in data["joints"]] != PARENTS:
            raise ValueError(f"{path}: joints differ from the 22-joint layout")
        return cls(np.array([j["offset"] for j in data["joints"]], dtype=np.float64))

    def to_json(self, provenance: dict) -> dict:
        return {
            "format": SKELETON_FORMAT,
            "description": "22-joint T-pose (facing +Z, left at +X, +Y up, metres); local rotations identity at rest",
            "tracked": TRACKED,
            "joints": [{"name": n, "parent": p, "offset": [round(float(v), 6) for v in o]}
                       for n, p, o in zip(JOINT_NAMES, PARENTS, self.offsets)],
            "provenance": provenance,
        }

    def is_symmetric(self) -> bool:
        """Whether every joint's offset is its mirror joint's, reflected in the x = 0 plane."""
        return bool(np.allclose(self.offsets * FLIP_X, self.offsets[MIRROR_JOINTS], atol=1e-6))

    def mirror(self, local_rot: np.ndarray, root_pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The motion (..., 22, 3, 3), (..., 3) reflected in the world's x = 0 plane, left and right
        swapped: each rotation conjugated by the reflection (so still a rotation) and taken from the
        mirror joint. On a symmetric skeleton its joints are the original's, reflected."""
        if not self.is_symmetric():
            raise ValueError("only a left-right symmetric skeleton can mirror a motion")
        reflect = np.diag(FLIP_X)
        return reflect @ local_rot[..., MIRROR_JOINTS, :, :] @ reflect, root_pos * FLIP_X

    def fingerprint(self) -> str:
        """Identifies the offsets, so that data made for another skeleton is not used with this one."""
        return hashlib.sha256(np.round(self.offsets, 6).tobytes()).hexdigest()[:16]

    def forward_kinematics(self, local_rot: np.ndarray, root_pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """local_rot (..., 22, 3, 3), root_pos (..., 3) → global rotations and positions (..., 22, 3[, 3])."""
        glob_r = [None] * NUM_JOINTS
        glob_p = [None] * NUM_JOINTS
        for j, p in enumerate(PARENTS):
            if p < 0:
                glob_r[j] = local_rot[..., j, :, :]
                glob_p[j] = root_pos
            else:
                glob_r[j] = glob_r[p] @ local_rot[..., j, :, :]
                glob_p[j] = glob_p[p] + np.einsum("...ij,...j->...i", glob_r[p], self.offsets[..., j, :])
        return np.stack(glob_r, axis=-3), np.stack(glob_p, axis=-2)

    def leg_length(self) -> float:
        """Hip to ankle along the bones, the scale that maps a source's root translation."""
        return float(np.linalg.norm(self.offsets[4]) + np.linalg.norm(self.offsets[7]))

    def head_to_pelvis(self, global_rot: np.ndarray) -> np.ndarray:
        """Vector from head to pelvis (..., 3) given the global rotations of the chain."""
        vec = 0.0
        j = 15
        while PARENTS[j] >= 0:
            vec = vec - np.einsum("...ij,j->...i", global_rot[..., PARENTS[j], :, :], self.offsets[j])
            j = PARENTS[j]
        return vec
