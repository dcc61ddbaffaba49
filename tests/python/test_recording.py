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


def test_recording_of_a_person_of_other_proportions(tmp_path):
    """`--body`: that body's tracking in its own metres; the ground truth on ours, calibrated by head height."""
    from bodiffusion.data.proportions import proportioned, standing_head_height
    local, root = random_motion(61, seed=5)
    clip = write_bvh(tmp_path / "clip.bvh", bvh_text(SKELETON, local, root, fps=30.0), compress=False)
    out = tmp_path / "rec.json"
    assert main(["recording", "--mocap", str(clip), "--out", str(out), "--body", "legs=0.93,arms=1.08"]) == 0
    rec = json.loads(out.read_text())
    person = proportioned(SKELETON, {"legs": 0.93, "arms": 1.08})
    factor = standing_head_height(SKELETON) / standing_head_height(person)
    assert f"the tracking × {factor:.4f}" in rec["source"] and "legs ×0.93, arms ×1.08" in rec["source"]
    # The ground truth walks the calibrated path: the person's own path times the factor.
    gt_rot = quat_to_matrix(np.array(rec["ground_truth"]["local_quat"]))
    their_path = np.array(rec["ground_truth"]["root_pos"]) / factor
    own_rot, own_pos = tracked_from_pose(person, gt_rot, their_path)
    for k, name in enumerate(["head", "left_wrist", "right_wrist"]):
        np.testing.assert_allclose(np.array(rec["tracking"][name]["pos"]), own_pos[:, k], atol=1e-4)
        np.testing.assert_allclose(quat_to_matrix(np.array(rec["tracking"][name]["quat"])), own_rot[:, k], atol=1e-4)


def test_t_pose_recording_stands_the_body_on_the_floor_arms_out(tmp_path):
    from bodiffusion.data.proportions import proportioned, standing_head_height
    out = tmp_path / "t.json"
    assert main(["recording", "--t-pose", "--body", "arms=1.1", "--seconds", "0.5", "--out", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert rec["frames"] == 15
    person = proportioned(SKELETON, {"arms": 1.1})
    rest = person.forward_kinematics(np.eye(3)[None].repeat(22, 0), np.zeros(3))[1]
    head, left, right = (np.array(rec["tracking"][n]["pos"][0]) for n in ["head", "left_wrist", "right_wrist"])
    assert abs(head[1] - standing_head_height(person)) < 1e-4
    assert abs(np.linalg.norm(left - right) - np.linalg.norm(rest[20] - rest[21])) < 1e-4
    assert abs(left[1] - right[1]) < 1e-4


def test_recording_refuses_a_body_that_is_not_one(tmp_path, capsys):
    import pytest
    for bad in ["arms=11", "elbows=1.1", "arms"]:
        with pytest.raises(SystemExit, match=f"--body '{bad}': each item is PART=SCALE"):
            main(["recording", "--t-pose", "--body", bad, "--out", str(tmp_path / "t.json")])
    with pytest.raises(SystemExit, match="give --mocap \\(a clip\\) or --t-pose"):
        main(["recording", "--out", str(tmp_path / "t.json")])
