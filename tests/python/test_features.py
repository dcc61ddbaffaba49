import json

import numpy as np
import pytest

from bodiffusion.core.features import (CONDITION_DIM, canonical_frame, condition, heading, mirror_condition, mirror_motion,
                                       pose_from_prediction, window_sample)
from bodiffusion.core.rotations import euler_to_matrix, yaw_rotation
from bodiffusion.core.skeleton import NUM_JOINTS, TRACKED, Skeleton
from bodiffusion.data.bvh import read_bvh
from bodiffusion.data.resample import resample
from bodiffusion.data.retarget import retarget

from conftest import FIXTURES
from synthetic import bvh_text, random_motion, write_bvh

SKELETON = Skeleton.load()


def test_fk_of_hand_built_poses():
    offsets = SKELETON.offsets
    local = np.broadcast_to(np.eye(3), (NUM_JOINTS, 3, 3)).copy()
    _, pos = SKELETON.forward_kinematics(local, np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(pos[20], [0, 1, 0] + offsets[[3, 6, 9, 13, 16, 18, 20]].sum(axis=0))
    local[18] = euler_to_matrix(np.array([0.0, -90.0, 0.0]), "XYZ")  # left elbow: forearm turns to −Z… then +Z
    local[16] = euler_to_matrix(np.array([0.0, 0.0, 90.0]), "XYZ")  # left shoulder: upper arm points up
    _, pos = SKELETON.forward_kinematics(local, np.zeros(3))
    upper, fore = np.linalg.norm(offsets[18]), np.linalg.norm(offsets[20])
    np.testing.assert_allclose(pos[18] - pos[16], [0, upper, 0], atol=1e-12)
    # Rz(90)·Ry(−90) maps +X to +Z: the forearm points forward from the raised upper arm.
    np.testing.assert_allclose(pos[20] - pos[18], [0, 0, fore], atol=1e-12)
    glob, _ = SKELETON.forward_kinematics(local, np.zeros(3))
    np.testing.assert_allclose(SKELETON.head_to_pelvis(glob), -(pos[15] - pos[0]), atol=1e-12)


def test_heading_is_defined_looking_up_and_down():
    pitch_down = euler_to_matrix(np.array([30.0, 89.999]), "YX")  # turned 30° left, looking at the floor
    pitch_up = euler_to_matrix(np.array([30.0, -89.999]), "YX")
    assert heading(pitch_down) == pytest.approx(np.deg2rad(30), abs=1e-6)
    assert heading(pitch_up) == pytest.approx(np.deg2rad(30), abs=1e-6)


def synthetic_window(yaw_deg=0.0, shift=(0.0, 0.0), tmp_path=None):
    local, root = random_motion(150, seed=7)
    path = write_bvh(tmp_path / f"w{yaw_deg}.bvh", bvh_text(SKELETON, local, root, fps=60.0, yaw_deg=yaw_deg, shift=shift), compress=False)
    clip = retarget(read_bvh(path), SKELETON)
    rot, pos = resample(clip.local_rot, clip.root_pos, clip.fps, 30.0)
    return rot[:42], pos[:42]


def test_full_pipeline_is_equivariant_to_floor_moves(tmp_path):
    """Turn and shift the capture on the floor: the model's inputs and targets do not change, and
    the pose rebuilt from them moves with the capture."""
    base_rot, base_pos = synthetic_window(0.0, (0.0, 0.0), tmp_path)
    moved_rot, moved_pos = synthetic_window(70.0, (2.5, -1.0), tmp_path)
    cond_a, target_a = window_sample(SKELETON, base_rot, base_pos, 30.0)
    cond_b, target_b = window_sample(SKELETON, moved_rot, moved_pos, 30.0)
    assert cond_a.shape == (41, CONDITION_DIM) and target_a.shape == (41, NUM_JOINTS, 6)
    np.testing.assert_allclose(cond_b, cond_a, atol=1e-5)
    np.testing.assert_allclose(target_b, target_a, atol=1e-5)
    glob, pos = SKELETON.forward_kinematics(moved_rot, moved_pos)
    _, rot_c, _ = condition(glob[:, TRACKED], pos[:, TRACKED], 30.0)
    local, root = pose_from_prediction(SKELETON, target_a, pos[1:, 15], rot_c)
    _, rebuilt = SKELETON.forward_kinematics(local, root)
    np.testing.assert_allclose(rebuilt, pos[1:], atol=1e-5)
    yaw = yaw_rotation(np.deg2rad(70.0))
    _, base_world = SKELETON.forward_kinematics(base_rot, base_pos)
    np.testing.assert_allclose(rebuilt, base_world[1:] @ yaw.T + [2.5, 0, -1.0], atol=1e-5)


def test_canonical_frame_puts_the_last_head_at_the_origin_facing_z():
    fx = json.loads((FIXTURES / "features.json").read_text())
    cond = np.array(fx["condition"])
    head_last = cond[-1, 0:3]
    assert head_last[0] == pytest.approx(0, abs=1e-9) and head_last[2] == pytest.approx(0, abs=1e-9)
    head_rot = np.array(fx["canonical_rot"]) @ np.array(fx["track_rot"])[-1, 0]
    assert heading(head_rot) == pytest.approx(0, abs=1e-9)
    rot_c, trans_c = canonical_frame(np.array(fx["track_rot"])[-1, 0], np.array(fx["track_pos"])[-1, 0])
    np.testing.assert_allclose(rot_c, fx["canonical_rot"], atol=1e-9)
    np.testing.assert_allclose(trans_c, fx["canonical_trans"], atol=1e-9)


def test_a_mirrored_motion_is_the_reflection_of_the_original():
    """On the symmetric skeleton, mirroring a real clip reflects every joint in x = 0 and swaps
    left and right; its rotations stay rotations and mirroring twice gives the clip back."""
    fx = json.loads((FIXTURES / "features.json").read_text())
    sk = Skeleton.load()
    local, root = np.array(fx["local_rot"]), np.array(fx["root_pos"])
    m_local, m_root = sk.mirror(local, root)
    np.testing.assert_allclose(np.linalg.det(m_local), 1.0, atol=1e-6)
    _, pos = sk.forward_kinematics(local, root)
    _, m_pos = sk.forward_kinematics(m_local, m_root)
    left, right = TRACKED[1], TRACKED[2]
    np.testing.assert_allclose(m_pos[..., left, :], pos[..., right, :] * [-1, 1, 1], atol=1e-9)
    np.testing.assert_allclose(m_pos[..., 7, :], pos[..., 8, :] * [-1, 1, 1], atol=1e-9)  # ankles
    back_local, back_root = sk.mirror(m_local, m_root)
    np.testing.assert_allclose(back_local, local, atol=1e-12)
    np.testing.assert_allclose(back_root, root, atol=1e-12)
    lopsided = Skeleton(sk.offsets * [1.1, 1, 1] * (np.arange(NUM_JOINTS) % 2 + 1)[:, None])
    with pytest.raises(ValueError, match="symmetric skeleton"):
        lopsided.mirror(local, root)


def test_the_mirror_images_condition_and_targets_are_the_originals_mirrored():
    """The canonical frame is mirror-equivariant: the mirror image of a real walk (Skeleton.mirror) has the
    condition and targets that mirror_condition and mirror_motion make of the original's, with no tracking;
    mirroring twice gives them back."""
    fx = json.loads((FIXTURES / "features.json").read_text())
    sk = Skeleton.load()
    local, root = np.array(fx["local_rot"]), np.array(fx["root_pos"])
    cond, target = window_sample(sk, local, root, fx["fps"])
    m_cond, m_target = window_sample(sk, *sk.mirror(local, root), fx["fps"])
    flat = target.reshape(-1, NUM_JOINTS * 6)
    assert np.abs(m_cond - cond).max() > 0.1  # a walk is not its own mirror image
    np.testing.assert_allclose(mirror_condition(cond), m_cond, atol=1e-9)
    np.testing.assert_allclose(mirror_motion(flat), m_target.reshape(flat.shape), atol=1e-9)
    np.testing.assert_array_equal(mirror_condition(mirror_condition(cond)), cond)
    np.testing.assert_array_equal(mirror_motion(mirror_motion(flat)), flat)
