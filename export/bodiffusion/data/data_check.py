"""`bodiffusion data check`: retarget every clip of a folder and measure how well it follows its
source (angle between each of our bones and the same source bone), per source, and how often a
joint's local rotation jumps from one frame to the next (what an ill-posed fit produces)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..core.skeleton import JOINT_NAMES, PARENTS, Skeleton
from .bone_check import bone_angles_deg
from .catalog import ClipEntry, list_clips
from .dataset import map_clips
from .retarget import jump_frames, retarget
from .source import MocapFormatError

_BONES = [j for j, p in enumerate(PARENTS) if p >= 0]


class _Checker:
    def __init__(self, skeleton: Skeleton):
        self.skeleton = skeleton

    def __call__(self, entry: ClipEntry):
        try:
            clip = retarget(entry.read(), self.skeleton)
        except (MocapFormatError, ValueError) as err:
            return str(err)
        final = bone_angles_deg(clip, self.skeleton)
        rest_only = bone_angles_deg(clip, self.skeleton, unswung=True)
        return {"kind": clip.kind, "mean_deg": float(np.nanmean(final)), "rest_only_deg": float(np.nanmean(rest_only)),
                "per_bone": np.nanmean(final, axis=0) if np.isfinite(final).any() else final[0],
                "dropped_tpose_frames": clip.dropped_tpose_frames,
                "jump_pct": 100.0 * float(jump_frames(clip.local_rot, clip.fps).mean()) if clip.local_rot.shape[0] > 1 else 0.0}


def check_folder(mocap: str | Path, skeleton: Skeleton, workers: int, png_dir: str | Path | None = None,
                 png_per_source: int = 3) -> dict:
    entries = list_clips(mocap)
    per_clip, failed = {}, []
    for entry, result in map_clips(_Checker(skeleton), entries, workers, "check"):
        if isinstance(result, str):
            failed.append(result)
        else:
            per_clip[entry] = result
    sources: dict[str, dict] = {}
    for entry, r in per_clip.items():
        sources.setdefault(entry.source, []).append((entry, r))
    report = {"clips": len(entries), "failed": failed, "sources": {}}
    for source, items in sorted(sources.items()):
        means = np.array([r["mean_deg"] for _, r in items])
        worst = int(np.argmax(means))
        per_bone = np.nanmean(np.stack([r["per_bone"] for _, r in items]), axis=0)
        report["sources"][source] = {
            "clips": len(items), "mean_deg": round(float(means.mean()), 3),
            "worst_clip_deg": round(float(means[worst]), 3), "worst_clip": items[worst][0].name,
            "rest_relative_only_deg": round(float(np.mean([r["rest_only_deg"] for _, r in items])), 3),
            "kinds": sorted({r["kind"] for _, r in items}),
            "jump_frames_pct": round(float(np.mean([r["jump_pct"] for _, r in items])), 3),
            "worst_jump_clip": max(items, key=lambda item: item[1]["jump_pct"])[0].name,
            "per_bone_deg": {JOINT_NAMES[j]: round(float(a), 2) for j, a in zip(_BONES, per_bone) if np.isfinite(a)},
        }
    if png_dir is not None:
        from .stick_figures import draw_clip
        png_dir = Path(png_dir)
        png_dir.mkdir(parents=True, exist_ok=True)
        for source, items in sorted(sources.items()):
            step = max(1, len(items) // png_per_source)
            for entry, _ in items[::step][:png_per_source]:
                draw_clip(entry, skeleton, png_dir / f"{source}_{entry.name.replace('/', '_')}.png")
    return report


def print_report(report: dict) -> None:
    print(f"{report['clips']} clips, {len(report['failed'])} failed")
    for msg in report["failed"]:
        print(f"  FAILED {msg}")
    print(f"{'source':12s} {'clips':>6s} {'mean°':>7s} {'worst°':>7s}  {'rest-only°':>10s}  {'jumps %':>7s}  worst clip")
    for source, s in report["sources"].items():
        print(f"{source:12s} {s['clips']:6d} {s['mean_deg']:7.2f} {s['worst_clip_deg']:7.2f}  "
              f"{s['rest_relative_only_deg']:10.2f}  {s['jump_frames_pct']:7.3f}  {s['worst_clip']}")
        largest = sorted(s["per_bone_deg"].items(), key=lambda kv: -kv[1])[:4]
        print("             largest per bone (to joint): " + ", ".join(f"{k} {v:.1f}" for k, v in largest))


def write_json(report: dict, path: str | Path) -> None:
    Path(path).write_text(json.dumps(report, indent=1))

