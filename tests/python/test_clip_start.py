import numpy as np

from bodiffusion.core.features import tracked_from_pose, window_sample
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.data.clip_start import as_clip_starts
from bodiffusion.synthesis.inference import _front_padded, _window_conditions

from synthetic import random_motion

W = 41


def _held(padded_root, root):
    """How many frames a window holds before its first own frame (the first one left as it was)."""
    return int(np.argmax(np.all(padded_root == root, axis=-1)))


def test_a_padded_window_is_what_online_inference_reads_at_that_frame_of_a_clip_starting_there():
    skeleton = Skeleton.load()
    rot, root = random_motion(120, seed=3)
    windows = np.arange(0, 60, 7)  # cache windows of W + 1 frames starting here
    w_rot = np.stack([rot[s:s + W + 1] for s in windows])
    w_root = np.stack([root[s:s + W + 1] for s in windows])
    p_rot, p_root = as_clip_starts(np.random.default_rng(0), w_rot, w_root, share=1.0)
    cond, _ = window_sample(skeleton, p_rot, p_root, 30.0)
    for k, s in enumerate(windows):
        held = _held(p_root[k], w_root[k])
        assert 1 <= held <= W
        np.testing.assert_array_equal(p_rot[k, :held], np.broadcast_to(w_rot[k, held], p_rot[k, :held].shape))
        np.testing.assert_array_equal(p_rot[k, held:], w_rot[k, held:])
        # A clip that begins at the window's frame `held`: online, its frame W − held is read from this window.
        track_rot, track_pos = tracked_from_pose(skeleton, rot[s + held:], root[s + held:])
        t_rot, t_pos, pad = _front_padded(track_rot, track_pos, W)
        online, _ = _window_conditions(t_rot, t_pos, 30.0, np.array([W - held + pad]), W)
        np.testing.assert_allclose(cond[k], online[0], atol=1e-9)


def test_the_share_is_kept_the_held_frames_span_the_window_and_the_input_is_never_written():
    rot, root = random_motion(W + 1, seed=4)
    w_rot, w_root = np.repeat(rot[None], 2000, axis=0), np.repeat(root[None], 2000, axis=0)
    keep = w_root.copy()
    p_rot, p_root = as_clip_starts(np.random.default_rng(1), w_rot, w_root, share=0.25)
    np.testing.assert_array_equal(w_root, keep)
    changed = np.any(p_root != w_root, axis=(1, 2))
    assert 0.22 < changed.mean() < 0.28
    np.testing.assert_array_equal(p_rot[~changed], w_rot[~changed])
    np.testing.assert_array_equal(p_rot[:, -1], w_rot[:, -1])  # the newest frame is always the motion's own
    held = np.array([_held(p_root[k], w_root[k]) for k in np.flatnonzero(changed)])
    # every count 1 … W occurs (W: the clip's very first frame, where nothing has moved yet)
    np.testing.assert_array_equal(np.unique(held), np.arange(1, W + 1))
    a, b = as_clip_starts(np.random.default_rng(1), w_rot, w_root, share=0.0)
    np.testing.assert_array_equal(a, w_rot)
    np.testing.assert_array_equal(b, w_root)
