"""Two-bone IK, the arms' (reach.py) and the legs' (feet.py): the turns that put a chain's end onto a target.

The middle joint bends until the root and the end are as far apart as the root and the target (law
of cosines, in the plane the chain already has, so its bending direction is kept; a straight chain
bends about its hinge), then the root swings the end onto the target (the smallest rotation); a
target out of reach gets the chain pointing at it, as far as it reaches.
"""
from __future__ import annotations

import numpy as np

from ..core.rotations import axis_angle_to_matrix, rotation_between


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def reachable(distance: np.ndarray, upper: float, lower: float, margin: float) -> np.ndarray:
    """How far from its root the chain can put its end when asked for `distance` (never quite straight)."""
    return np.clip(distance, abs(upper - lower) + margin, upper + lower - margin)


def two_bone(root: np.ndarray, middle: np.ndarray, end: np.ndarray, middle_rot: np.ndarray, hinge: np.ndarray,
             target: np.ndarray, upper: float, lower: float, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """Joint positions (F, 3) of the chain, the middle joint's world rotation (F, 3, 3), its hinge in its
    own frame (3,), targets (F, 3) and the bone lengths → the world turns (F, 3, 3) `bend` (of the lower
    bone, about the middle joint) and `swing` (of the whole chain, about the root): the root's new world
    rotation is swing · R_root, the middle's swing · bend · R_middle."""
    reach = reachable(np.linalg.norm(target - root, axis=-1), upper, lower, margin)
    to_root, to_end = unit(root - middle), unit(end - middle)
    now = np.arccos(np.clip(np.sum(to_root * to_end, axis=-1), -1.0, 1.0))
    wanted = np.arccos(np.clip((upper ** 2 + lower ** 2 - reach ** 2) / (2 * upper * lower), -1.0, 1.0))
    normal = np.cross(to_root, to_end)
    straight = np.linalg.norm(normal, axis=-1) < 1e-6
    normal = np.where(straight[:, None], middle_rot @ hinge, normal)
    bend = axis_angle_to_matrix(unit(normal) * (wanted - now)[:, None])
    bent_end = middle + np.einsum("fij,fj->fi", bend, end - middle)
    return bend, rotation_between(bent_end - root, target - root)
