"""The recorded-tracking format the web demo plays, and `bodiffusion recording` that makes one.

A recording (JSON, documented in docs/recording-format.md) holds, per frame at `fps`, the head
and both wrists as position (metres) and quaternion [x, y, z, w] in the WebXR frame (+Y up, floor
at 0), and optionally the ground truth: the 22 joints' local rotations and the root position.

A recording can also be of a person of other proportions (`body`: each part's scale, as
data/proportions.py varies them): the tracking is that body's, in its own metres (as a headset on
that person reads it, before the page's calibration), and the ground truth is what the model should
answer once calibrated by head height: the motion on our skeleton walking the calibrated path, at
the model's size (the tracking times the calibration's factor, which `source` states). The browser
tests play such a person through the emulated headset, and their T-pose (`t_pose_recording`) to
calibrate on.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..core.features import tracked_from_pose
from ..core.rotations import matrix_to_quat
from ..core.skeleton import JOINT_NAMES, Skeleton
from ..data.catalog import ClipEntry, list_clips
from ..data.dataset import prepare_clip
from ..data.proportions import calibrated_tracking, proportioned, standing_head_height

FORMAT_NAME = "bodiffusion-recording"
FORMAT_VERSION = 1
TRACKED_NAMES = ("head", "left_wrist", "right_wrist")
_DECIMALS = 5


def _entry_for(path: Path, fps: float | None) -> ClipEntry:
    """The manifest's entry for the file where a MANIFEST.tsv above it lists it (true fps, licence)."""
    path = path.resolve()
    for folder in path.parents:
        if (folder / "MANIFEST.tsv").exists():
            for entry in list_clips(folder):
                if entry.path.resolve() == path:
                    return entry if fps is None else ClipEntry(entry.path, entry.source, entry.subject, entry.name,
                                                               fps, entry.description, entry.asf)
            break
    asf = next(iter(sorted(path.parent.parent.glob("asf/*.asf*"))), None) if ".amc" in path.name else None
    return ClipEntry(path, path.parent.name, path.parent.name, path.name.split(".")[0], fps, "", asf)


def make_recording(mocap_file: str | Path, skeleton: Skeleton, fps: float = 30.0, start_s: float = 0.0,
                   seconds: float | None = None, true_fps: float | None = None, licence: str = "",
                   body: dict[str, float] | None = None) -> dict:
    entry = _entry_for(Path(mocap_file), true_fps)
    clip = prepare_clip(entry, skeleton, fps)
    first = int(round(start_s * fps))
    last = clip.frames if seconds is None else min(clip.frames, first + int(round(seconds * fps)))
    if last - first < 2:
        raise ValueError(f"{mocap_file}: nothing left to record between {start_s} s and {seconds} s")
    local, root = clip.local_rot[first:last], clip.root_pos[first:last]
    source = f"{entry.source} {entry.name}" + (f" ({entry.description})" if entry.description else "")
    return _recording(skeleton, local, root, fps, source, licence, body)


def t_pose_recording(skeleton: Skeleton, body: dict[str, float] | None = None, seconds: float = 1.0,
                     fps: float = 30.0) -> dict:
    """`body` (or our skeleton) standing still in its T-pose, feet on the floor, facing +Z: what a
    calibration's T-pose reads."""
    frames = max(2, int(round(seconds * fps)))
    rest = proportioned(skeleton, body or {})
    stand = -rest.forward_kinematics(np.eye(3)[None].repeat(22, 0), np.zeros(3))[1][:, 1].min()
    local = np.broadcast_to(np.eye(3), (frames, 22, 3, 3))
    # The root path on our skeleton's legs: calibrated_tracking scales it to the body's.
    legs = lambda s: np.linalg.norm(s.offsets[4]) + np.linalg.norm(s.offsets[7])  # noqa: E731
    root = np.broadcast_to([0.0, stand * legs(skeleton) / legs(rest), 0.0], (frames, 3))
    return _recording(skeleton, local, root, fps, "T-pose", "", body)


def _recording(skeleton: Skeleton, local: np.ndarray, root: np.ndarray, fps: float, source: str, licence: str,
               body: dict[str, float] | None) -> dict:
    """The recording of the motion (local rotations, root path on our skeleton) as `body` performs it."""
    if body:
        person = proportioned(skeleton, body)
        factor = float(standing_head_height(skeleton) / standing_head_height(person))
        track_rot, track_pos, root = calibrated_tracking(skeleton, person, local, root)
        track_pos = track_pos / factor  # as that person's headset reads it: the page calibrates
        parts = ", ".join(f"{part} ×{scale:g}" for part, scale in body.items())
        source += (f", on a body with {parts}: its tracking in its own metres; the ground truth on the model's"
                   f" skeleton after calibration by head height (the tracking × {factor:.4f})")
    else:
        track_rot, track_pos = tracked_from_pose(skeleton, local, root)
    r = lambda a: np.round(a, _DECIMALS).tolist()  # noqa: E731
    return {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "fps": fps,
        "frames": int(len(local)),
        "source": source,
        "licence": licence,
        "tracking": {name: {"pos": r(track_pos[:, k]), "quat": r(matrix_to_quat(track_rot[:, k]))}
                     for k, name in enumerate(TRACKED_NAMES)},
        "ground_truth": {"joints": JOINT_NAMES, "root_pos": r(root), "local_quat": r(matrix_to_quat(local))},
    }


def write_recording(recording: dict, out: str | Path) -> None:
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps(recording, separators=(",", ":")))
