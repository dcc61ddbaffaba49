"""The recorded-tracking format the web demo plays, and `bodiffusion recording` that makes one.

A recording (JSON, documented in docs/recording-format.md) holds, per frame at `fps`, the head
and both wrists as position (metres) and quaternion [x, y, z, w] in the WebXR frame (+Y up, floor
at 0), and optionally the ground truth: the 22 joints' local rotations and the root position.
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
                   seconds: float | None = None, true_fps: float | None = None, licence: str = "") -> dict:
    entry = _entry_for(Path(mocap_file), true_fps)
    clip = prepare_clip(entry, skeleton, fps)
    first = int(round(start_s * fps))
    last = clip.frames if seconds is None else min(clip.frames, first + int(round(seconds * fps)))
    if last - first < 2:
        raise ValueError(f"{mocap_file}: nothing left to record between {start_s} s and {seconds} s")
    local, root = clip.local_rot[first:last], clip.root_pos[first:last]
    track_rot, track_pos = tracked_from_pose(skeleton, local, root)
    r = lambda a: np.round(a, _DECIMALS).tolist()  # noqa: E731
    return {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "fps": fps,
        "frames": int(last - first),
        "source": f"{entry.source} {entry.name}" + (f" ({entry.description})" if entry.description else ""),
        "licence": licence,
        "tracking": {name: {"pos": r(track_pos[:, k]), "quat": r(matrix_to_quat(track_rot[:, k]))}
                     for k, name in enumerate(TRACKED_NAMES)},
        "ground_truth": {"joints": JOINT_NAMES, "root_pos": r(root), "local_quat": r(matrix_to_quat(local))},
    }


def write_recording(recording: dict, out: str | Path) -> None:
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps(recording, separators=(",", ":")))
