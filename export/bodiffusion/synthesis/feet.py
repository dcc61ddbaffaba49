"""Feet that stay on the floor: a planted foot held where it was put down, and no foot under the floor,
by two-bone IK on the legs of a shown pose.

The models slide their planted feet (10 × the ground truth's speed) and sink them under the floor
when the head drops faster than their legs bend (a crouch). This stage runs last, after the 1€
filter and the arms' IK, one frame at a time and causally — what it does at a frame depends only on
that frame, its contact estimate and the frames before — so that the page runs it at its display
rate and evaluation at the model's 30 Hz. Per leg:
- planting: when the contact estimate of its ankle or toe (model/contact.py) rises above
  `plant_above`, the ankle's anchor is where the ankle was last shown, horizontally, and at a
  planted height (between ANKLE_FLOOR and ANKLE_PLANTED); below `release_below` it lets go;
- easing: the ankle's target is the pose's own ankle moved towards the anchor by a weight that
  rises over `plant_s` and falls over `release_s`, so that neither planting nor letting go jumps;
- the floor: the target is never lower than ANKLE_FLOOR, and an anchor more than OVERREACH beyond
  the leg's reach is let go rather than stretching the leg (the leg points at it meanwhile);
- the leg: the knee bends in the plane of the predicted leg (the model's knee direction), the hip
  swings the ankle onto the target, and the foot keeps its predicted world orientation, pitched up
  about the ankle where its toe would be under TOE_FLOOR.
The pelvis and the upper body are left as they are. The TypeScript twin is web/src/kinematics/feet.ts;
tests/fixtures/feet.json pins both.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.rotations import axis_angle_to_matrix, rotation_between
from ..core.skeleton import PARENTS, Skeleton

# (hip, knee, ankle, toe, the knee's hinge in its own frame for a straight leg: bending about it swings the shin back)
LEGS = ((1, 4, 7, 10, np.array([-1.0, 0.0, 0.0])), (2, 5, 8, 11, np.array([-1.0, 0.0, 0.0])))
# Joint heights (m) of a foot on the floor, from the training clips: the planted ankle's 1st
# percentile is 6 cm (median 8–11 cm by source), the toe's 3 cm. The toe's floor is where the
# skeleton's rest foot puts it with the ankle on its floor (4.5 cm under it), so that a flat foot
# is never pitched.
ANKLE_FLOOR = 0.06
ANKLE_PLANTED = 0.11
TOE_FLOOR = 0.015
REACH_MARGIN = 1e-3  # metres: a leg never quite straight, so that the knee's plane stays defined
OVERREACH = 0.02  # metres beyond the straight leg at which an anchor is let go (a model's straight leg is on the limit)


@dataclass(frozen=True)
class FootSettings:
    plant_above: float = 0.5  # contact probability that plants a free foot
    release_below: float = 0.5  # … under which a planted one lets go
    plant_s: float = 0.0  # seconds over which a foot comes to rest (its anchor is where it is: no jump)
    release_s: float = 0.2  # seconds over which a foot let go returns to the pose's own

    def __post_init__(self):
        if not (0 <= self.release_below <= self.plant_above <= 1 and self.plant_s >= 0 and self.release_s >= 0):
            raise ValueError(f"foot stage: need 0 ≤ release_below ≤ plant_above ≤ 1 and non-negative times, got {self}")


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.linalg.norm(v)), 1e-12)


def _ramp(weight: float, goal: float, dt: float, seconds: float) -> float:
    if seconds <= 0:
        return goal
    step = dt / seconds
    return min(goal, weight + step) if goal > weight else max(goal, weight - step)


class FootLock:
    """Shown poses in, the same with the legs on their anchors and the floor, one frame at a time."""

    def __init__(self, skeleton: Skeleton, settings: FootSettings = FootSettings()):
        self.skeleton, self.settings = skeleton, settings
        self.planted = [False, False]
        self.weight = [0.0, 0.0]
        self.anchor = [np.zeros(3), np.zeros(3)]
        self.shown: list[np.ndarray | None] = [None, None]  # each ankle where it was last drawn

    def step(self, local_rot: np.ndarray, root_pos: np.ndarray, contact: np.ndarray | None, dt: float) -> np.ndarray:
        """Local rotations (22, 3, 3) at root (3,), contact probabilities (4,) of the left and right
        ankle and toe (None: no estimate, the floor only), `dt` seconds since the last frame → the
        pose's local rotations with its legs placed."""
        local = np.array(local_rot, dtype=np.float64)
        glob, pos = self.skeleton.forward_kinematics(local, np.asarray(root_pos, dtype=np.float64))
        s = self.settings
        for leg, (hip, knee, ankle, toe, hinge) in enumerate(LEGS):
            p = 0.0 if contact is None else max(float(contact[leg]), float(contact[leg + 2]))
            upper, lower = np.linalg.norm(self.skeleton.offsets[knee]), np.linalg.norm(self.skeleton.offsets[ankle])
            longest = upper + lower + OVERREACH
            if not self.planted[leg] and p > s.plant_above and self.shown[leg] is not None:
                self.planted[leg] = True
                where = self.shown[leg]
                self.anchor[leg] = np.array([where[0], min(max(where[1], ANKLE_FLOOR), ANKLE_PLANTED), where[2]])
            elif self.planted[leg] and (p < s.release_below or np.linalg.norm(self.anchor[leg] - pos[hip]) > longest):
                self.planted[leg] = False
            self.weight[leg] = _ramp(self.weight[leg], 1.0 if self.planted[leg] else 0.0, dt,
                                     s.plant_s if self.planted[leg] else s.release_s)
            target = pos[ankle] + self.weight[leg] * (self.anchor[leg] - pos[ankle])
            target[1] = max(target[1], ANKLE_FLOOR)
            if np.any(target != pos[ankle]):  # (a free foot above the floor keeps its leg as it is)
                self._place_leg(local, glob, pos, hip, knee, ankle, hinge, target, upper, lower)
            placed_rot, placed = self.skeleton.forward_kinematics(local, np.asarray(root_pos, dtype=np.float64))
            _lift_toe(local, placed_rot, placed, knee, ankle, toe)
            self.shown[leg] = placed[ankle]
        return local

    def _place_leg(self, local, glob, pos, hip, knee, ankle, hinge, target, upper, lower) -> None:
        """Two-bone IK: the ankle onto `target` (or as near as the leg reaches), its world rotation kept."""
        h, k, a = pos[hip], pos[knee], pos[ankle]
        reach = min(max(np.linalg.norm(target - h), abs(upper - lower) + REACH_MARGIN), upper + lower - REACH_MARGIN)
        to_h, to_a = _unit(h - k), _unit(a - k)
        now = math.acos(min(1.0, max(-1.0, float(to_h @ to_a))))
        wanted = math.acos(min(1.0, max(-1.0, (upper ** 2 + lower ** 2 - reach ** 2) / (2 * upper * lower))))
        normal = np.cross(to_h, to_a)
        if np.linalg.norm(normal) < 1e-6:
            normal = glob[knee] @ hinge
        bend = axis_angle_to_matrix(_unit(normal) * (wanted - now))
        bent_ankle = k + bend @ (a - k)
        swing = rotation_between(bent_ankle - h, target - h)
        hip_glob, knee_glob = swing @ glob[hip], swing @ bend @ glob[knee]
        local[hip] = glob[PARENTS[hip]].T @ hip_glob
        local[knee] = hip_glob.T @ knee_glob
        local[ankle] = knee_glob.T @ glob[ankle]


def _lift_toe(local, glob, pos, knee, ankle, toe) -> None:
    """Pitches the foot up about the ankle (the smallest turn, keeping its heading) where its toe is under TOE_FLOOR."""
    foot = pos[toe] - pos[ankle]
    if pos[toe][1] >= TOE_FLOOR:
        return
    drop = TOE_FLOOR - pos[ankle][1]  # the toe's height under the ankle once lifted (negative: the ankle is above)
    length = float(np.linalg.norm(foot))
    flat = np.array([foot[0], 0.0, foot[2]])
    if np.linalg.norm(flat) < 1e-6:  # pointing straight down: lift it towards where the foot's +Z faces
        flat = glob[ankle] @ np.array([0.0, 0.0, 1.0])
        flat[1] = 0.0
    lifted = _unit(flat) * math.sqrt(max(length ** 2 - drop ** 2, 0.0)) + np.array([0.0, drop, 0.0])
    local[ankle] = glob[knee].T @ rotation_between(foot, lifted) @ glob[ankle]


def place_feet(skeleton: Skeleton, local_rot: np.ndarray, root_pos: np.ndarray, contact: np.ndarray | None,
               fps: float, settings: FootSettings = FootSettings()) -> np.ndarray:
    """Consecutive frames (F, 22, 3, 3) at roots (F, 3), contact probabilities (F, 4) or None → the
    frames' local rotations through a fresh FootLock at `fps`."""
    lock = FootLock(skeleton, settings)
    return np.stack([lock.step(r, p, None if contact is None else contact[i], 1.0 / fps)
                     for i, (r, p) in enumerate(zip(local_rot, root_pos))]) if len(local_rot) else np.asarray(local_rot)
