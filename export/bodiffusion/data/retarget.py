"""Retargeting any source skeleton onto our 22 joints with rest-relative world rotations.

For our joint j standing for source joint s: G_ours(j, t) = G_src(s, t) · G_rest(j)⁻¹, where
G_rest(j) is s's global rotation when the source body stands in our T-pose (its reference pose
swung so that its bones point along our T-pose bones). A per-frame swing then removes what
source joints between two mapped joints (e.g. cgspeed's LowerBack) add to a bone's direction.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.rotations import fit_rotation, geodesic_angle, rotation_between, yaw_rotation
from ..core.skeleton import FOOT_JOINTS, NUM_JOINTS, PARENTS, Skeleton, children
from .kinds import SkeletonKind, Spec, detect_kind
from .source import MocapFormatError, SourceMotion

# Lengths a unit can have, in metres: metre, centimetre, millimetre, inch, CMU's 1/0.45 inch.
_UNITS_M = (1.0, 0.01, 0.001, 0.0254, 0.0254 / 0.45)
# Head joint above the lowest foot joint for a typical adult in a T-pose.
_TYPICAL_HEAD_HEIGHT_M = 1.5
# Height above the floor of the lowest foot joint when a foot is planted (joint is inside the foot).
FOOT_JOINT_CLEARANCE_M = 0.03
_TPOSE_FRAME_DEG = 10.0
JUMP_DEG_AT_30HZ = 45.0  # a local rotation turning this far in 1/30 s is a fit's jump (or a glitch), not motion


@dataclass
class Retargeted:
    """A clip on our skeleton at the source's frame rate, plus what is needed to check it."""

    kind: str
    fps: float
    local_rot: np.ndarray  # (F, 22, 3, 3)
    root_pos: np.ndarray  # (F, 3) metres, floor at y = 0
    source_points: np.ndarray  # (F, 22, 3) the source joints standing for ours, metres
    unswung_global: np.ndarray  # (F, 22, 3, 3) before the per-frame swing (rest-relative only)
    unit_m: float  # metres per file unit
    dropped_tpose_frames: int


def _axis(text: str) -> np.ndarray:
    sign = -1.0 if text[0] == "-" else 1.0
    return sign * np.eye(3)["XYZ".index(text[-1])]


def reference_local_rotations(motion: SourceMotion, kind: SkeletonKind) -> np.ndarray:
    """(J, 3, 3) local rotations of the kind's reference pose (identity: the file's zero pose)."""
    joints = len(motion.names)
    glob = np.broadcast_to(np.eye(3), (joints, 3, 3)).copy()
    for j, name in enumerate(motion.names):
        if name in kind.reference:
            x, y = (_axis(a) for a in kind.reference[name])
            glob[j] = np.stack([x, y, np.cross(x, y)], axis=-1)
        elif motion.parents[j] >= 0:
            glob[j] = glob[motion.parents[j]]
    local = glob.copy()
    for j, p in enumerate(motion.parents):
        if p >= 0:
            local[j] = glob[p].T @ glob[j]
    return local


def _spec_points(spec: Spec, names: list[str], glob_r: np.ndarray, glob_p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(spec, str):
        j = names.index(spec)
        return glob_p[:, j], glob_r[:, j]
    _, a, b, t = spec
    ia, ib = names.index(a), names.index(b)
    return (1 - t) * glob_p[:, ia] + t * glob_p[:, ib], glob_r[:, ia]


def mapped_points(motion: SourceMotion, kind: SkeletonKind, rotations: np.ndarray | None = None,
                  translations: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Source positions (F, 22, 3) and global rotations (F, 22, 3, 3) standing for our joints."""
    glob_r, glob_p = motion.forward_kinematics(rotations, translations)
    mapping = kind.mapping()
    pts, rots = zip(*(_spec_points(mapping[j], motion.names, glob_r, glob_p) for j in range(NUM_JOINTS)))
    return np.stack(pts, axis=1), np.stack(rots, axis=1)


def reference_pose(motion: SourceMotion, kind: SkeletonKind) -> tuple[np.ndarray, np.ndarray]:
    """Mapped positions (22, 3) and rotations (22, 3, 3) of the source in its reference pose."""
    local = reference_local_rotations(motion, kind)[None]
    pts, rots = mapped_points(motion, kind, local, motion.offsets[None])
    return pts[0], rots[0]


def body_yaw(points: np.ndarray) -> np.ndarray:
    """Yaw rotation(s) taking +Z to where the body faces (from hips and shoulders), (..., 3, 3)."""
    left = points[..., 1, :] - points[..., 2, :] + points[..., 16, :] - points[..., 17, :]
    forward = np.cross(left, np.array([0.0, 1.0, 0.0]))
    return yaw_rotation(np.arctan2(forward[..., 0], forward[..., 2]))


def unit_scale(ref_points: np.ndarray) -> float:
    """Metres per file unit: the common unit that makes the body a plausible human height."""
    height = ref_points[15, 1] - min(ref_points[j, 1] for j in FOOT_JOINTS)
    if height <= 0:
        raise ValueError("reference pose has the head below the feet")
    return min(_UNITS_M, key=lambda u: abs(np.log(height * u / _TYPICAL_HEAD_HEIGHT_M)))


def reference_bones(motion: SourceMotion, kind: SkeletonKind) -> np.ndarray:
    """(22, 3) source bone vectors parent→joint in metres, in the body frame (facing +Z)."""
    pts, _ = reference_pose(motion, kind)
    yaw = body_yaw(pts)
    vec = np.zeros((NUM_JOINTS, 3))
    for j, p in enumerate(PARENTS):
        if p >= 0:
            vec[j] = yaw.T @ (pts[j] - pts[p])
    return vec * unit_scale(pts)


def _fit_children(src_dirs: list[np.ndarray], dst_dirs: list[np.ndarray]) -> np.ndarray:
    """Rotation(s) taking src_dirs onto dst_dirs: swing for one valid pair, Kabsch for more.

    Vectors have shape (..., 3); pairs with a zero-length source vector are ignored.
    """
    batch = np.broadcast_shapes(*(s.shape for s in src_dirs + dst_dirs))[:-1]
    out = np.broadcast_to(np.eye(3), batch + (3, 3)).copy()
    valid = [k for k, d in enumerate(dst_dirs) if np.all(np.linalg.norm(d, axis=-1) > 1e-6)
             and np.all(np.linalg.norm(src_dirs[k], axis=-1) > 1e-6)]
    if len(valid) == 1:
        k = valid[0]
        return np.broadcast_to(rotation_between(src_dirs[k], dst_dirs[k]), batch + (3, 3)).copy()
    if len(valid) > 1:
        unit = lambda v: v / np.linalg.norm(v, axis=-1, keepdims=True)  # noqa: E731
        src = np.stack([np.broadcast_to(unit(src_dirs[k]), batch + (3,)) for k in valid], axis=-2)
        dst = np.stack([np.broadcast_to(unit(dst_dirs[k]), batch + (3,)) for k in valid], axis=-2)
        fit = fit_rotation(src, dst)
        # Children leaving in one direction (ReActIdle's neck and shoulders start at one point) fix
        # no twist about it: Kabsch would pick one at random in every frame. Swing the mean
        # direction instead, keeping the twist the joint's own rotation carries.
        flat = np.minimum(_spread(src), _spread(dst)) < COLLINEAR_SIN
        if np.any(flat):
            fit = np.where(flat[..., None, None], rotation_between(src.mean(axis=-2), dst.mean(axis=-2)), fit)
        return fit
    return out


COLLINEAR_SIN = np.sin(np.deg2rad(5.0))


def _spread(units: np.ndarray) -> np.ndarray:
    """(..., N, 3) unit vectors → the largest sine of the angle between any two of them."""
    cross = np.cross(units[..., :, None, :], units[..., None, :, :])
    return np.linalg.norm(cross, axis=-1).max(axis=(-2, -1))


def rest_alignment(ref_points: np.ndarray, ref_rots: np.ndarray, skeleton: Skeleton) -> np.ndarray:
    """(22, 3, 3) G_rest: each mapped source rotation when the source stands in our T-pose."""
    yaw = body_yaw(ref_points)
    swing = np.zeros((NUM_JOINTS, 3, 3))
    for j in range(NUM_JOINTS):
        kids = children(j)
        if kids:
            src = [yaw.T @ (ref_points[c] - ref_points[j]) for c in kids]
            swing[j] = _fit_children(src, [skeleton.offsets[c] for c in kids])
        else:
            swing[j] = swing[PARENTS[j]]  # a leaf turns with the bone that ends in it
    return swing @ yaw.T @ ref_rots


def retarget(motion: SourceMotion, skeleton: Skeleton, kind: SkeletonKind | None = None) -> Retargeted:
    kind = kind or detect_kind(motion)
    ref_points, ref_rots = reference_pose(motion, kind)
    unit = unit_scale(ref_points)
    g_rest = rest_alignment(ref_points, ref_rots, skeleton)
    points, src_rots = mapped_points(motion, kind)
    glob = src_rots @ np.swapaxes(g_rest, -1, -2)
    unswung = glob.copy()
    for j in range(NUM_JOINTS):
        kids = children(j)
        if kids:
            ours = [glob[:, j] @ skeleton.offsets[c] for c in kids]
            theirs = [points[:, c] - points[:, j] for c in kids]
            glob[:, j] = _fit_children(ours, theirs) @ glob[:, j]
    # Leaves (head, wrists, toes) keep the source's own orientation: the head and wrists are the
    # tracked rotations, and nothing downstream of them needs a swing.
    local = glob.copy()
    for j, p in enumerate(PARENTS):
        if p >= 0:
            local[:, j] = np.swapaxes(glob[:, p], -1, -2) @ glob[:, j]
    src_leg = sum(np.linalg.norm(ref_points[c] - ref_points[p]) for p, c in ((1, 4), (4, 7)))
    if src_leg <= 0:
        raise MocapFormatError(motion.path, "source skeleton has zero leg length")
    root = points[:, 0] * (skeleton.leg_length() / src_leg)
    start = _leading_tpose_frames(local) or _leading_reference_frames(motion, kind, local)
    local, root, points, unswung = local[start:], root[start:], points[start:], unswung[start:]
    _, pos = skeleton.forward_kinematics(local, root)
    floor = np.percentile(pos[:, FOOT_JOINTS, 1].min(axis=1), 5)
    root = root - np.array([0.0, floor - FOOT_JOINT_CLEARANCE_M, 0.0])
    return Retargeted(kind=kind.name, fps=motion.fps, local_rot=local, root_pos=root,
                      source_points=points * unit, unswung_global=unswung, unit_m=unit,
                      dropped_tpose_frames=start)


def jump_frames(local_rot: np.ndarray, fps: float) -> np.ndarray:
    """(F, J, 3, 3) → (F − 1,) whether some joint turned more than a jump from each frame to the next."""
    step = np.rad2deg(geodesic_angle(local_rot[1:], local_rot[:-1]))
    return (step > JUMP_DEG_AT_30HZ * 30.0 / fps).any(axis=-1)


def _leading_frames_near(local_rot: np.ndarray, pose: np.ndarray) -> int:
    """How many first frames hold `pose` (J, 3, 3): every joint but the root near it, on average."""
    near = np.rad2deg(geodesic_angle(local_rot[:, 1:], pose[None, 1:])).mean(axis=1) < _TPOSE_FRAME_DEG
    return int(np.argmin(near)) if not near.all() else 0


def _leading_tpose_frames(local: np.ndarray) -> int:
    """How many first frames are the calibration T-pose (on our skeleton, every rotation identity)."""
    return _leading_frames_near(local, np.broadcast_to(np.eye(3), local.shape[1:]))


def _leading_reference_frames(motion: SourceMotion, kind: SkeletonKind, local: np.ndarray) -> int:
    """How many first frames hold the file's own reference pose and then jump into the motion (half
    the CMU files start with one such frame: their zero pose is not our T-pose). Frames that leave
    the reference pose smoothly are motion, and stay."""
    n = _leading_frames_near(motion.rotations, reference_local_rotations(motion, kind))
    return n if n and jump_frames(local[n - 1:n + 1], motion.fps)[0] else 0
