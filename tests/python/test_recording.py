import json

import numpy as np

from bodiffusion.cli import main
from bodiffusion.core.features import tracked_from_pose
from bodiffusion.core.rotations import quat_to_matrix
from bodiffusion.core.skeleton import JOINT_NAMES, Skeleton

from synthetic import bvh_text, random_motion, write_bvh

SKELETON = Skeleton.load()


def test_recording_round_trips_tracking_and_ground_truth(tmp_path):
    local, root = random_motion(121, seed=4)
    clip = write_bvh(tmp_path / "clip.bvh", bvh_text(SKELETON, local, root, fps=60.0), compress=False)
    out = tmp_path / "rec.json"
    assert main(["recording", "--mocap", str(clip), "--out", str(out), "--start", "0.5", "--seconds", "1",
                 "--licence", "test"]) == 0
    rec = json.loads(out.read_text())
    assert rec["format"] == "bodiffusion-recording" and rec["version"] == 1 and rec["fps"] == 30.0
    assert rec["frames"] == 30 and rec["licence"] == "test" and rec["ground_truth"]["joints"] == JOINT_NAMES
    gt_rot = quat_to_matrix(np.array(rec["ground_truth"]["local_quat"]))
    gt_root = np.array(rec["ground_truth"]["root_pos"])
    track_rot, track_pos = tracked_from_pose(SKELETON, gt_rot, gt_root)
    for k, name in enumerate(["head", "left_wrist", "right_wrist"]):
        np.testing.assert_allclose(np.array(rec["tracking"][name]["pos"]), track_pos[:, k], atol=1e-4)
        np.testing.assert_allclose(quat_to_matrix(np.array(rec["tracking"][name]["quat"])), track_rot[:, k], atol=1e-4)
