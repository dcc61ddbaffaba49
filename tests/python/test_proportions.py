import json

import numpy as np
import pytest

from bodiffusion.core.features import tracked_from_pose
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.data.proportions import (AUGMENT_RANGE, PARTS, calibrated_tracking, proportioned, random_scales,
                                          standing_head_height)
from bodiffusion.evaluation.proportions import VARIANTS

from conftest import FIXTURES

SKELETON = Skeleton.load()


def real_clip():
    fx = json.loads((FIXTURES / "features.json").read_text())
    return np.array(fx["local_rot"]), np.array(fx["root_pos"])


def test_our_own_body_gives_our_own_tracking_and_path():
    local, root = real_clip()
    track_rot, track_pos, path = calibrated_tracking(SKELETON, proportioned(SKELETON, {}), local, root)
    ours = tracked_from_pose(SKELETON, local, root)
    assert np.allclose(track_rot, ours[0]) and np.allclose(track_pos, ours[1]) and np.allclose(path, root)


def test_a_longer_legged_body_is_taller_and_its_calibrated_head_stands_at_ours():
    body = proportioned(SKELETON, {"legs": 1.07})
    legs = np.linalg.norm(SKELETON.offsets[4]) + np.linalg.norm(SKELETON.offsets[7])
    assert standing_head_height(body) == pytest.approx(standing_head_height(SKELETON) + 0.07 * legs)
    rest = np.broadcast_to(np.eye(3), (1, 22, 3, 3))
    standing = np.array([[0.0, 0.0, 0.0]])
    _, pos = SKELETON.forward_kinematics(rest, standing)
    standing = standing - [0.0, pos[0, :, 1].min(), 0.0]  # our body on the floor
    _, head, path = calibrated_tracking(SKELETON, body, rest, standing)
    # The longer-legged body's root stands higher by the legs' ratio; calibrated, its head is at ours.
    assert head[0, 0, 1] == pytest.approx(standing_head_height(SKELETON), abs=0.03)
    assert np.allclose(path[:, [0, 2]], 0)
    # Only the named bones changed.
    changed = np.nonzero(np.any(body.offsets != SKELETON.offsets, axis=-1))[0].tolist()
    assert changed == list(PARTS["legs"])


def test_a_body_per_motion_and_the_augmentation_draws_within_the_ranges():
    local, root = real_clip()
    scales = random_scales(np.random.default_rng(0), 6)
    for part, r in AUGMENT_RANGE.items():
        assert np.all(np.abs(scales[part] - 1) <= r)
    bodies = proportioned(SKELETON, scales)
    batch = np.broadcast_to(local, (6,) + local.shape), np.broadcast_to(root, (6,) + root.shape)
    _, track_pos, _ = calibrated_tracking(SKELETON, bodies, *batch)
    one = calibrated_tracking(SKELETON, proportioned(SKELETON, {k: v[2] for k, v in scales.items()}), local, root)[1]
    assert np.allclose(track_pos[2], one)


def test_every_variant_names_known_parts():
    for scales in VARIANTS.values():
        proportioned(SKELETON, scales)
    with pytest.raises(ValueError, match="unknown body part"):
        proportioned(SKELETON, {"tail": 1.1})
