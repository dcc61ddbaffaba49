"""Side-by-side stick figures of a source clip and its retargeted version, for a human to judge."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..core.skeleton import PARENTS, Skeleton  # noqa: E402
from .catalog import ClipEntry  # noqa: E402
from .kinds import detect_kind  # noqa: E402
from .retarget import reference_pose, retarget, unit_scale  # noqa: E402

_FRAMES = 5


def draw_clip(entry: ClipEntry, skeleton: Skeleton, out: Path) -> None:
    motion = entry.read()
    kind = detect_kind(motion)
    clip = retarget(motion, skeleton, kind)
    _, src_pos = motion.forward_kinematics()
    src_pos = src_pos[clip.dropped_tpose_frames:] * unit_scale(reference_pose(motion, kind)[0])
    floor = np.percentile(src_pos[..., 1].min(axis=1), 5)  # the source's floor at 0 too
    centre = clip.source_points[:, 0]
    # A file root that is not the body's pelvis (Bandai's joint_Root at the origin) is not drawn.
    src_parents = [p if p > 0 or motion.names[0] == kind.mapping()[0] else -1 for p in motion.parents]
    _, our_pos = skeleton.forward_kinematics(clip.local_rot, clip.root_pos)
    frames = np.linspace(0, len(our_pos) - 1, _FRAMES).astype(int)
    fig, axes = plt.subplots(2, _FRAMES, figsize=(3 * _FRAMES, 6.5), subplot_kw={"projection": "3d"})
    for col, f in enumerate(frames):
        _draw(axes[0, col], src_pos[f] - [0.0, floor, 0.0], src_parents, centre[f], "tab:blue")
        _draw(axes[1, col], our_pos[f], PARENTS, our_pos[f, 0], "tab:orange")
        axes[0, col].set_title(f"{f / clip.fps:.2f} s", fontsize=9)
    fig.text(0.005, 0.75, f"source\n({clip.kind})", fontsize=9, rotation=90, va="center")
    fig.text(0.005, 0.27, "retargeted\n(22 joints)", fontsize=9, rotation=90, va="center")
    fig.suptitle(f"{entry.source} / {entry.name}", fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=70)
    plt.close(fig)


def _draw(ax, pos: np.ndarray, parents: list[int], centre: np.ndarray, colour: str) -> None:
    p = pos - centre * np.array([1.0, 0.0, 1.0])
    for j, parent in enumerate(parents):
        if parent >= 0:
            # three.js is +Y up; matplotlib's 3D axes are +Z up: plot (x, z, y), viewed from the front.
            ax.plot([p[parent, 0], p[j, 0]], [p[parent, 2], p[j, 2]], [p[parent, 1], p[j, 1]], color=colour, lw=2)
    ax.set_xlim(-0.9, 0.9)
    ax.set_ylim(-0.9, 0.9)
    ax.set_zlim(0, 1.9)
    ax.view_init(elev=10, azim=-60)
    ax.set_box_aspect((1, 1, 1.05))
    ax.set_xticks([]), ax.set_yticks([]), ax.set_zticks([])
