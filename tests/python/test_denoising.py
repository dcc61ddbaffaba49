"""The denoising curve: does a diffusion model read its noisy input x_t?"""
import numpy as np
import pytest
import torch

from bodiffusion.cli import main
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.data.dataset import WindowCache
from bodiffusion.evaluation.denoising import TIMESTEPS, denoising_curve
from bodiffusion.model.diffusion import GaussianDiffusion
from bodiffusion.synthesis.inference import DiffusionPredictor

from test_train import cache  # noqa: F401 (the module's synthetic cache)


def _predictor(val, net, batch=256):
    return DiffusionPredictor(net, GaussianDiffusion(prediction="x0"), val.window, val.fps, batch=batch)


def test_a_model_that_ignores_x_t_is_flat_and_one_that_reads_it_falls_to_zero(cache):  # noqa: F811
    skeleton = Skeleton.load()
    val = WindowCache(cache / "val.npz", skeleton)
    # x̂0 = 0 (the mean motion) whatever x_t says: the same error at every t.
    flat = denoising_curve(_predictor(val, lambda x, t, c: torch.zeros(*x.shape[:2], 264)), val, skeleton, windows=8)
    assert list(flat["mpjpe_cm_at_t"]) == [str(t) for t in TIMESTEPS] and flat["windows"] == min(8, len(val))
    values = np.array(list(flat["mpjpe_cm_at_t"].values()))
    assert values[0] > 1 and np.allclose(values, values[0])
    # x̂0 = x_t: right where x_t is almost the truth (t = 0), further off the more noise it holds.
    def reads(x, t, c):  # each joint's 6 prediction channels, then its 6 variance ones
        joints = x.reshape(*x.shape[:2], -1, 6)
        return torch.cat([joints, torch.zeros_like(joints)], dim=-1).flatten(-2)
    curve = denoising_curve(_predictor(val, reads), val, skeleton, windows=8)["mpjpe_cm_at_t"]
    assert curve["0"] < values[0] / 5 and curve["0"] < curve["50"] < curve["100"] < curve["200"] < curve["999"], curve
    # One window a call (an int8 graph, as the page runs it) gives the same curve as a batch.
    assert denoising_curve(_predictor(val, reads, batch=1), val, skeleton, windows=8)["mpjpe_cm_at_t"] == \
        pytest.approx(curve, rel=1e-5)


def test_the_command_refuses_a_model_without_a_noisy_input(cache):  # noqa: F811
    with pytest.raises(SystemExit, match="not a diffusion model"):
        main(["denoising", "--model", "standing", "--cache", str(cache)])
