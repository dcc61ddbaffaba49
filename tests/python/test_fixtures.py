"""The shared test vectors are what the Python code computes now (vitest checks the TypeScript)."""
import json
from dataclasses import asdict

import numpy as np

from bodiffusion.browser.fixtures import FIXTURE_ONE_EURO, feature_vectors
from bodiffusion.core.features import condition, window_sample
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.model.noise import frame_noise
from bodiffusion.synthesis.smoothing import OneEuro, OneEuroPoseFilter

from conftest import FIXTURES, MOCAP, needs_mocap

SKELETON = Skeleton.load()


def load(name):
    return json.loads((FIXTURES / name).read_text())


def test_fk_vectors_match_the_shipped_skeleton():
    fx = load("fk.json")
    np.testing.assert_allclose(fx["offsets"], SKELETON.offsets, atol=1e-9,
                               err_msg="skeleton.json changed: run `bodiffusion fixtures` again")
    for pose in fx["poses"]:
        glob_r, glob_p = SKELETON.forward_kinematics(np.array(pose["local_rot"]), np.array(pose["root_pos"]))
        np.testing.assert_allclose(glob_r, pose["global_rot"], atol=1e-8)
        np.testing.assert_allclose(glob_p, pose["global_pos"], atol=1e-8)
        np.testing.assert_allclose(SKELETON.head_to_pelvis(glob_r), pose["head_to_pelvis"], atol=1e-8)


def test_feature_vectors_match():
    fx = load("features.json")
    local, root = np.array(fx["local_rot"]), np.array(fx["root_pos"])
    cond, target = window_sample(SKELETON, local, root, fx["fps"])
    # The fixture's poses are rounded to 1e-9; velocities multiply that by the frame rate.
    np.testing.assert_allclose(cond, fx["condition"], atol=1e-6)
    np.testing.assert_allclose(target, fx["target"], atol=1e-8)
    m_cond, m_target = window_sample(SKELETON, *SKELETON.mirror(local, root), fx["fps"])
    np.testing.assert_allclose(m_cond, fx["mirror_condition"], atol=1e-6)
    np.testing.assert_allclose(m_target, fx["mirror_target"], atol=1e-8)
    cond2, rot_c, trans_c = condition(np.array(fx["track_rot"]), np.array(fx["track_pos"]), fx["fps"])
    np.testing.assert_allclose(cond2, fx["condition"], atol=1e-6)
    np.testing.assert_allclose(rot_c, fx["canonical_rot"], atol=1e-8)
    np.testing.assert_allclose(trans_c, fx["canonical_trans"], atol=1e-8)


def test_frame_noise_vectors_match():
    fx = load("sampler.json")["frame_noise"]
    values = frame_noise(fx["seed"], np.array(fx["frames"]), fx["draws"], sample=fx["sample"]).numpy()
    np.testing.assert_allclose(values, fx["values"], atol=1e-8)


@needs_mocap
def test_feature_fixture_is_what_the_pipeline_makes_from_the_real_clip():
    fresh = feature_vectors(MOCAP, SKELETON)
    np.testing.assert_allclose(fresh["condition"], load("features.json")["condition"], atol=1e-7)


def test_noise_number_vectors_match():
    import onnxruntime as ort

    from bodiffusion.browser.fixtures import FIXTURE_FPS, FIXTURE_WINDOW, noise_number_vectors
    from bodiffusion.synthesis.inference import RegressionPredictor

    fx = load("synthesis.json")
    session = ort.InferenceSession(str(FIXTURES / fx["model"]), providers=["CPUExecutionProvider"])
    tracking = load("features.json")
    fresh = noise_number_vectors(RegressionPredictor(session, FIXTURE_WINDOW, FIXTURE_FPS), SKELETON,
                                 np.array(tracking["track_rot"]), np.array(tracking["track_pos"]))
    assert fresh == fx["noise_numbers"], "synthesis numbers its windows' noise otherwise: run `bodiffusion fixtures` again"
    assert set(fx["noise_numbers"]["offline_fixed"]["numbers"]) == {0}  # one noise pose for every frame (constant)


def test_one_euro_vectors_match():
    fx = load("synthesis.json")["one_euro"]
    # vitest holds the page's settings to these: a fixture written before a change of them is stale
    assert fx["settings"] == asdict(FIXTURE_ONE_EURO), "run `bodiffusion fixtures` again"
    assert fx["defaults"] == asdict(OneEuro()), "run `bodiffusion fixtures` again"
    f = OneEuroPoseFilter(fx["fps"], FIXTURE_ONE_EURO)
    out = [f.step(pose, frame) for pose, frame in zip(fx["input"], fx["frames"])]
    np.testing.assert_allclose(out, fx["output"], atol=1e-8)


def test_feet_vectors_match():
    from bodiffusion.synthesis import feet
    fx = load("feet.json")
    # vitest holds the page's settings and floors to these: a fixture written before a change of them is stale
    assert fx["settings"] == asdict(feet.FootSettings()), "run `bodiffusion fixtures` again"
    assert fx["constants"] == {k: getattr(feet, k) for k in fx["constants"]}, "run `bodiffusion fixtures` again"
    lock = feet.FootLock(SKELETON, feet.FootSettings(**fx["lock_settings"]))
    out = [lock.step(np.array(r), np.array(p), None if i == fx["no_contact_frame"] else np.array(c), dt)
           for i, (r, p, c, dt) in enumerate(zip(fx["local_rot"], fx["root_pos"], fx["contact"], fx["dt"]))]
    np.testing.assert_allclose(out, fx["output"], atol=1e-8)
    _, pos = SKELETON.forward_kinematics(np.array(out), np.array(fx["root_pos"]))
    assert pos[:, [7, 8], 1].min() >= feet.ANKLE_FLOOR - 1e-6  # the vectors hold what the stage promises (to their rounding)
