"""The data commands end to end on a small folder of synthetic clips."""
import json

import numpy as np

from bodiffusion.cli import main
from bodiffusion.core.features import window_sample
from bodiffusion.core.rotations import axis_rotation
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.data.dataset import WindowCache
from bodiffusion.data.retarget import jump_frames

from synthetic import bvh_text, random_motion, write_bvh

SKELETON = Skeleton.load()


def folder(tmp_path):
    for subject, seed, frames in (("02", 1, 200), ("05", 2, 260), ("07", 3, 20)):
        local, root = random_motion(frames, seed=seed)
        write_bvh(tmp_path / "mocap/cmu" / subject / f"{subject}_01.bvh.gz", bvh_text(SKELETON, local, root, fps=60.0))
    (tmp_path / "mocap/cmu/07/07_02.bvh").write_text("HIERARCHY\nROOT Hips\n{\n")
    return tmp_path / "mocap"


def test_build_writes_windows_per_split(tmp_path, capsys):
    mocap = folder(tmp_path)
    assert main(["data", "build", "--mocap", str(mocap), "--out", str(tmp_path / "cache"), "--stride", "5", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "FAILED" in out and "07_02.bvh" in out  # the broken file is reported, not dropped silently
    assert "07_01" in out  # too short for a window: reported
    meta = json.loads((tmp_path / "cache/meta.json").read_text())
    assert meta["splits"]["val"]["clips"] == 1 and meta["splits"]["train"]["clips"] == 2
    cache = WindowCache(tmp_path / "cache/train.npz", SKELETON)
    frames_05 = 130  # 260 frames at 60 Hz → 130 at 30 Hz (first frame kept)
    assert len(cache) == len(range(0, frames_05 - 41, 5))
    rot, root = cache.poses(np.arange(len(cache)))
    assert rot.shape == (len(cache), 42, 22, 3, 3)
    cond, target = window_sample(SKELETON, rot, root, 30.0)
    assert cond.shape == (len(cache), 41, 54) and np.all(np.isfinite(cond))


def test_check_reports_per_source_and_draws(tmp_path, capsys):
    mocap = folder(tmp_path)
    report = tmp_path / "check.json"
    assert main(["data", "check", "--mocap", str(mocap), "--json", str(report), "--png", str(tmp_path / "png"), "--workers", "1"]) == 0
    data = json.loads(report.read_text())
    assert data["clips"] == 4 and len(data["failed"]) == 1
    cmu = data["sources"]["cmu"]
    assert cmu["clips"] == 3 and cmu["mean_deg"] < 1e-3 and cmu["worst_clip_deg"] < 1e-3
    assert cmu["jump_frames_pct"] > 0 and cmu["worst_jump_clip"] == "07_01"  # 3 swings in 20 frames: no body's
    assert list((tmp_path / "png").glob("cmu_*.png"))


def test_a_local_rotation_that_jumps_is_counted():
    local, _ = random_motion(61, seed=4)
    assert not jump_frames(local, 30.0).any()
    local[30, 9] = local[30, 9] @ axis_rotation("Y", np.pi)  # spine3 twisted half a turn for one frame
    assert jump_frames(local, 30.0).nonzero()[0].tolist() == [29, 30]


def test_time_warped_windows_stay_in_their_clip(tmp_path):
    mocap = folder(tmp_path)
    assert main(["data", "build", "--mocap", str(mocap), "--out", str(tmp_path / "cache"), "--stride", "5", "--workers", "1"]) == 0
    cache = WindowCache(tmp_path / "cache/train.npz", SKELETON)
    index = np.arange(len(cache))
    rot, root = cache.poses(index)
    same_rot, same_root = cache.poses(index, np.ones(len(index)))
    assert np.allclose(same_rot, rot, atol=1e-9) and np.allclose(same_root, root)
    # Twice as fast: frame k is the clip's frame 2k from a start moved back to fit in the clip.
    fast_rot, fast_root = cache.poses(index, np.full(len(index), 2.0))
    last = cache.clip_start[1:][np.searchsorted(cache.clip_start, cache.starts, side="right") - 1] - 1
    start = np.minimum(cache.starts, last - 2 * cache.window)
    assert np.allclose(fast_root, cache.root[start[:, None] + 2 * np.arange(cache.window + 1)])
    assert np.isfinite(fast_rot).all()
    # Half speed: midway frames are interpolated between neighbours.
    slow_rot, slow_root = cache.poses(index[:1], np.full(1, 0.5))
    s = cache.starts[0]
    assert np.allclose(slow_root[0, 1], (cache.root[s] + cache.root[s + 1]) / 2)
    assert np.allclose(slow_root[0, 2], cache.root[s + 1])
