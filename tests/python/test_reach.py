import json

import numpy as np

from bodiffusion.core.features import tracked_from_pose
from bodiffusion.core.rotations import axis_angle_to_matrix, axis_rotation
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.synthesis.inference import StandingPredictor, synthesize
from bodiffusion.synthesis.reach import reach_tracking

from conftest import FIXTURES
from test_inference_export import standing_walk

SKELETON = Skeleton.load()
ARM_AND_HEAD = [15, 16, 17, 18, 19, 20, 21]


def real_clip():
    fx = json.loads((FIXTURES / "features.json").read_text())
    return np.array(fx["local_rot"]), np.array(fx["root_pos"])


def test_a_pose_that_matches_its_tracking_is_left_as_it_is():
    local, root = real_clip()
    out = reach_tracking(SKELETON, local, root, *tracked_from_pose(SKELETON, local, root))
    assert np.abs(out - local).max() < 1e-6


def test_a_wrong_pose_is_brought_onto_the_tracking_and_nothing_else_moves():
    local, root = real_clip()
    track_rot, track_pos = tracked_from_pose(SKELETON, local, root)
    rng = np.random.default_rng(3)
    wrong = local.copy()
    arms = [16, 17, 18, 19, 20, 21]  # the shoulders stay put, so the tracked wrists stay in reach
    wrong[:, arms] = axis_angle_to_matrix(rng.normal(0, 0.4, (len(local), 6, 3))) @ wrong[:, arms]
    wrong[:, 15] = axis_angle_to_matrix(rng.normal(0, 0.4, (len(local), 3))) @ wrong[:, 15]
    out = reach_tracking(SKELETON, wrong, root, track_rot, track_pos)
    glob, pos = SKELETON.forward_kinematics(out, root)
    _, before = SKELETON.forward_kinematics(wrong, root)
    assert np.abs(pos[:, [20, 21]] - track_pos[:, 1:]).max() < 1e-6
    assert np.abs(glob[:, [15, 20, 21]] - track_rot).max() < 1e-7  # the fixture rounds to 1e-9
    others = [j for j in range(22) if j not in ARM_AND_HEAD]
    assert np.array_equal(out[:, others], wrong[:, others])
    assert np.abs(pos[:, [16, 17]] - before[:, [16, 17]]).max() < 1e-12  # the shoulders stay where they were
    assert np.allclose(np.linalg.det(out), 1.0)


def tpose_arm(target_from_shoulder):
    local = np.broadcast_to(np.eye(3), (1, 22, 3, 3)).copy()
    root = np.array([[0.0, 1.0, 0.0]])
    rot, pos = tracked_from_pose(SKELETON, local, root)
    _, joints = SKELETON.forward_kinematics(local, root)
    pos = pos.copy()
    pos[0, 1] = joints[0, 16] + target_from_shoulder
    out = reach_tracking(SKELETON, local, root, rot, pos)
    return SKELETON.forward_kinematics(out, root)[1][0], joints[0]


def test_a_straight_arm_bends_its_elbow_the_human_way():
    """A target nearer along the T-pose's arm: the forearm folds forward, so the elbow points back."""
    arm = np.linalg.norm(SKELETON.offsets[18]) + np.linalg.norm(SKELETON.offsets[20])
    after, rest = tpose_arm(np.array([0.6 * arm, 0.0, 0.0]))
    assert np.linalg.norm(after[20] - (rest[16] + [0.6 * arm, 0, 0])) < 1e-6
    assert after[18, 2] < rest[16, 2] - 0.05


def test_a_target_out_of_reach_gets_the_arm_pointing_at_it():
    arm = np.linalg.norm(SKELETON.offsets[18]) + np.linalg.norm(SKELETON.offsets[20])
    direction = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    after, rest = tpose_arm(2 * arm * direction)
    reached = after[20] - rest[16]
    assert np.allclose(reached / np.linalg.norm(reached), direction, atol=1e-6)
    assert abs(np.linalg.norm(reached) - arm) < 1e-3


def test_synthesis_with_reach_puts_the_standing_bodys_hands_on_the_tracking():
    local, root = standing_walk()
    local[:, [16, 17]] = np.eye(3)  # arms out, where the standing body holds them down …
    local[:, 18], local[:, 19] = axis_rotation("Y", -0.7), axis_rotation("Y", 0.7)  # … and bent (in reach)
    track_rot, track_pos = tracked_from_pose(SKELETON, local, root)
    for mode in ("offline", "online"):
        plain = SKELETON.forward_kinematics(*synthesize(StandingPredictor(), SKELETON, track_rot, track_pos, mode))
        reached = SKELETON.forward_kinematics(*synthesize(StandingPredictor(), SKELETON, track_rot, track_pos, mode,
                                                          reach=True))
        assert np.linalg.norm(plain[1][:, [20, 21]] - track_pos[:, 1:], axis=-1).min() > 0.3
        assert np.abs(reached[1][:, [20, 21]] - track_pos[:, 1:]).max() < 1e-6
        assert np.abs(reached[0][:, [15, 20, 21]] - track_rot).max() < 1e-9
        assert np.array_equal(reached[1][:, 0], plain[1][:, 0])  # the pelvis stays hung under the head
