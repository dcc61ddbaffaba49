"""Two-bone IK, the arms' (reach.py) and the legs' (feet.py): the turns that put a chain's end onto a target.

The middle joint bends until the root and the end are as far apart as the root and the target (law
of cosines, in the plane the chain already has, so its bending direction is kept; a straight chain
bends about its hinge, and with a `hinge_weight` a nearly straight one too), then the root swings the
end onto the target (the smallest rotation); a target out of reach gets the chain pointing at it, as
far as it reaches.
"""
from __future__ import annotations

import numpy as np

from ..core.rotations import rotation_between


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def reachable(distance: np.ndarray, upper: float, lower: float, margin: float) -> np.ndarray:
    """How far from its root the chain can put its end when asked for `distance` (never quite straight)."""
    return np.clip(distance, abs(upper - lower) + margin, upper + lower - margin)


def two_bone(root: np.ndarray, middle: np.ndarray, end: np.ndarray, middle_rot: np.ndarray, hinge: np.ndarray,
             target: np.ndarray, upper: float, lower: float, margin: float,
             hinge_weight: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Joint positions (F, 3) of the chain, the middle joint's world rotation (F, 3, 3), its hinge in its
    own frame (3,), targets (F, 3) and the bone lengths → the world turns (F, 3, 3) `bend` (of the lower
    bone, about the middle joint) and `swing` (of the whole chain, about the root): the root's new world
    rotation is swing · R_root, the middle's swing · bend · R_middle. `hinge_weight`: the hinge's share
    of the bending plane's normal, beside the chain's own (whose length is the sine of its bend), so that
    a chain within a few degrees of straight bends about its hinge rather than in whatever plane its
    slight bend happens to have."""
    reach = reachable(np.linalg.norm(target - root, axis=-1), upper, lower, margin)
    to_root, to_end = unit(root - middle), unit(end - middle)
    wanted = np.arccos(np.clip((upper ** 2 + lower ** 2 - reach ** 2) / (2 * upper * lower), -1.0, 1.0))
    axis = middle_rot @ hinge
    normal = np.cross(to_root, to_end) + hinge_weight * axis
    normal = unit(np.where(np.linalg.norm(normal, axis=-1, keepdims=True) < 1e-6, axis, normal))
    # The lower bone's new direction: `wanted` from the upper one, in the plane through it normal to `normal`.
    side = unit(np.cross(normal, to_root))
    bend = rotation_between(to_end, np.cos(wanted)[:, None] * to_root + np.sin(wanted)[:, None] * side)
    bent_end = middle + np.einsum("fij,fj->fi", bend, end - middle)
    return bend, rotation_between(bent_end - root, target - root)
