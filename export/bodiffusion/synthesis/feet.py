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
  meanwhile the anchor creeps towards the pose's own ankle over `follow_s` (the model's foot is
  often right about where the foot is, wrong in that it slides there; its height alike, within the
  planted band) — in a stream's first `warmup_s` over `warmup_follow_s` instead, since the body models'
  window still holds the padding of its first frame there and their poses are a guess that moves onto
  the tracking (a stance held where that guess put it stayed wrong for seconds) — and is pulled along where the
  pose's own ankle is more than `leash_m` from it (the estimate held a foot the model has moved, or
  planted it in the wrong place); the foot's world rotation is held with it (creeping alike), so
  that the toe does not pivot about a planted ankle;
- easing: the leg's rotations go from the pose's own to those that put its ankle on the anchor by a
  weight that rises over `plant_s` and falls over `release_s` (through a smoothstep, so that the foot
  starts and stops moving gently), so that neither planting nor letting go jumps; eased so, in
  rotation space, the knee turns as smoothly as the weight (a target eased along the straight line from
  the pose's ankle to the anchor swung a near-straight knee: knees 4.6 × the feet-free body's jerk while
  letting go, 2026-12-25);
- the floor and the leg's reach: an ankle the eased leg puts under ANKLE_FLOOR is put on it, and an
  anchor more than OVERREACH beyond the leg's reach from the hip is pulled towards the hip rather than
  stretching the leg (the foot slides only as far as the body takes it);
- the leg: the knee bends in the plane of the predicted leg (the model's knee direction; its hinge's
  where that leg is nearly straight), the hip
  swings the ankle onto the target, and the foot takes its world rotation (the pose's own eased
  towards the planted one), pitched up about the ankle where its toe would be under TOE_FLOOR.
The pelvis and the upper body are left as they are. The TypeScript twin is web/lib/kinematics/feet.ts;
tests/fixtures/feet.json pins both.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from ..core.rotations import matrix_to_quat, quat_slerp, quat_to_matrix, rotation_between
from ..core.skeleton import PARENTS, Skeleton
from .two_bone import reachable, two_bone, unit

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
OVERREACH = 0.02  # metres beyond the straight leg at which an anchor is pulled along (a model's straight leg is on the limit)
# The knee's hinge's share of the plane a leg bends in (two_bone's `hinge_weight`; sin 15°): a standing
# model's legs are within 2–5° of straight in half the validation frames, bent there as often sideways or
# forwards as back, and the IK bent them further in that plane (2026-12-25: knees 8.4 cm off where the
# feet-free body's were 8.0, on 12 validation clips a source as shown; with the hinge's share 7.2).
KNEE_HINGE_WEIGHT = 0.26


@dataclass(frozen=True)
class FootSettings:
    """The defaults were chosen on the validation split (every clip, online, as shown, the shipped
    contact.onnx, BoDiffusion and the regression): of the settings tried, the least foot skating
    whose MPJPE rises less than 2 % over the feet-free body's, with no source's much more.
    docs/feet.md says what each was measured against, and what else was tried."""

    plant_above: float = 0.5  # contact probability that plants a free foot
    release_below: float = 0.15  # … under which a planted one lets go
    plant_s: float = 0.0  # seconds over which a foot comes to rest (its anchor is where it is: no jump)
    release_s: float = 0.2  # seconds over which a foot let go returns to the pose's own
    leash_m: float = 0.2  # a planted anchor is never further than this from the pose's own ankle (horizontally): pulled along
    follow_s: float = 10.0  # time constant (s) over which a planted anchor creeps towards the pose's own ankle; 0: held
    warmup_s: float = 40 / 30  # a stream's first 40 frames at 30 Hz, whose 41-frame windows hold padding …
    warmup_follow_s: float = 2.0  # … over which the anchor creeps instead (the guessed first poses move onto the tracking)

    def __post_init__(self):
        if not (0 <= self.release_below <= self.plant_above <= 1 and self.plant_s >= 0 and self.release_s >= 0
                and self.leash_m > 0 and self.follow_s >= 0 and self.warmup_s >= 0 and self.warmup_follow_s >= 0):
            raise ValueError(f"foot stage: need 0 ≤ release_below ≤ plant_above ≤ 1, non-negative times and a "
                             f"positive leash, got {self}")


def foot_settings_sweep(path: str | Path) -> dict[str, FootSettings]:
    """A sweep file, {name: {FootSettings field: value}} → each name's settings: the defaults with those
    fields changed (`evaluate --foot-sweep`)."""
    sweep = json.loads(Path(path).read_text())
    if not isinstance(sweep, dict) or not all(isinstance(v, dict) for v in sweep.values()):
        raise ValueError(f"{path}: a foot sweep is {{name: {{field: value}}}}")
    known = {f.name for f in fields(FootSettings)}
    out = {}
    for name, changes in sweep.items():
        if not re.fullmatch(r"[\w-]+", name):
            raise ValueError(f"{path}: sweep name {name!r} goes into a file name: letters, digits, _ and - only")
        if set(changes) - known:
            raise ValueError(f"{path}: {name}: no foot setting {sorted(set(changes) - known)} (known: {sorted(known)})")
        out[name] = replace(FootSettings(), **changes)
    return out


def _ramp(weight: float, goal: float, dt: float, seconds: float) -> float:
    if seconds <= 0:
        return goal
    step = dt / seconds
    return min(goal, weight + step) if goal > weight else max(goal, weight - step)


def _within(point: np.ndarray, centre: np.ndarray, radius: float, axes: list[int]) -> np.ndarray:
    """`point`, where it is within `radius` of `centre` over `axes`, else pulled towards it to that distance."""
    off = (point - centre)[axes]
    far = np.linalg.norm(off)
    if far <= radius:
        return point
    out = point.copy()
    out[axes] = centre[axes] + off * (radius / far)
    return out


def _bone_lengths(skeleton: Skeleton, knee: int, ankle: int) -> tuple[float, float]:
    return float(np.linalg.norm(skeleton.offsets[knee])), float(np.linalg.norm(skeleton.offsets[ankle]))


class FootLock:
    """Shown poses in, the same with the legs on their anchors and the floor, one frame at a time.
    `step` for a stream (the page's twin); `targets` alone is the state, so that a whole sequence's
    legs can be placed at once (`place_feet`)."""

    def __init__(self, skeleton: Skeleton, settings: FootSettings = FootSettings()):
        self.skeleton, self.settings = skeleton, settings
        self.planted = [False, False]
        self.age = 0.0  # seconds of the stream so far, this frame's included
        self.weight = [0.0, 0.0]
        self.anchor = [np.zeros(3), np.zeros(3)]
        self.anchor_turn = [np.array([0.0, 0.0, 0.0, 1.0]), np.array([0.0, 0.0, 0.0, 1.0])]  # each planted foot's world rotation
        self.shown: list[np.ndarray | None] = [None, None]  # each ankle where it was last drawn
        self.shown_turn: list[np.ndarray | None] = [None, None]  # … and turned

    def targets(self, pos: np.ndarray, glob: np.ndarray, contact: np.ndarray | None,
                dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint positions (22, 3) and world rotations (22, 3, 3) of a frame's pose, its contact
        probabilities (4,) of the left and right ankle and toe (None: no estimate, the floor only) and
        `dt` seconds since the last frame → where each ankle goes (2, 3), how it is turned (2, 3, 3) and
        how far (2,) the leg is eased from the pose's own towards them; the state moves on to this frame."""
        s = self.settings
        out, turns, weights = np.empty((2, 3)), np.empty((2, 3, 3)), np.empty(2)
        self.age += dt
        follow = s.warmup_follow_s if self.age < s.warmup_s else s.follow_s
        for leg, (hip, knee, ankle, _, _) in enumerate(LEGS):
            p = 0.0 if contact is None else max(float(contact[leg]), float(contact[leg + 2]))
            longest = sum(_bone_lengths(self.skeleton, knee, ankle)) + OVERREACH
            if not self.planted[leg] and p > s.plant_above and self.shown[leg] is not None:
                self.planted[leg] = True
                where = self.shown[leg]
                self.anchor[leg] = np.array([where[0], min(max(where[1], ANKLE_FLOOR), ANKLE_PLANTED), where[2]])
                self.anchor_turn[leg] = self.shown_turn[leg]
            elif self.planted[leg] and p < s.release_below:
                self.planted[leg] = False
            own_turn = matrix_to_quat(glob[ankle])
            if self.planted[leg]:
                if follow > 0:
                    creep = 1 - np.exp(-dt / follow)
                    # Its height too, within the planted band: a near-straight leg held at a height the pelvis
                    # has since left bends its knee by centimetres for each millimetre (standing, for minutes).
                    own = np.array([pos[ankle][0], min(max(pos[ankle][1], ANKLE_FLOOR), ANKLE_PLANTED), pos[ankle][2]])
                    self.anchor[leg] += creep * (own - self.anchor[leg])
                    self.anchor_turn[leg] = quat_slerp(self.anchor_turn[leg], own_turn, creep)
                # On its leash (horizontally), then within the leg's reach, never under the floor.
                self.anchor[leg] = _within(_within(self.anchor[leg], pos[ankle], s.leash_m, [0, 2]), pos[hip], longest, [0, 1, 2])
                self.anchor[leg][1] = max(self.anchor[leg][1], ANKLE_FLOOR)
            self.weight[leg] = _ramp(self.weight[leg], 1.0 if self.planted[leg] else 0.0, dt,
                                     s.plant_s if self.planted[leg] else s.release_s)
            w = self.weight[leg]
            weights[leg] = eased = w * w * (3 - 2 * w)  # smoothstep: no kick at either end
            # A planted foot keeps its turn as well as its place (else its toe pivots about the ankle).
            out[leg], turns[leg] = (self.anchor[leg], quat_to_matrix(self.anchor_turn[leg])) if eased > 0 else (pos[ankle], glob[ankle])
            # About where the eased leg puts it (on the ray from the hip, as far as it reaches; on the floor), and
            # how it turns it: the next anchor.
            drawn = pos[ankle] + eased * (self.anchor[leg] - pos[ankle])
            drawn[1] = max(drawn[1], ANKLE_FLOOR)
            to = drawn - pos[hip]
            self.shown[leg] = pos[hip] + unit(to) * reachable(np.linalg.norm(to), *_bone_lengths(self.skeleton, knee, ankle), REACH_MARGIN)
            self.shown_turn[leg] = quat_slerp(own_turn, self.anchor_turn[leg], eased)
        return out, turns, weights

    def step(self, local_rot: np.ndarray, root_pos: np.ndarray, contact: np.ndarray | None, dt: float) -> np.ndarray:
        """Local rotations (22, 3, 3) at root (3,), contact probabilities (4,) (or None), `dt` seconds
        since the last frame → the pose's local rotations with its legs placed."""
        local = np.array(local_rot, dtype=np.float64)[None]
        glob, pos = self.skeleton.forward_kinematics(local, np.asarray(root_pos, dtype=np.float64)[None])
        targets, turns, weights = self.targets(pos[0], glob[0], contact, dt)
        place_legs(self.skeleton, local, glob, pos, targets[None], turns[None], weights[None])
        return local[0]


def place_legs(skeleton: Skeleton, local: np.ndarray, glob: np.ndarray, pos: np.ndarray, targets: np.ndarray,
               turns: np.ndarray, weights: np.ndarray) -> None:
    """Frames' local rotations (F, 22, 3, 3), in place: each leg's rotations eased by `weights` (F, 2) from
    the pose's own to those that put its ankle onto its target (F, 2, 3) by two-bone IK (or as near as the
    leg reaches), turned to its world rotation (F, 2, 3, 3); an ankle that leaves under ANKLE_FLOOR put
    on it; then its toe lifted onto TOE_FLOOR where it would be under it; `glob`, `pos` the frames'
    forward kinematics before."""
    offsets = skeleton.offsets
    for leg, (hip, knee, ankle, toe, hinge) in enumerate(LEGS):
        w, h, parent = weights[:, leg], pos[:, hip], glob[:, PARENTS[hip]]
        upper, lower = _bone_lengths(skeleton, knee, ankle)
        placing = (w > 0)[:, None, None]
        bend, swing = two_bone(h, pos[:, knee], pos[:, ankle], glob[:, knee], hinge, targets[:, leg], upper, lower,
                               REACH_MARGIN, KNEE_HINGE_WEIGHT)
        hip_on, knee_on = swing @ glob[:, hip], swing @ bend @ glob[:, knee]
        hip_glob = np.where(placing, parent @ _slerped(local[:, hip], _t(parent) @ hip_on, w), glob[:, hip])
        knee_glob = np.where(placing, hip_glob @ _slerped(local[:, knee], _t(hip_on) @ knee_on, w), glob[:, knee])
        ankle_glob = np.where(placing, knee_glob @ _slerped(local[:, ankle], _t(knee_on) @ turns[:, leg], w), glob[:, ankle])
        knee_pos = h + hip_glob @ offsets[knee]
        ankle_pos = knee_pos + knee_glob @ offsets[ankle]
        # Never under the floor: a crouch, a landing, or a leg eased there from a pose whose ankle was.
        under = ankle_pos[:, 1] < ANKLE_FLOOR
        floor = ankle_pos * [1.0, 0.0, 1.0] + [0.0, ANKLE_FLOOR, 0.0]
        # (in the knee's plane as it is: the hinge's weight would turn that plane at once where an ankle reaches the floor)
        bend, swing = two_bone(h, knee_pos, ankle_pos, knee_glob, hinge, floor, upper, lower, REACH_MARGIN)
        hip_glob = np.where(under[:, None, None], swing @ hip_glob, hip_glob)
        knee_glob = np.where(under[:, None, None], swing @ bend @ knee_glob, knee_glob)
        reach = reachable(np.linalg.norm(floor - h, axis=-1), upper, lower, REACH_MARGIN)
        ankle_pos = np.where(under[:, None], h + unit(floor - h) * reach[:, None], ankle_pos)
        ankle_glob, lifted = _lifted(ankle_glob, ankle_pos, offsets[toe])
        m = (placing[:, 0, 0] | under)[:, None, None]
        changed = m | lifted[:, None, None]  # the rest keeps its rotations exactly
        local[:, hip] = np.where(m, _t(parent) @ hip_glob, local[:, hip])
        local[:, knee] = np.where(m, _t(hip_glob) @ knee_glob, local[:, knee])
        local[:, ankle] = np.where(changed, _t(knee_glob) @ ankle_glob, local[:, ankle])


def _slerped(own: np.ndarray, placed: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Rotations (F, 3, 3) `w` (F,) of the way from `own` to `placed` (spherically); each end exactly."""
    between = quat_to_matrix(quat_slerp(matrix_to_quat(own), matrix_to_quat(placed), w))
    return np.where((w >= 1)[:, None, None], placed, np.where((w <= 0)[:, None, None], own, between))


def _t(m: np.ndarray) -> np.ndarray:
    return np.swapaxes(m, -1, -2)


def _lifted(ankle_glob: np.ndarray, ankle_pos: np.ndarray, toe_offset: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ankles' world rotations (F, 3, 3), pitched up about the ankle (the smallest turn, keeping the
    foot's heading) where the toe would be under TOE_FLOOR, and which were (F,)."""
    foot = np.einsum("fij,j->fi", ankle_glob, toe_offset)
    under = ankle_pos[:, 1] + foot[:, 1] < TOE_FLOOR
    if not under.any():
        return ankle_glob, under
    drop = TOE_FLOOR - ankle_pos[:, 1]  # the toe's height under the ankle once lifted (negative: the ankle is above)
    flat = foot * np.array([1.0, 0.0, 1.0])
    down = np.linalg.norm(flat, axis=-1) < 1e-6  # pointing straight down: lift it towards the foot's +Z
    flat = np.where(down[:, None], ankle_glob[:, :, 2] * np.array([1.0, 0.0, 1.0]), flat)
    length = np.linalg.norm(toe_offset)
    lifted = unit(flat) * np.sqrt(np.maximum(length ** 2 - drop ** 2, 0.0))[:, None] + drop[:, None] * np.array([0.0, 1.0, 0.0])
    return np.where(under[:, None, None], rotation_between(foot, lifted) @ ankle_glob, ankle_glob), under


def place_feet(skeleton: Skeleton, local_rot: np.ndarray, root_pos: np.ndarray, contact: np.ndarray | None,
               fps: float, settings: FootSettings = FootSettings()) -> np.ndarray:
    """Consecutive frames (F, 22, 3, 3) at roots (F, 3), contact probabilities (F, 4) or None → the
    frames' local rotations through a fresh FootLock at `fps` (the same as stepping it frame by frame:
    the state needs only each frame's own pose, so the legs are placed all at once)."""
    local = np.array(local_rot, dtype=np.float64)
    if not len(local):
        return local
    glob, pos = skeleton.forward_kinematics(local, np.asarray(root_pos, dtype=np.float64))
    lock = FootLock(skeleton, settings)
    placed = [lock.targets(p, g, None if contact is None else contact[i], 1.0 / fps) for i, (p, g) in enumerate(zip(pos, glob))]
    place_legs(skeleton, local, glob, pos, *(np.stack(part) for part in zip(*placed)))
    return local
