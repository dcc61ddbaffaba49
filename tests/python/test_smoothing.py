import numpy as np
import pytest

from bodiffusion.core.features import tracked_from_pose
from bodiffusion.core.rotations import matrix_to_6d, sixd_to_matrix
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.synthesis.inference import StandingPredictor, synthesize
from bodiffusion.synthesis.smoothing import OneEuro, OneEuroPoseFilter, smooth_sequence

from test_inference_export import standing_walk

FPS = 30.0


def jitter(x):
    return np.abs(x[3:] - 3 * x[2:-1] + 3 * x[1:-2] - x[:-3]).mean()


def test_a_still_pose_passes_unchanged_and_noise_is_cut():
    rng = np.random.default_rng(0)
    pose = rng.normal(size=(22, 6))
    still = np.repeat(pose[None], 60, axis=0)
    assert np.allclose(smooth_sequence(still, FPS), still)
    noisy = still + rng.normal(0, 0.02, still.shape)
    smoothed = smooth_sequence(noisy, FPS)
    assert jitter(smoothed) < 0.3 * jitter(noisy)  # the default 2 Hz cutoff at 30 Hz: 0.20 measured
    assert np.abs(smoothed[30:] - pose).mean() < 0.5 * np.abs(noisy[30:] - pose).mean()


def test_speed_opens_the_filter():
    """A joint that moves fast lags less than with a fixed cutoff (beta 0); a still one is unaffected."""
    t = np.arange(60) / FPS
    moving = np.zeros((60, 22, 6))
    moving[:, 1, 0] = 3 * t  # joint 1 turns steadily, the others stand still
    lag = lambda beta: np.abs(smooth_sequence(moving, FPS, OneEuro(beta=beta))[-1, 1, 0] - moving[-1, 1, 0])  # noqa: E731
    assert lag(2.0) < 0.5 * lag(0.0)
    assert np.all(smooth_sequence(moving, FPS)[:, 0] == 0)


def test_frames_are_numbered_gaps_are_real_time_and_going_back_restarts():
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(2, 22, 6))
    f = OneEuroPoseFilter(FPS)
    f.step(a, 10)
    one = f.step(b, 11)
    f = OneEuroPoseFilter(FPS)
    f.step(a, 10)
    later = f.step(b, 40)  # a second later: the filter follows b more closely
    assert np.abs(later - b).mean() < np.abs(one - b).mean()
    assert np.array_equal(f.step(a, 40), a) and np.array_equal(f.step(b, 3), b)  # no time passed, or back: afresh
    mine = f.step(a, 4)
    mine[:] = 0  # what the caller does with a result is not the filter's state
    assert not np.allclose(f.step(a, 5), 0)


@pytest.mark.parametrize("bad", [dict(min_cutoff=0), dict(d_cutoff=-1), dict(beta=-0.1)])
def test_bad_settings_are_refused(bad):
    with pytest.raises(ValueError, match="1€ filter"):
        OneEuro(**bad)


def test_online_synthesis_smooths_the_rotations_and_keeps_the_head_where_it_is_tracked():
    skeleton = Skeleton.load()
    track_rot, track_pos = tracked_from_pose(skeleton, *standing_walk())
    predictor = StandingPredictor()
    plain, _ = synthesize(predictor, skeleton, track_rot, track_pos, "online")
    local, root = synthesize(predictor, skeleton, track_rot, track_pos, "online", smoothing=OneEuro())
    assert np.allclose(local, sixd_to_matrix(smooth_sequence(matrix_to_6d(plain), FPS)))
    assert not np.allclose(local, plain, atol=1e-3)  # the walk turns: the filter lags it a little
    _, positions = skeleton.forward_kinematics(local, root)
    assert np.allclose(positions[:, 15], track_pos[:, 0], atol=1e-9)  # the head is not lagged
    with pytest.raises(ValueError, match="online"):
        synthesize(predictor, skeleton, track_rot, track_pos, "offline", smoothing=OneEuro())
