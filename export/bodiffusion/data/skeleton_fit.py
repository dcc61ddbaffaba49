"""Deriving the one fixed skeleton from the development data.

Sources place their spine and neck joints differently (cgspeed puts its LowerBack on the hips,
Bandai has one joint where we have two), so bone-by-bone medians would add up to a body of the
wrong height. Instead each joint's position relative to the pelvis, in the source's reference
pose (metres, body frame), is taken as the median over each kind's distinct skeletons, then the
median over kinds, so that every convention counts once however many files use it. Joints a
source places on top of their parent (a bone under 1 cm) say nothing about their own place and
are skipped. Joints whose placement varies most between conventions are placed along a segment
between two that do not: the neck along spine3→head, at the median fraction over the kinds
that place it; spine1 and spine2 at fixed fractions of
pelvis→spine3. The result is made left–right symmetric; legs hang straight down and arms lie along ±X with the median
lengths, so that the rest pose is a clean T-pose.
"""
from __future__ import annotations

import warnings

import numpy as np

from ..core.skeleton import FLIP_X, JOINT_NAMES, MIRROR_JOINTS, NUM_JOINTS, PARENTS, Skeleton, mirror_joint
from .kinds import detect_kind
from .retarget import reference_bones
from .source import SourceMotion

_MIN_BONE_M = 0.01
_SPINE_FRACTIONS = {"spine1": 0.35, "spine2": 0.75}  # of pelvis → spine3, as in SMPL's mean body
_BETWEEN = {"neck": ("spine3", "head")}
_STRAIGHT_DOWN = ("left_knee", "left_ankle")
_ALONG_ARM = ("left_elbow", "left_wrist")


def _positions(bones: np.ndarray) -> np.ndarray:
    """Joint positions relative to the pelvis; NaN for a joint sitting on its parent."""
    pos = np.zeros((NUM_JOINTS, 3))
    for j, p in enumerate(PARENTS):
        if p >= 0:
            pos[j] = pos[p] + bones[j]
    short = np.linalg.norm(bones, axis=-1) < _MIN_BONE_M
    short[0] = False
    pos[short] = np.nan  # after the loop: the joint's children still have their places
    return pos


def _nanmedian(x: np.ndarray) -> np.ndarray:
    with warnings.catch_warnings():  # a joint no source of a kind places has an all-NaN column
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmedian(x, axis=0)


def fit_skeleton(motions: list[SourceMotion]) -> tuple[Skeleton, dict]:
    per_kind: dict[str, dict[bytes, np.ndarray]] = {}
    for m in motions:
        kind = detect_kind(m)
        bones = reference_bones(m, kind)
        per_kind.setdefault(kind.name, {})[np.round(bones, 4).tobytes()] = bones
    kind_pos, kind_len = [], []
    for skeletons in per_kind.values():
        bones = np.stack(list(skeletons.values()))
        bones = np.concatenate([bones, bones[:, MIRROR_JOINTS] * FLIP_X])
        kind_pos.append(_nanmedian(np.stack([_positions(b) for b in bones])))
        kind_len.append(np.median(np.linalg.norm(bones, axis=-1), axis=0))
    kind_pos = np.stack(kind_pos)
    pos = _nanmedian(kind_pos)
    for name, (a, b) in _BETWEEN.items():
        j, ia, ib = (JOINT_NAMES.index(n) for n in (name, a, b))
        seg = kind_pos[:, ib] - kind_pos[:, ia]
        frac = np.sum((kind_pos[:, j] - kind_pos[:, ia]) * seg, axis=-1) / np.sum(seg * seg, axis=-1)
        pos[j] = pos[ia] + _nanmedian(frac[:, None])[0] * (pos[ib] - pos[ia])
    length = np.median(np.stack(kind_len), axis=0)
    for j in range(NUM_JOINTS):
        if mirror_joint(j) == j:
            pos[j, 0] = 0.0
    spine3 = JOINT_NAMES.index("spine3")
    for name, frac in _SPINE_FRACTIONS.items():
        pos[JOINT_NAMES.index(name)] = frac * pos[spine3]
    offsets = np.zeros((NUM_JOINTS, 3))
    for j, p in enumerate(PARENTS):
        if p >= 0:
            offsets[j] = pos[j] - pos[p]
    for name in _STRAIGHT_DOWN + _ALONG_ARM:
        for j in (JOINT_NAMES.index(name), mirror_joint(JOINT_NAMES.index(name))):
            side = 1.0 if JOINT_NAMES[j].startswith("left") else -1.0
            offsets[j] = [0.0, -length[j], 0.0] if name in _STRAIGHT_DOWN else [side * length[j], 0.0, 0.0]
    if not np.all(np.isfinite(offsets)):
        missing = [JOINT_NAMES[j] for j in range(NUM_JOINTS) if not np.all(np.isfinite(offsets[j]))]
        raise ValueError(f"no source skeleton places these joints: {', '.join(missing)}")
    provenance = {"distinct_skeletons": {k: len(v) for k, v in per_kind.items()},
                  "method": "median over kinds of per-kind median joint positions (reference pose, body frame), "
                            "symmetrised; neck at the median fraction of spine3→head; "
                            "spine1/spine2 at 0.35/0.75 of pelvis→spine3; legs down, arms along ±X"}
    return Skeleton(offsets), provenance
