import json
from dataclasses import replace

import numpy as np
import pytest

from bodiffusion.core.skeleton import FOOT_JOINTS, Skeleton
from bodiffusion.synthesis.feet import ANKLE_FLOOR, TOE_FLOOR, FootLock, FootSettings, place_feet

from conftest import FIXTURES

SKELETON = Skeleton.load()
FPS = 30.0
LEG_JOINTS = [1, 2, 4, 5, 7, 8]
HELD = FootSettings(follow_s=0.0, warmup_s=0.0)  # an anchor that never creeps, warm-up or not


def real_clip():
    fx = json.loads((FIXTURES / "features.json").read_text())
    return np.array(fx["local_rot"]), np.array(fx["root_pos"])


def standing(frames: int, height: float = 0.975) -> tuple[np.ndarray, np.ndarray]:
    """A T-pose standing at `height` (its ankles 6.7 cm above the floor, toes 2.2 cm)."""
    return np.broadcast_to(np.eye(3), (frames, 22, 3, 3)).copy(), np.tile([0.0, height, 0.0], (frames, 1))


def positions(local, root):
    return SKELETON.forward_kinematics(local, root)[1]


def test_a_planted_foot_holds_while_the_body_slides_and_lets_go_without_a_jump():
    frames = 60
    local, root = standing(frames)
    root[:, 0] = np.linspace(0.0, 0.15, frames)  # the model's body slides 15 cm sideways, feet along
    contact = np.zeros((frames, 4))
    contact[:40, [0, 2]] = 1.0  # the left foot planted for 40 frames, then lifted
    held = positions(place_feet(SKELETON, local, root, contact, FPS, HELD), root)[:, 7]
    assert np.linalg.norm(held[:40, [0, 2]] - held[0, [0, 2]], axis=-1).max() < 0.01  # held within 1 cm
    out = place_feet(SKELETON, local, root, contact, FPS)  # by default the anchor creeps after the pose's ankle
    p = positions(out, root)
    left = p[:, 7]
    assert np.linalg.norm(left[39, [0, 2]] - left[0, [0, 2]]) < 0.5 * 0.099  # half of the 9.9 cm the pose's own went
    step = np.linalg.norm(np.diff(left, axis=0), axis=-1)
    own = np.linalg.norm(np.diff(positions(local, root)[:, 7], axis=0), axis=-1).max()
    assert step.max() < own + 0.15 / (0.2 * FPS) + 1e-6  # eased back over 0.2 s: no jump
    assert np.allclose(p[-1, 7], positions(local, root)[-1, 7], atol=1e-6)  # back on the pose's own ankle
    assert np.allclose(out[:, 8], local[:, 8]) and np.allclose(out[:, 5], local[:, 5])  # the right leg untouched
    untouched = [j for j in range(22) if j not in LEG_JOINTS]
    assert np.allclose(out[:, untouched], local[:, untouched])


def test_a_stance_guessed_at_a_stream_s_start_follows_the_pose_then_is_held():
    # The body models' first poses are a guess (their window is padding): the pose's left foot goes 15 cm
    # sideways over its first 0.5 s and stays there, planted throughout.
    frames = int(4 * FPS)
    local, root = standing(frames)
    root[:, 0] = 0.15 * np.clip(np.arange(frames) / (0.5 * FPS), 0.0, 1.0)
    planted = np.tile([1.0, 0.0, 1.0, 0.0], (frames, 1))
    own = positions(local, root)[:, 7]
    s = FootSettings()
    start = int(np.ceil(s.warmup_s * FPS))  # the warm-up's frames
    warm = positions(place_feet(SKELETON, local, root, planted, FPS), root)[:, 7]
    cold = positions(place_feet(SKELETON, local, root, planted, FPS, FootSettings(warmup_s=0.0)), root)[:, 7]
    off = lambda p, f: float(np.linalg.norm(p[f, [0, 2]] - own[f, [0, 2]]))  # noqa: E731
    expected = 0.15 * np.exp(-(s.warmup_s - 0.5) / s.warmup_follow_s)  # followed over warmup_follow_s, not follow_s …
    assert off(warm, start - 1) < expected + 0.01 and off(cold, start - 1) > 0.12  # (10 s: 0.133)
    moved = np.linalg.norm(np.diff(warm[start:, [0, 2]], axis=0), axis=-1).max() * FPS
    assert moved < off(warm, start) / s.follow_s + 1e-3  # … then held, creeping over follow_s


def test_a_long_plant_creeps_to_the_pose_s_own_height_so_that_the_knee_is_not_left_bent():
    frames = int(60 * FPS)  # a minute standing, a foot planted throughout
    local, root = standing(frames, 0.975 + 0.03)
    bend = np.deg2rad(10.0)  # the left knee a little bent, as a standing leg is (a straight one is at the IK's limit)
    local[:, 4] = [[1, 0, 0], [0, np.cos(bend), -np.sin(bend)], [0, np.sin(bend), np.cos(bend)]]
    root[1:, 1] -= 0.02  # then the pelvis 2 cm lower, the leg as it was: the pose's own ankle 2 cm lower
    planted = np.tile([1.0, 0.0, 1.0, 0.0], (frames, 1))
    p, own = positions(place_feet(SKELETON, local, root, planted, FPS), root), positions(local, root)
    assert p[2, 7, 1] == pytest.approx(own[0, 7, 1], abs=0.002)  # held where it was put down at first
    assert np.linalg.norm(p[2, 4] - own[2, 4]) > 0.05  # so the knee bends to keep it there
    assert p[-1, 7, 1] == pytest.approx(own[-1, 7, 1], abs=5e-4)  # then its height follows the pose's own
    assert 0.06 < own[-1, 7, 1] < 0.11 and np.linalg.norm(p[-1, 4] - own[-1, 4]) < 0.005  # and the knee is the pose's again


def test_a_nearly_straight_leg_bent_sideways_bends_further_about_its_knee_s_hinge():
    frames = 20
    local, root = standing(frames, 0.975 + 0.03)
    side = np.deg2rad(3.0)  # the left knee 3° off straight, sideways (as a standing model's often is)
    local[:, 4] = [[np.cos(side), -np.sin(side), 0], [np.sin(side), np.cos(side), 0], [0, 0, 1]]
    root[1:, 1] -= 0.04  # the pelvis 4 cm lower, the foot planted: the knee must bend
    planted = np.tile([1.0, 0.0, 1.0, 0.0], (frames, 1))
    p, own = positions(place_feet(SKELETON, local, root, planted, FPS, HELD), root), positions(local, root)
    moved = p[-1, 4] - own[-1, 4]
    # A leg bent about its hinge (-x in the knee's frame) brings its knee forward (+z), not out to the side.
    assert moved[2] > 0.05 and abs(moved[0]) < 0.25 * moved[2]


def test_a_foot_reaching_the_floor_changes_its_leg_only_as_much_as_its_height():
    """The floor's IK keeps the knee's plane: a leg whose ankle is a hair under the floor is the one a hair
    above it (turning the plane to the hinge there made the page's pose differ from Node's by 1.6e-3)."""
    local, root = standing(1)
    side = np.deg2rad(8.0)  # bent sideways, and far enough from straight to be clear of REACH_MARGIN
    local[:, 4] = [[np.cos(side), -np.sin(side), 0], [np.sin(side), np.cos(side), 0], [0, 0, 1]]
    root[:, 1] += ANKLE_FLOOR - positions(local, root)[0, 7, 1]  # the left ankle exactly on ANKLE_FLOOR
    over, under = (place_feet(SKELETON, local, root + [0.0, d, 0.0], None, FPS) for d in (1e-9, -1e-9))
    assert np.abs(over - under).max() < 1e-6


def test_a_planted_foot_keeps_its_turn_so_that_its_toe_does_not_pivot():
    frames = 30
    local, root = standing(frames)
    yaw = np.deg2rad(np.linspace(0.0, 40.0, frames))  # the pose's left foot turns 40° about its planted ankle
    local[:, 7] = np.stack([[[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]] for a in yaw])
    planted = np.tile([1.0, 0.0, 1.0, 0.0], (frames, 1))
    held = positions(place_feet(SKELETON, local, root, planted, FPS, HELD), root)[:, 10]
    free = positions(place_feet(SKELETON, local, root, np.zeros((frames, 4)), FPS), root)[:, 10]
    assert np.linalg.norm(free[-1, [0, 2]] - free[0, [0, 2]]) > 0.05  # the pose's own toe swings round
    assert np.linalg.norm(held[:, [0, 2]] - held[0, [0, 2]], axis=-1).max() < 0.005  # the planted one stays


def test_a_crouch_never_puts_a_foot_joint_under_the_floor():
    frames = 40
    local, root = standing(frames)
    root[:, 1] = np.concatenate([np.full(10, 0.975), np.linspace(0.975, 0.575, 10), np.full(20, 0.575)])  # a 40 cm drop, legs straight
    for contact in (None, np.ones((frames, 4))):
        out = place_feet(SKELETON, local, root, contact, FPS)
        p = positions(out, root)
        assert p[:, FOOT_JOINTS, 1].min() >= TOE_FLOOR - 1e-9
        assert p[:, [7, 8], 1].min() >= ANKLE_FLOOR - 1e-9
        # The legs bent: thigh and shin keep their lengths (rigid FK), the ankles came up to the floor.
        assert p[-1, 7, 1] == pytest.approx(ANKLE_FLOOR, abs=0.02)


def test_a_planted_foot_the_pose_has_moved_away_is_pulled_along_on_its_leash():
    frames = 30
    local, root = standing(frames)
    swing = np.deg2rad(np.linspace(0.0, 25.0, frames))  # the pose's left leg swings forward 36 cm while "planted"
    local[:, 1] = np.stack([[[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]] for a in swing])
    planted = np.tile([1.0, 0.0, 1.0, 0.0], (frames, 1))
    own = positions(local, root)[:, 7]
    assert np.linalg.norm(own[-1, [0, 2]] - own[0, [0, 2]]) > 0.3
    leashed = positions(place_feet(SKELETON, local, root, planted, FPS, HELD), root)[:, 7]
    behind = np.linalg.norm(leashed[:, [0, 2]] - own[:, [0, 2]], axis=-1)
    # (within 1 cm: the straight leg falls just short of its anchor)
    assert behind.max() <= FootSettings().leash_m + 0.01 and behind[-1] == pytest.approx(FootSettings().leash_m, abs=0.01)
    held = positions(place_feet(SKELETON, local, root, planted, FPS, replace(HELD, leash_m=1.0)), root)[:, 7]
    assert np.linalg.norm(held[:, [0, 2]] - held[0, [0, 2]], axis=-1).max() < 0.01  # a long leash holds it


def test_a_lock_out_of_reach_is_pulled_along_rather_than_stretching_the_leg():
    frames = 30
    local, root = standing(frames)
    root[:, 0] = np.linspace(0.0, 1.2, frames)  # the body walks off 1.2 m while the estimate says planted
    out = place_feet(SKELETON, local, root, np.ones((frames, 4)), FPS)
    p = positions(out, root)
    reach = np.linalg.norm(p[:, 7] - p[:, 1], axis=-1)
    assert reach.max() <= np.linalg.norm(SKELETON.offsets[4]) + np.linalg.norm(SKELETON.offsets[7]) + 1e-6
    assert np.linalg.norm(p[-1, 7, [0, 2]] - p[0, 7, [0, 2]]) > 0.5  # it followed the body


def test_a_pose_with_its_feet_on_the_floor_and_no_contact_is_left_as_it_is():
    local, root = real_clip()
    root = root - np.array([0.0, positions(local, root)[:, FOOT_JOINTS, 1].min() - ANKLE_FLOOR, 0.0])  # every foot joint above the floors
    out = place_feet(SKELETON, local, root, np.zeros((len(local), 4)), FPS)
    assert np.abs(out - local).max() < 1e-9


def test_a_toe_under_the_floor_is_pitched_up_about_the_ankle():
    local, root = standing(1)
    pitch = np.array([[1.0, 0, 0], [0, np.cos(0.6), -np.sin(0.6)], [0, np.sin(0.6), np.cos(0.6)]])
    local[0, 7] = pitch  # toe pointing down into the floor
    out = FootLock(SKELETON).step(local[0], root[0], None, 1 / FPS)
    p, before = positions(out, root[0]), positions(local[0], root[0])
    assert before[10, 1] < 0 and p[10, 1] == pytest.approx(TOE_FLOOR, abs=1e-9)
    assert np.allclose(p[7], before[7]) and np.linalg.norm(p[10] - p[7]) == pytest.approx(np.linalg.norm(before[10] - before[7]))


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="release_below"):
        FootSettings(plant_above=0.3, release_below=0.6)
