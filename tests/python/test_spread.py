"""The spread measurement behind the page's spread view: spread, rank correlations, the report."""
import numpy as np
import pytest
import torch

from bodiffusion.cli import main
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.data.dataset import WindowCache
from bodiffusion.evaluation.spread import rank_correlation, spread_report
from bodiffusion.model.diffusion import GaussianDiffusion
from bodiffusion.model.train import train
from bodiffusion.synthesis.inference import DiffusionPredictor, StandingPredictor, load_predictor

from test_train import cache, config  # noqa: F401 (the module's synthetic cache)


def test_rank_correlation_is_spearmans():
    a = np.array([0.1, 0.5, 0.2, 0.9])
    assert rank_correlation(a, a ** 3) == pytest.approx(1.0)
    assert rank_correlation(a, -a) == pytest.approx(-1.0)
    assert rank_correlation(np.array([1.0, 2.0, 3.0, 4.0]), np.array([1.0, 3.0, 2.0, 4.0])) == pytest.approx(0.8)
    assert rank_correlation(np.zeros(4), a) is None


def test_samples_that_coincide_have_no_spread_and_a_sampling_model_has_some(cache, tmp_path):  # noqa: F811
    skeleton = Skeleton.load()
    val = WindowCache(cache / "val.npz", skeleton)
    train(config(cache, tmp_path / "eps", max_steps=2))
    sampling = load_predictor(str(tmp_path / "eps/checkpoint.safetensors"), steps=3)
    report = spread_report(StandingPredictor(), sampling, val, skeleton, windows=16, samples=3)
    assert report["windows"] == min(16, len(val)) and report["samples"] == 3 and report["steps"] == 3
    assert report["spread_cm"]["all"] > 0 and np.isfinite(report["rank_correlation"]["windows"])
    assert report["shown_mpjpe_cm"] > 0 and set(report["per_source"]) <= {"cmu"}
    # An x̂0-model that ignores x_t: every sample is the same motion, so nothing spreads.
    constant = DiffusionPredictor(lambda x, t, c: torch.zeros(x.shape[0], x.shape[1], 264),
                                  GaussianDiffusion(prediction="x0"), val.window, val.fps, steps=3)
    still = spread_report(StandingPredictor(), constant, val, skeleton, windows=8)
    assert still["spread_cm"]["all"] == 0 and still["rank_correlation"] == \
        {"joint_frames": None, "within_joint": None, "windows": None}
    with pytest.raises(ValueError, match="at least 2 samples"):
        spread_report(StandingPredictor(), sampling, val, skeleton, samples=1)


def test_the_command_refuses_a_model_without_samples(cache, tmp_path):  # noqa: F811
    with pytest.raises(SystemExit, match="not a diffusion model"):
        main(["spread", "--model", "standing", "--spread-model", "standing", "--cache", str(cache)])
