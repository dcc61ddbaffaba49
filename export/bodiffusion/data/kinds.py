"""One declarative table: which source joint stands for each of our 22 joints, per skeleton kind.

A value is a source joint name, or ("lerp", a, b, t): a point a fraction t along the bone a→b
that turns with joint a (for sources with fewer spine joints than ours). Left-side names are
given; right-side ones follow from `mirror`. `reference` (optional) gives, per source joint, the
world directions of its local X and Y axes when the body stands in our T-pose, for kinds whose
zero pose is not a body pose (Bandai: every bone lies along its local ±X).

Where a source bends its lower back or neck at a joint placed on its parent (cgspeed LowerBack
and Neck, ASF lowerback and lowerneck), that joint stands for our spine1 or neck: the bend stays
a bend of that joint rather than tilting the pelvis or spine3. Our pelvis joint sits about 9 cm
above the hip joints, as in most sources; where a file's root is on the hip line (Bandai,
ReActIdle) or below it (DAZ), the pelvis is the point that far up the first spine bone.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ..core.skeleton import JOINT_NAMES, mirror_joint
from .source import MocapFormatError, SourceMotion

Spec = str | tuple[str, str, str, float]


@dataclass(frozen=True)
class SkeletonKind:
    name: str
    left: dict[str, Spec]  # our joint name (centre or left side) → source spec
    mirror: tuple[str, str]  # how a left source name becomes the right one: (old, new) substring
    reference: dict[str, tuple[str, str]] = field(default_factory=dict)

    def mapping(self) -> dict[int, Spec]:
        """Our joint index → source spec, for all 22 joints."""
        out: dict[int, Spec] = {}
        for our_name, spec in self.left.items():
            j = JOINT_NAMES.index(our_name)
            out[j] = spec
            m = mirror_joint(j)
            if m != j:
                out[m] = _mirror_spec(spec, *self.mirror)
        return out

    def required_names(self) -> set[str]:
        names = set()
        for spec in self.mapping().values():
            names.update([spec] if isinstance(spec, str) else spec[1:3])
        return names


def _mirror_spec(spec: Spec, old: str, new: str) -> Spec:
    if isinstance(spec, str):
        return _mirror_name(spec, old, new)
    return (spec[0], _mirror_name(spec[1], old, new), _mirror_name(spec[2], old, new), spec[3])


def _mirror_name(name: str, old: str, new: str) -> str:
    if old.startswith("^"):  # prefix form, e.g. "^l" → "r"
        return new + name[len(old) - 1:] if name.startswith(old[1:]) else name
    return name.replace(old, new)


_ASF_NAMES = {
    "left_hip": "lfemur", "left_knee": "ltibia", "left_ankle": "lfoot", "left_foot": "ltoes",
    "spine1": "lowerback", "spine2": "upperback", "spine3": "thorax", "neck": "lowerneck", "head": "head", "left_collar": "lclavicle", "left_shoulder": "lhumerus",
    "left_elbow": "lradius", "left_wrist": "lwrist",
}

_X, _Y, _Z = "+X", "+Y", "+Z"

KINDS = [
    SkeletonKind("bandai-22", {
        "pelvis": ("lerp", "Hips", "Spine", 0.6), "left_hip": "UpperLeg_L", "left_knee": "LowerLeg_L", "left_ankle": "Foot_L",
        "left_foot": "Toes_L", "spine1": "Spine", "spine2": ("lerp", "Spine", "Chest", 0.5),
        "spine3": "Chest", "neck": "Neck", "head": "Head", "left_collar": "Shoulder_L",
        "left_shoulder": "UpperArm_L", "left_elbow": "LowerArm_L", "left_wrist": "Hand_L",
    }, ("_L", "_R"), reference={
        # Read off standing frames: the spine's X points up and its Y forward; the left leg's X
        # down and Y to the left; right-side bones point along local −X.
        "joint_Root": (_X, _Y), "Hips": (_Y, "-X"),
        **{n: (_Y, _Z) for n in ("Spine", "Chest", "Neck", "Head")},
        **{n: (_X, _Y) for n in ("Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L")},
        **{n: (_X, "-Y") for n in ("Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R")},
        "UpperLeg_L": ("-Y", _X), "LowerLeg_L": ("-Y", _X), "Foot_L": (_Z, _X), "Toes_L": (_Z, _X),
        "UpperLeg_R": (_Y, _X), "LowerLeg_R": (_Y, _X), "Foot_R": ("-Z", _X), "Toes_R": ("-Z", _X),
    }),
    SkeletonKind("cmu-cgspeed", {
        "pelvis": "Hips", "left_hip": "LeftUpLeg", "left_knee": "LeftLeg", "left_ankle": "LeftFoot",
        "left_foot": "LeftToeBase", "spine1": "LowerBack", "spine2": "Spine", "spine3": "Spine1",
        "neck": "Neck", "head": "Head", "left_collar": "LeftShoulder",
        "left_shoulder": "LeftArm", "left_elbow": "LeftForeArm", "left_wrist": "LeftHand",
    }, ("Left", "Right")),
    SkeletonKind("cmu-3dsmax", {
        "pelvis": "Hips", "left_hip": "LeftHip", "left_knee": "LeftKnee", "left_ankle": "LeftAnkle",
        "left_foot": "LeftToe", "spine1": "lowerback", "spine2": "Chest", "spine3": "Chest2",
        "neck": "lowerneck", "head": "Head", "left_collar": "LeftCollar",
        "left_shoulder": "LeftShoulder", "left_elbow": "LeftElbow", "left_wrist": "LeftWrist",
    }, ("Left", "Right")),
    SkeletonKind("cmu-daz", {
        "pelvis": ("lerp", "hip", "abdomen", 0.55), "left_hip": "lThigh", "left_knee": "lShin", "left_ankle": "lFoot",
        "left_foot": "lFoot_end", "spine1": "abdomen", "spine2": ("lerp", "abdomen", "chest", 0.5),
        "spine3": "chest", "neck": "neck", "head": "head", "left_collar": "lCollar",
        "left_shoulder": "lShldr", "left_elbow": "lForeArm", "left_wrist": "lHand",
    }, ("^l", "r")),
    SkeletonKind("cmu-asf-names", {"pelvis": "hip", **_ASF_NAMES}, ("^l", "r")),
    SkeletonKind("asf-amc", {"pelvis": "root", **_ASF_NAMES}, ("^l", "r")),
    SkeletonKind("reactidle-19", {
        "pelvis": ("lerp", "pelvis", "spine.001", 0.35), "left_hip": "thigh.L", "left_knee": "shin.L", "left_ankle": "foot.L",
        "left_foot": "foot.L_end",
        "spine1": ("lerp", "spine", "spine.001", 0.65), "spine2": ("lerp", "spine", "spine.001", 0.85),
        "spine3": "spine.001", "neck": "neck",
        "head": "face", "left_collar": "shoulder.L", "left_shoulder": "upper_arm.L",
        "left_elbow": "forearm.L", "left_wrist": "forearm.L_end",
    }, (".L", ".R")),
]


def detect_kind(motion: SourceMotion) -> SkeletonKind:
    """The kind whose joint names the file has; otherwise an error naming what is missing."""
    present = set(motion.names)
    scored = sorted(KINDS, key=lambda k: len(k.required_names() - present))
    best = scored[0]
    missing = sorted(best.required_names() - present)
    if missing:
        raise MocapFormatError(motion.path, f"unknown skeleton: closest kind is {best.name!r}, which needs "
                               f"joints the file lacks: {', '.join(missing)}")
    return best
