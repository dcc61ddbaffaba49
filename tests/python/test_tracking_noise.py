import numpy as np

from bodiffusion.core.rotations import axis_rotation, geodesic_angle
from bodiffusion.data.tracking_noise import GRIP_M, GRIP_RAD, JITTER_M, JITTER_RAD, noisy_tracking


def _tracking(n=400, frames=41):
    """Windows of a head and two hands moving and turning (any motion: the noise is added to it)."""
    t = np.linspace(0, 1, frames)
    pos = np.zeros((n, frames, 3, 3))
    pos[..., 1] = 1.6 - 0.3 * np.arange(3)[None, None, :] / 2
    pos[..., 0] += np.sin(3 * t)[None, :, None] * np.array([0.0, 0.3, -0.3])
    rot = np.broadcast_to(axis_rotation("Y", 2 * t)[None, :, None], (n, frames, 3, 3, 3)).copy()
    return rot, pos


def test_half_the_windows_get_a_grip_and_jitter_of_their_own_and_the_rest_are_left_alone():
    rot, pos = _tracking()
    n_rot, n_pos = noisy_tracking(np.random.default_rng(0), rot, pos)
    changed = np.abs(n_pos - pos).max(axis=(1, 2, 3)) > 0
    assert 0.4 < changed.mean() < 0.6
    np.testing.assert_array_equal(n_pos[~changed], pos[~changed])
    np.testing.assert_array_equal(n_rot[~changed], rot[~changed])
    # Still rotations.
    np.testing.assert_allclose(n_rot @ np.swapaxes(n_rot, -1, -2), np.broadcast_to(np.eye(3), n_rot.shape), atol=1e-9)
    # Each joint's displacement in its own frame (where a grip is constant; the jitter is as isotropic there).
    d = np.einsum("nfjba,nfjb->nfja", rot[changed], (n_pos - pos)[changed])  # (k, F, 3 joints, 3)
    grip = d.mean(axis=1)  # the constant part of each window's offset, per joint
    jitter = d - grip[:, None]
    # The head has no grip; each hand's is constant over its window at about GRIP_M per axis.
    assert np.abs(grip[:, 0]).max() < 5 * JITTER_M[0]
    assert 0.8 * GRIP_M < grip[:, 1:].std() < 1.2 * GRIP_M
    for j in range(3):
        assert 0.9 * JITTER_M[j] < jitter[:, :, j].std() < 1.1 * JITTER_M[j]
    # Turns: the hands' grip of a few degrees, the head's jitter a fraction of one.
    angle = geodesic_angle(rot[changed], n_rot[changed])  # (k, F, 3)
    assert np.median(angle[..., 0]) < 3 * JITTER_RAD[0]
    assert 0.5 * GRIP_RAD < np.median(angle[..., 1:]) < 3 * GRIP_RAD


def test_no_share_changes_nothing_and_the_input_is_never_written():
    rot, pos = _tracking(8)
    keep_rot, keep_pos = rot.copy(), pos.copy()
    n_rot, n_pos = noisy_tracking(np.random.default_rng(1), rot, pos, share=0.0)
    np.testing.assert_array_equal(n_pos, pos)
    np.testing.assert_array_equal(n_rot, rot)
    noisy_tracking(np.random.default_rng(1), rot, pos, share=1.0)
    np.testing.assert_array_equal(rot, keep_rot)
    np.testing.assert_array_equal(pos, keep_pos)
