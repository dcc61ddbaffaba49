import numpy as np
import pytest

from bodiffusion.core.rotations import geodesic_angle, rotation_between
from bodiffusion.core.skeleton import FOOT_JOINTS, JOINT_NAMES, Skeleton, children
from bodiffusion.data.bone_check import clip_mean_angle_deg
from bodiffusion.data.bvh import read_bvh
from bodiffusion.data.kinds import detect_kind
from bodiffusion.data.retarget import FOOT_JOINT_CLEARANCE_M, _fit_children, retarget
from bodiffusion.data.source import MocapFormatError

from conftest import MOCAP, needs_mocap
from synthetic import bvh_text, random_motion, write_bvh

SKELETON = Skeleton.load()


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    local, root = random_motion(90)
    path = write_bvh(tmp_path_factory.mktemp("bvh") / "s.bvh.gz", bvh_text(SKELETON, local, root))
    return local, root, read_bvh(path)


def test_recovers_a_known_motion_through_units_and_an_arms_down_rest(synthetic):
    local, root, motion = synthetic
    clip = retarget(motion, SKELETON)
    assert clip.kind == "cmu-cgspeed"
    assert clip.unit_m == 0.01  # centimetres, found from the body's height
    err = np.rad2deg(geodesic_angle(clip.local_rot, local))
    assert err.max() < 1e-3
    # Floor at y = 0: the root keeps its path, shifted so that the planted foot is at the clearance.
    _, pos = SKELETON.forward_kinematics(clip.local_rot, clip.root_pos)
    assert np.percentile(pos[:, FOOT_JOINTS, 1].min(axis=1), 5) == pytest.approx(FOOT_JOINT_CLEARANCE_M, abs=1e-9)
    np.testing.assert_allclose(clip.root_pos[:, [0, 2]], root[:, [0, 2]], atol=1e-5)
    assert clip_mean_angle_deg(clip, SKELETON) < 1e-3


def test_leading_tpose_frames_are_dropped(tmp_path):
    local, root = random_motion(60, seed=3)
    local[:2] = np.eye(3)  # two calibration frames in the T-pose
    clip = retarget(read_bvh(write_bvh(tmp_path / "t.bvh", bvh_text(SKELETON, local, root), compress=False)), SKELETON)
    assert clip.dropped_tpose_frames == 2
    assert clip.local_rot.shape[0] == 58


def test_unknown_skeleton_lists_missing_joints(tmp_path, synthetic):
    local, root, _ = synthetic
    text = bvh_text(SKELETON, local[:3], root[:3]).replace("LeftForeArm", "LeftElbowJoint")
    motion = read_bvh(write_bvh(tmp_path / "u.bvh", text, compress=False))
    with pytest.raises(MocapFormatError, match="unknown skeleton: closest kind is 'cmu-cgspeed'.*LeftForeArm"):
        detect_kind(motion)


@needs_mocap
@pytest.mark.parametrize("path", [
    "bandai/dataset-1/dataset-1_walk_normal_001.bvh.gz", "cmu/01/01_01.bvh.gz", "cmu/10/10_04.bvh.gz",
    "cmu/131/131_01.bvh.gz", "cmu/16/16_01.bvh.gz", "reactidle/acted/001_acted.bvh.gz",
])
def test_every_real_kind_retargets_faithfully(path):
    clip = retarget(read_bvh(MOCAP / path), SKELETON)
    assert np.all(np.isfinite(clip.local_rot))
    assert clip_mean_angle_deg(clip, SKELETON) < 10.0


def test_children_leaving_in_one_direction_fix_no_twist():
    """ReActIdle's neck and both shoulders start at one point above the chest: their directions
    say nothing about the chest's twist, so the fit is the smallest swing, the same in every frame
    (Kabsch on collinear vectors picks a twist at random)."""
    rng = np.random.default_rng(0)
    ours = [SKELETON.offsets[c] for c in children(JOINT_NAMES.index("spine3"))]
    theirs = np.array([0.014, 0.23, -0.028]) + rng.normal(0, 1e-4, (50, 3))  # one point, tracking noise
    fit = _fit_children(ours, [theirs] * len(ours))
    mean = sum(o / np.linalg.norm(o) for o in ours) / len(ours)
    np.testing.assert_allclose(fit, rotation_between(np.broadcast_to(mean, theirs.shape), theirs), atol=1e-9)
    assert np.rad2deg(geodesic_angle(fit[1:], fit[:-1])).max() < 0.1


@needs_mocap
def test_a_reactidle_chest_turns_smoothly():
    clip = retarget(read_bvh(MOCAP / "reactidle/acted/001_acted.bvh.gz"), SKELETON)
    for name in ("spine3", "neck", "left_collar", "right_collar"):
        j = JOINT_NAMES.index(name)
        step = np.rad2deg(geodesic_angle(clip.local_rot[1:, j], clip.local_rot[:-1, j]))
        # 24 fps idle standing (a quick head turn reaches 9° a frame); a random twist jumped up to 180°
        assert step.max() < 20.0 and np.percentile(step, 99) < 3.0, name


@needs_mocap
def test_a_leading_reference_pose_frame_is_dropped_only_where_the_motion_jumps_from_it():
    """CMU's 05_13 starts with one frame in the file's zero pose (not our T-pose), then jumps into
    the dance (the pelvis alone turns 128°); 12_01 leaves its zero pose smoothly: all motion."""
    jumped = retarget(read_bvh(MOCAP / "cmu/05/05_13.bvh.gz"), SKELETON)
    assert jumped.dropped_tpose_frames == 1
    first = np.rad2deg(geodesic_angle(jumped.local_rot[1], jumped.local_rot[0])).max()
    assert first < 45.0 * 30.0 / jumped.fps
    assert retarget(read_bvh(MOCAP / "cmu/12/12_01.bvh.gz"), SKELETON).dropped_tpose_frames == 0
