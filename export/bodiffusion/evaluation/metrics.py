"""The field's metrics (AGRoL / AvatarPoser code definitions), on our skeleton's joint positions.

MPJRE [deg]: mean |Δ| of axis-angle components of local rotations, wrapped to [−π, π]
(also the geodesic angle, which is more honest); MPJPE, Hand/Upper/Lower/Root PE [cm]; MPJVE
[cm/s]; jitter [m/s³, reported ÷ 100, with the ground truth's beside it]; FCAcc: balanced accuracy
of foot-contact labels (speed under a threshold) of ankles and feet; foot skating [cm/s]: the mean
horizontal speed of the predicted ankles and feet in the frames where the true ones are in contact
(the same labels), the plausibility generative models claim over regression — with the ground
truth's own beside it, which the contact threshold lets be above zero; floor penetration [cm]:
the mean depth of the ankles and feet under the floor (y = 0), over all their frames; EgoEgo's foot
sliding [mm per frame]: each frame, the horizontal displacement of each ankle and foot whose own
height is under a threshold (ankle 8 cm, toe 4 cm), weighted by 2 − 2^(h/H), summed over the joints
and averaged over the frames (contact from the motion's own heights, as EgoEgo and EgoAllo do). Each
of these with the ground truth's beside it. With a contact estimate (the foot stage's), its
balanced accuracy and F1 against the ground truth's planted labels (model/contact.py). The
model's own lag [frames]: the delay of the predicted pelvis's velocity behind the true one that
matches them best (least squares over LAG_FRAMES, refined between frames by a parabola through the
best three): a causal model can trail the motion it is given by several frames.
"""
from __future__ import annotations

import numpy as np

from ..core.rotations import geodesic_angle, matrix_to_axis_angle
from ..core.skeleton import FOOT_JOINTS, HAND_JOINTS, LOWER_BODY, UPPER_BODY, Skeleton
from ..model.contact import contact_counts, contact_labels, contact_scores

CONTACT_SPEED_M_S = 0.3  # AvatarJLM's 0.005 m per frame at 60 Hz
METRIC_KEYS = ("mpjre_deg", "mpjre_geodesic_deg", "mpjpe_cm", "mpjve_cm_s", "jitter", "jitter_gt", "hand_pe_cm",
               "upper_pe_cm", "lower_pe_cm", "root_pe_cm", "fcacc", "foot_skate_cm_s", "foot_skate_gt_cm_s", "floor_cm", "floor_gt_cm",
               "foot_slide_mm", "foot_slide_gt_mm", "lag_frames")
CONTACT_KEYS = ("contact_fcacc", "contact_f1")  # where a contact estimate was given
SLIDE_HEIGHT_M = np.array([0.08, 0.08, 0.04, 0.04])  # EgoEgo's thresholds: FOOT_JOINTS' ankles, toes
LAG_FRAMES = np.arange(-3, 11)  # delays of the prediction behind the truth that the lag is sought among


def _under_floor(p: np.ndarray) -> float:
    return float(np.maximum(-p[:, FOOT_JOINTS, 1], 0.0).sum())


def _egoego_slide(p: np.ndarray) -> float:
    """Sum over frames of the height-weighted horizontal displacement of the low foot joints, in mm."""
    feet = p[:, FOOT_JOINTS]
    h = feet[1:, :, 1]
    step = np.linalg.norm(np.diff(feet[..., [0, 2]], axis=0), axis=-1)
    weight = np.where(h < SLIDE_HEIGHT_M, 2 - np.power(2.0, np.clip(h, 0, None) / SLIDE_HEIGHT_M), 0.0)
    return float((step * weight).sum() * 1000)


def _lag_costs(vel_p: np.ndarray, vel_g: np.ndarray) -> np.ndarray:
    """Pelvis velocities (F, 3) → the squared error summed over the same frames t for each delay L
    in LAG_FRAMES between the prediction at t and the truth at t − L (len(LAG_FRAMES),)."""
    first, end = LAG_FRAMES.max(), len(vel_p) + min(LAG_FRAMES.min(), 0)
    if end <= first:
        return np.zeros(len(LAG_FRAMES))
    t = np.arange(first, end)
    return np.array([np.sum((vel_p[t] - vel_g[t - lag]) ** 2) for lag in LAG_FRAMES])


def _best_lag(costs: np.ndarray) -> float:
    if not costs.any():  # no clip long enough
        return float("nan")
    i = int(np.argmin(costs))
    if 0 < i < len(costs) - 1:
        a, b, c = costs[i - 1:i + 2]
        curve = a - 2 * b + c
        return float(LAG_FRAMES[i] + (0.5 * (a - c) / curve if curve > 0 else 0.0))
    return float(LAG_FRAMES[i])


def clip_sums(skeleton: Skeleton, pred_rot, pred_root, gt_rot, gt_root, fps: float, contact=None) -> dict:
    """Sums and counts of one clip, so that clips can be pooled frame-weighted; `contact` (F, 4), the
    planted estimate of FOOT_JOINTS (booleans), is scored against the ground truth's labels."""
    _, p = skeleton.forward_kinematics(pred_rot, pred_root)
    _, g = skeleton.forward_kinematics(gt_rot, gt_root)
    err = np.linalg.norm(p - g, axis=-1)
    diff = matrix_to_axis_angle(gt_rot) - matrix_to_axis_angle(pred_rot)
    diff = (diff + np.pi) % (2 * np.pi) - np.pi
    vel_p, vel_g = np.diff(p, axis=0) * fps, np.diff(g, axis=0) * fps
    jerk = lambda x: np.linalg.norm((x[3:] - 3 * x[2:-1] + 3 * x[1:-2] - x[:-3]) * fps ** 3, axis=-1)  # noqa: E731
    speed_p = np.linalg.norm(vel_p[:, FOOT_JOINTS], axis=-1)
    speed_g = np.linalg.norm(vel_g[:, FOOT_JOINTS], axis=-1)
    contact_p, contact_g = speed_p < CONTACT_SPEED_M_S, speed_g < CONTACT_SPEED_M_S
    slide = lambda v: np.linalg.norm(v[:, FOOT_JOINTS][..., [0, 2]], axis=-1)[contact_g].sum()  # noqa: E731
    return {
        "frames": len(p),
        "rot_abs": np.abs(diff).sum(), "rot_n": diff.size,
        "geo": geodesic_angle(gt_rot, pred_rot).sum(), "geo_n": err.size,
        "pe": err.sum(), "pe_n": err.size,
        "hand": err[:, HAND_JOINTS].sum(), "hand_n": err[:, HAND_JOINTS].size,
        "upper": err[:, UPPER_BODY].sum(), "upper_n": err[:, UPPER_BODY].size,
        "lower": err[:, LOWER_BODY].sum(), "lower_n": err[:, LOWER_BODY].size,
        "root": err[:, 0].sum(), "root_n": len(err),
        "ve": np.linalg.norm(vel_p - vel_g, axis=-1).sum(), "ve_n": vel_p.shape[0] * vel_p.shape[1],
        "jit": jerk(p).sum(), "jit_gt": jerk(g).sum(), "jit_n": max(len(p) - 3, 0) * p.shape[1],
        "tp": np.sum(contact_p & contact_g), "pos": np.sum(contact_g),
        "tn": np.sum(~contact_p & ~contact_g), "neg": np.sum(~contact_g),
        "skate": slide(vel_p), "skate_gt": slide(vel_g),
        "floor": _under_floor(p), "floor_gt": _under_floor(g), "floor_n": len(p) * len(FOOT_JOINTS),
        "slide": _egoego_slide(p), "slide_gt": _egoego_slide(g), "slide_n": max(len(p) - 1, 0),
        "lag": _lag_costs(vel_p[:, 0], vel_g[:, 0]),
        **({} if contact is None else contact_counts(contact[1:], contact_labels(skeleton, gt_rot, gt_root, fps))),
    }


def summarise(sums: list[dict]) -> dict:
    """Pooled metrics of several clips' sums."""
    total = {k: sum(s[k] for s in sums) for k in sums[0]}
    ratio = lambda a, n: float(total[a] / total[n]) if total[n] else float("nan")  # noqa: E731
    tpr = ratio("tp", "pos")
    tnr = ratio("tn", "neg")
    return {
        "mpjre_deg": ratio("rot_abs", "rot_n") * 57.2958,
        "mpjre_geodesic_deg": float(np.rad2deg(ratio("geo", "geo_n"))),
        "mpjpe_cm": ratio("pe", "pe_n") * 100,
        "mpjve_cm_s": ratio("ve", "ve_n") * 100,
        "jitter": ratio("jit", "jit_n") / 100,
        "jitter_gt": ratio("jit_gt", "jit_n") / 100,
        "hand_pe_cm": ratio("hand", "hand_n") * 100,
        "upper_pe_cm": ratio("upper", "upper_n") * 100,
        "lower_pe_cm": ratio("lower", "lower_n") * 100,
        "root_pe_cm": ratio("root", "root_n") * 100,
        "fcacc": float(np.nanmean([tpr, tnr])) * 100,
        "foot_skate_cm_s": ratio("skate", "pos") * 100,
        "foot_skate_gt_cm_s": ratio("skate_gt", "pos") * 100,
        "floor_cm": ratio("floor", "floor_n") * 100,
        "floor_gt_cm": ratio("floor_gt", "floor_n") * 100,
        "foot_slide_mm": ratio("slide", "slide_n"),
        "foot_slide_gt_mm": ratio("slide_gt", "slide_n"),
        "lag_frames": _best_lag(total["lag"]),
        **(contact_scores(total) if "c_tp" in total else {}),
    }
