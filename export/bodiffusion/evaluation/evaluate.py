"""`bodiffusion evaluate`: a model on every clip of a mocap folder, with the field's metrics."""
from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..core.features import tracked_from_pose
from ..core.skeleton import Skeleton
from ..data.catalog import split_entries
from ..data.dataset import prepare_clip
from ..data.proportions import calibrated_tracking
from ..data.source import MocapFormatError
from ..model.contact import TRUE_CONTACT, true_contact
from ..synthesis.feet import FootSettings, place_feet
from ..synthesis.inference import (ContactEstimator, DiffusionPredictor, MirrorAveraged, Predictor, contact_estimates, default_noise,
                                   synthesize)
from ..synthesis.smoothing import OneEuro
from .metrics import CONTACT_SPEED_M_S, METRIC_KEYS, clip_sums, summarise


FootStage = tuple[FootSettings | None, ContactEstimator | str | None]  # the stage's settings (None: feet free), its contact


def evaluate(predictor: Predictor, mocap: str | Path, skeleton: Skeleton, mode: str = "offline",
             split: str = "all", clip_seconds: float | None = None,
             save_positions: str | Path | None = None, max_clips: int | None = None,
             noise: str | None = None, smoothing: OneEuro | None = None, reach: bool = False,
             feet: FootSettings | None = None, contact: ContactEstimator | str | None = None,
             body: Skeleton | None = None) -> dict:
    """The report of `evaluate_stages` with one foot stage, `feet` on `contact` (None: the feet free)."""
    return evaluate_stages(predictor, mocap, skeleton, mode, split, clip_seconds, save_positions, max_clips, noise,
                           smoothing, reach, {"": (feet, contact)}, body)[""]


def evaluate_stages(predictor: Predictor, mocap: str | Path, skeleton: Skeleton, mode: str = "offline",
                    split: str = "all", clip_seconds: float | None = None,
                    save_positions: str | Path | None = None, max_clips: int | None = None,
                    noise: str | None = None, smoothing: OneEuro | None = None, reach: bool = False,
                    stages: dict[str, FootStage] | None = None, body: Skeleton | None = None) -> dict[str, dict]:
    """A report for each of `stages` (name → foot settings, contact), all on one run of the model: the
    foot stage comes after everything else, so each places the feet of the same body (the feet-free
    one and the locked one are a single run). `save_positions`: of the first stage.

    `body`: each clip posed on this body instead, its tracking calibrated to `skeleton`, against the
    same motion on `skeleton` walking the calibrated path (data/proportions.py); the report's
    `floor_mpjpe_cm` is then what the true motion itself scores so (its pelvis hung under the
    calibrated head as every prediction's is): the part of the error no model can remove; `hung_mpjpe_cm` the
    predictions' error against that hung truth instead (the same motion on `skeleton`, its head at the calibrated
    head: what the page draws for a perfect model), where the floor is 0. `contact`: the foot
    stage's estimator, or TRUE_CONTACT for the ground truth's own labels (what a perfect estimate would
    give the stage)."""
    stages = stages or {"": (None, None)}
    entries = split_entries(mocap, split)
    if max_clips:
        entries = _spread_subset(entries, max_clips)
    sums: dict[str, dict[str, list[dict]]] = {name: {} for name in stages}  # stage → source → clips
    per_subject: dict[str, dict[str, list[dict]]] = {name: {} for name in stages}  # … by performer (Bandai: by style)
    failed, positions = [], {}
    floor = [0.0, 0]  # under `body`'s protocol: the true motion's error (sum), joint-frames
    hung = dict.fromkeys(stages, 0.0)  # … each stage's predictions' error against the true motion hung (sums)
    for entry in tqdm(entries, desc=f"evaluate {mode}", unit="clip"):
        try:
            clip = prepare_clip(entry, skeleton, predictor.fps)
        except (MocapFormatError, ValueError) as err:
            failed.append(str(err))
            continue
        gt_rot, gt_root = clip.local_rot, clip.root_pos
        if clip_seconds:
            keep = max(int(round(clip_seconds * predictor.fps)), 4)
            gt_rot, gt_root = gt_rot[:keep], gt_root[:keep]
        if body is None:
            track_rot, track_pos = tracked_from_pose(skeleton, gt_rot, gt_root)
        else:
            track_rot, track_pos, gt_root = calibrated_tracking(skeleton, body, gt_rot, gt_root)
            # Hung under the calibrated head, the true pose moves as a whole: every joint by its root's offset.
            glob, _ = skeleton.forward_kinematics(gt_rot, gt_root)
            hung_root = track_pos[:, 0] + skeleton.head_to_pelvis(glob)
            floor[0] += float(np.linalg.norm(hung_root - gt_root, axis=-1).sum()) * gt_rot.shape[1]
            floor[1] += gt_rot.shape[0] * gt_rot.shape[1]
            hung_gt = skeleton.forward_kinematics(gt_rot, hung_root)[1]  # the true motion hung, every stage's reference
        free_rot, pred_root = synthesize(predictor, skeleton, track_rot, track_pos, mode, noise, smoothing, reach)
        probs_of = {}  # each contact's probabilities (F, 4), once a clip however many stages read them
        for contact in {id(c): c for _, c in stages.values() if c is not None}.values():
            probs_of[id(contact)] = (true_contact(skeleton, gt_rot, gt_root, predictor.fps) if contact == TRUE_CONTACT
                                     # (the labels the metrics score against: on `skeleton`, the calibrated path)
                                     else contact_estimates(contact, track_rot, track_pos))
        for k, (name, (feet, contact)) in enumerate(stages.items()):
            probs = probs_of.get(id(contact))
            pred_rot = free_rot if feet is None else place_feet(skeleton, free_rot, pred_root, probs, predictor.fps, feet)
            if not (np.all(np.isfinite(pred_rot)) and np.all(np.isfinite(pred_root))):
                raise RuntimeError(f"{entry.path}: the model produced a non-finite pose")
            if body is not None:
                hung[name] += float(np.linalg.norm(skeleton.forward_kinematics(pred_rot, pred_root)[1] - hung_gt,
                                                   axis=-1).sum())
            planted = None if probs is None else probs > feet.plant_above
            scored = clip_sums(skeleton, pred_rot, pred_root, gt_rot, gt_root, predictor.fps, planted)
            sums[name].setdefault(entry.source, []).append(scored)
            per_subject[name].setdefault(f"{entry.source}/{entry.subject}", []).append(scored)
            if save_positions is not None and k == 0:
                _, p = skeleton.forward_kinematics(pred_rot, pred_root)
                _, g = skeleton.forward_kinematics(gt_rot, gt_root)
                positions[f"{entry.name}/pred"], positions[f"{entry.name}/gt"] = p.astype(np.float32), g.astype(np.float32)
    if save_positions is not None:
        np.savez_compressed(save_positions, fps=np.float32(predictor.fps), **positions)
    return {name: _report(predictor, mocap, sums[name], per_subject[name], failed, mode, noise, split, clip_seconds,
                          max_clips, smoothing, reach, feet,
                          None if body is None else (floor[0], hung[name], floor[1]))
            for name, (feet, _) in stages.items()}


def _report(predictor, mocap, sums, per_subject, failed, mode, noise, split, clip_seconds, max_clips, smoothing, reach,
            feet, floor) -> dict:
    """`floor`: under a body's protocol, the true motion's error and the predictions' against it hung (sums), and
    the joint-frames they were summed over."""
    every = [s for group in sums.values() for s in group]
    if not every:
        raise ValueError(f"{mocap}: no clip could be read ({len(failed)} failed)")
    mirror = isinstance(predictor, MirrorAveraged)
    predictor = predictor.inner if mirror else predictor
    return {
        "overall": summarise(every),
        "per_source": {src: {**summarise(group), "clips": len(group), "frames": int(sum(s["frames"] for s in group))}
                       for src, group in sorted(sums.items())},
        "per_subject": {name: {**summarise(group), "clips": len(group), "frames": int(sum(s["frames"] for s in group))}
                        for name, group in sorted(per_subject.items())},
        "steps": predictor.steps if isinstance(predictor, DiffusionPredictor) else None,
        "mode": mode, "noise": (noise or default_noise(mode, predictor.fixed_noise)) if isinstance(predictor, DiffusionPredictor) else None,
        "fixed_noise": predictor.fixed_noise if isinstance(predictor, DiffusionPredictor) else None,
        "samples": predictor.samples if isinstance(predictor, DiffusionPredictor) else None, "mirror": mirror, "clips": len(every), "frames": int(sum(s["frames"] for s in every)),
        "split": split, "clip_seconds": clip_seconds, "max_clips_per_source": max_clips,
        "smoothing": None if smoothing is None else {"filter": "one-euro", **asdict(smoothing)},
        "reach": reach,
        "feet": None if feet is None else asdict(feet),
        "fcacc_threshold_m_s": CONTACT_SPEED_M_S,
        "failed": failed,
        **({} if floor is None else {"floor_mpjpe_cm": 100 * floor[0] / max(floor[2], 1),
                                     "hung_mpjpe_cm": 100 * floor[1] / max(floor[2], 1)}),
    }


def shown_model(model: str, backend: str = "wasm") -> str:
    """The file the page runs on `backend` for `model`: on WASM the variant its sidecar names (the int8
    graph), or itself; on WebGPU itself (the page loads the float32 graph there)."""
    if backend not in ("wasm", "webgpu"):
        raise ValueError(f"backend must be wasm or webgpu, not {backend!r}")
    if backend == "webgpu" or not model.endswith(".onnx"):
        return model
    sidecar = Path(model).with_suffix(".json")
    variant = json.loads(sidecar.read_text()).get("wasm_variant") if sidecar.exists() else None
    return str(Path(model).with_name(variant)) if variant else model


def _spread_subset(entries: list, per_source: int) -> list:
    """At most `per_source` clips of each source, evenly spread over its list (deterministic)."""
    out = []
    for source in sorted({e.source for e in entries}):
        mine = [e for e in entries if e.source == source]
        picks = np.unique(np.linspace(0, len(mine) - 1, min(per_source, len(mine))).astype(int))
        out.extend(mine[i] for i in picks)
    return out


def print_report(report: dict) -> None:
    cols = list(METRIC_KEYS)
    short = {"mpjre_geodesic_deg": "geodesic"}
    print(f"{report['clips']} clips, {report['frames']} frames, mode {report['mode']}, steps {report['steps']}")
    print(f"{'':10s}" + "".join(f"{short.get(c, c.split('_')[0]) if c != 'jitter_gt' else 'jitter_gt':>11s}" for c in cols))
    for name, row in [("overall", report["overall"]), *report["per_source"].items()]:
        print(f"{name:10s}" + "".join(f"{row[c]:11.3f}" for c in cols))
    for msg in report["failed"]:
        print(f"  FAILED {msg}")


def write_json(report: dict, path: str | Path) -> None:
    Path(path).write_text(json.dumps(report, indent=1))
