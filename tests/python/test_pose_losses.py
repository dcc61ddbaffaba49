"""The geometric losses on x̂0: forward kinematics in torch equal to the skeleton's own (numpy)."""
import numpy as np
import torch

from bodiffusion.core.rotations import matrix_to_6d, sixd_to_matrix
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.model.pose_losses import PoseLosses, sixd_to_matrix_torch


def random_motion(rng, shape):
    six = rng.normal(0, 1, shape + (22, 6))
    return matrix_to_6d(sixd_to_matrix(six))


def test_torch_6d_and_forward_kinematics_match_numpy():
    rng = np.random.default_rng(4)
    skeleton = Skeleton.load()
    six = rng.normal(0, 1, (3, 7, 22, 6))
    assert np.allclose(sixd_to_matrix_torch(torch.from_numpy(six)).numpy(), sixd_to_matrix(six), atol=1e-10)
    motion = random_motion(rng, (3, 7))
    got = PoseLosses(skeleton, 30.0).head_relative_positions(torch.from_numpy(motion.reshape(3, 7, 132)).float())
    _, pos = skeleton.forward_kinematics(sixd_to_matrix(motion), np.zeros((3, 7, 3)))
    assert np.allclose(got.numpy(), pos - pos[..., 15:16, :], atol=1e-5)


def test_losses_are_zero_for_the_truth_and_measure_positions_and_speeds():
    rng = np.random.default_rng(5)
    losses = PoseLosses(Skeleton.load(), 30.0)
    target = torch.from_numpy(random_motion(rng, (2, 9)).reshape(2, 9, 132)).float()
    same = losses(target, target)
    assert same["pos"].max() < 1e-12 and same["vel"].max() < 1e-12
    moved = target.clone()
    moved[:, 4] = torch.from_numpy(random_motion(rng, (2,)).reshape(2, 132)).float()  # one frame wrong
    off = losses(moved, target)
    assert torch.all(off["pos"] > 1e-4) and torch.all(off["vel"] > 30 ** 2 * off["pos"])  # a jump is fast
