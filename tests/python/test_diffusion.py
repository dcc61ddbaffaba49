import numpy as np
import pytest
import torch

from bodiffusion.model.diffusion import CLIP_DEVIATIONS, GaussianDiffusion, ddim_timesteps, split_output

EPS_CLIP = CLIP_DEVIATIONS["epsilon"]
from bodiffusion.model.dit import MODEL_CONFIGS, OUT_CHANNELS, BoDiffusionDiT, parameter_count

DIFFUSION = GaussianDiffusion()


def oracle(x0: torch.Tensor, diffusion: GaussianDiffusion = DIFFUSION):
    """A denoiser that knows the answer: returns the exact ε of x_t for the clean x0."""
    ac = torch.tensor(diffusion.alphas_cumprod, dtype=torch.float64)
    x0 = diffusion.normalize(x0)

    def model(x, t, cond):
        a = ac[t.long()].reshape(-1, 1, 1)
        eps = (x.double() - a.sqrt() * x0.double()) / (1 - a).sqrt()
        out = torch.zeros(*x.shape[:2], 22, OUT_CHANNELS, dtype=torch.float64)
        out[..., :6] = eps.reshape(*x.shape[:2], 22, 6)
        return out.reshape(*x.shape[:2], -1).float()
    return model


@pytest.mark.parametrize("steps, eta", [(1, 0.0), (5, 0.0), (50, 0.0), (20, 1.0)])
def test_ddim_with_the_true_noise_recovers_the_clean_motion(steps, eta):
    x0 = torch.rand(3, 41, 132) * 1.6 - 0.8
    out = DIFFUSION.ddim_sample(oracle(x0), torch.zeros(3, 41, 54), steps, eta, generator=torch.Generator().manual_seed(1))
    assert torch.allclose(out, x0, atol=1e-4)


def test_the_standardised_diffusion_returns_raw_motion_and_clips_in_deviations():
    channels = torch.arange(132.0)
    mean, std = 0.3 * torch.sin(channels), 0.05 + 0.1 * (1 + torch.cos(channels))
    diffusion = GaussianDiffusion(data_mean=mean, data_std=std)
    x0 = mean + std * (torch.rand(2, 41, 132) * 4 - 2)  # motion within two deviations
    assert torch.allclose(diffusion.denormalize(diffusion.normalize(x0)), x0, atol=1e-6)
    out = diffusion.ddim_sample(oracle(x0, diffusion), torch.zeros(2, 41, 54), 10, generator=torch.Generator().manual_seed(3))
    assert torch.allclose(out, x0, atol=1e-4)
    far = diffusion.ddim_sample(oracle(x0 * 40, diffusion), torch.zeros(2, 41, 54), 5, generator=torch.Generator().manual_seed(3))
    # x̂0 clipped to ±8 deviations of each channel, and reaching that bound
    assert torch.allclose(far, torch.minimum(x0 * 40, mean + EPS_CLIP * std).maximum(mean - EPS_CLIP * std), atol=1e-4)
    assert bool((far.sub(mean + EPS_CLIP * std).abs() < 1e-4).any())


def test_an_x0_model_is_sampled_unclipped():
    """A body lying on the floor is far from the training mean: an x̂0-model's estimate is used as it is."""
    channels = torch.arange(132.0)
    mean, std = 0.3 * torch.sin(channels), 0.05 + 0.1 * (1 + torch.cos(channels))
    diffusion = GaussianDiffusion(data_mean=mean, data_std=std, prediction="x0")
    far = mean + 20 * std * torch.sign(torch.randn(1, 41, 132))  # 20 deviations out

    def knows(x, t, cond):
        out = torch.zeros(*x.shape[:2], 22, OUT_CHANNELS)
        out[..., :6] = diffusion.normalize(far).reshape(*x.shape[:2], 22, 6)
        return out.reshape(*x.shape[:2], -1)
    assert torch.allclose(diffusion.ddim_sample(knows, torch.zeros(1, 41, 54), 5, noise=torch.randn(1, 41, 132)), far, atol=1e-4)
    assert diffusion.schedule()["clip_x0_deviations"] is None and DIFFUSION.schedule()["clip_x0_deviations"] == EPS_CLIP


def test_a_standardisation_must_fit_the_motion():
    with pytest.raises(ValueError, match="132"):
        GaussianDiffusion(data_mean=torch.zeros(131), data_std=torch.ones(131))
    with pytest.raises(ValueError, match="positive"):
        GaussianDiffusion(data_mean=torch.zeros(132), data_std=torch.zeros(132))


def test_ddim_is_deterministic_at_eta_zero():
    model = BoDiffusionDiT(MODEL_CONFIGS["tiny"])
    for p in model.parameters():
        p.data.normal_(0, 0.05)
    cond, noise = torch.randn(2, 41, 54), torch.randn(2, 41, 132)
    a = DIFFUSION.ddim_sample(model, cond, 10, 0.0, noise=noise.clone())
    b = DIFFUSION.ddim_sample(model, cond, 10, 0.0, noise=noise.clone())
    assert torch.equal(a, b) and a.abs().max() <= EPS_CLIP + 1e-6  # identity standardisation


def test_respaced_timesteps():
    ts = ddim_timesteps(5)
    assert ts.tolist() == [0, 250, 500, 749, 999]
    assert len(ddim_timesteps(50)) == 50 and len(ddim_timesteps(1000)) == 1000
    assert ddim_timesteps(1).tolist() == [999]  # from pure noise: the top step, not t = 0
    with pytest.raises(ValueError):
        ddim_timesteps(0)


def test_losses_of_a_zero_model():
    model = BoDiffusionDiT(MODEL_CONFIGS["tiny"])  # adaLN-Zero: outputs exactly 0 at init
    x0 = torch.rand(64, 41, 132) * 2 - 1
    t = torch.arange(64) * 15 + 1
    losses = DIFFUSION.training_losses(model, x0, torch.randn(64, 41, 54), t)
    assert losses["mse"].mean().item() == pytest.approx(1.0, abs=0.02)  # predicting ε = 0 costs E[ε²]
    assert torch.all(losses["vb"] >= 0)  # a KL for t > 0
    assert torch.allclose(losses["loss"], losses["mse"] + losses["vb"])


def test_vlb_trains_only_the_variance():
    model = BoDiffusionDiT(MODEL_CONFIGS["tiny"])
    for p in model.parameters():
        p.data.normal_(0, 0.05)
    x0, cond, t = torch.rand(8, 41, 132), torch.randn(8, 41, 54), torch.full((8,), 300)
    DIFFUSION.training_losses(model, x0, cond, t)["vb"].sum().backward()
    grad = model.final_layer.linear.weight.grad.reshape(22, OUT_CHANNELS, -1)
    assert grad[:, :6].abs().max() == 0 and grad[:, 6:].abs().max() > 0


def test_model_sizes_and_output():
    # 12 blocks × 384 is DiT-S's shape (33M there); the ≈22M quoted for the paper is what 8 × 384 gives.
    assert 32e6 < parameter_count(BoDiffusionDiT(MODEL_CONFIGS["paper"])) < 34e6
    model = BoDiffusionDiT(MODEL_CONFIGS["tiny"])
    out = model(torch.randn(2, 41, 132), torch.tensor([3.0, 700.0]), torch.randn(2, 41, 54))
    assert out.shape == (2, 41, 22 * 12) and out.abs().max() == 0  # adaLN-Zero start
    eps, v = split_output(out)
    assert eps.shape == v.shape == (2, 41, 132)


def test_dropout_perturbs_training_forwards_only_and_keeps_the_checkpoints_keys():
    """TrainConfig.dropout: a regulariser of the blocks' residual branches while training; in eval mode (validation,
    export) the model is the dropout-free one with the same weights, whose checkpoints it reads and writes."""
    torch.manual_seed(0)
    plain, dropped = BoDiffusionDiT(MODEL_CONFIGS["tiny"]), BoDiffusionDiT(MODEL_CONFIGS["tiny"], dropout=0.1)
    for p in plain.parameters():  # away from adaLN-Zero's start, where every residual branch is gated off
        torch.nn.init.normal_(p, std=0.1)
    dropped.load_state_dict(plain.state_dict())  # strict: the same keys, or it raises
    args = (torch.randn(2, 41, 132), torch.tensor([3.0, 700.0]), torch.randn(2, 41, 54))
    with torch.no_grad():
        assert torch.allclose(dropped.eval()(*args), plain.eval()(*args), atol=1e-6)
        dropped.train()
        first, second = dropped(*args), dropped(*args)
    assert (first - second).abs().max() > 1e-3 and torch.isfinite(first).all()


def test_frames_are_told_apart():
    """The temporal encoding: the same tokens in another order give another output."""
    model = BoDiffusionDiT(MODEL_CONFIGS["tiny"])
    for p in model.parameters():
        p.data.normal_(0, 0.05)
    x, cond = torch.randn(1, 41, 132), torch.randn(1, 41, 54)
    perm = torch.randperm(41)
    a = model(x, torch.tensor([10.0]), cond)[:, perm]
    b = model(x[:, perm], torch.tensor([10.0]), cond[:, perm])
    assert not torch.allclose(a, b, atol=1e-4)
    assert np.isfinite(b.detach().numpy()).all()


def x0_oracle(x0: torch.Tensor, diffusion: GaussianDiffusion):
    """An x̂0-model that knows the answer: returns the clean motion (standardised) whatever x_t is."""
    target = diffusion.normalize(x0)

    def model(x, t, cond):
        out = torch.zeros(*x.shape[:2], 22, OUT_CHANNELS)
        out[..., :6] = target.reshape(*x.shape[:2], 22, 6)
        return out.reshape(*x.shape[:2], -1)
    return model


@pytest.mark.parametrize("steps, eta", [(1, 0.0), (5, 0.0), (20, 1.0)])
def test_an_x0_model_that_knows_the_motion_samples_it(steps, eta):
    channels = torch.arange(132.0)
    diffusion = GaussianDiffusion(data_mean=0.2 * torch.sin(channels), data_std=0.2 + 0.05 * torch.cos(channels),
                                  prediction="x0")
    x0 = torch.rand(2, 41, 132) * 1.2 - 0.6
    out = diffusion.ddim_sample(x0_oracle(x0, diffusion), torch.zeros(2, 41, 54), steps, eta,
                                generator=torch.Generator().manual_seed(2))
    assert torch.allclose(out, x0, atol=1e-5)
    # Read as an ε-model, the same network gives something else: the prediction is honoured.
    as_eps = GaussianDiffusion(data_mean=diffusion.denormalize(torch.zeros(132)),
                               data_std=diffusion.denormalize(torch.ones(132)) - diffusion.denormalize(torch.zeros(132)))
    assert not torch.allclose(as_eps.ddim_sample(x0_oracle(x0, diffusion), torch.zeros(2, 41, 54), steps, eta,
                                                 generator=torch.Generator().manual_seed(2)), x0, atol=1e-2)
    assert diffusion.schedule()["prediction"] == "x0" and GaussianDiffusion.of(diffusion.schedule()).prediction == "x0"
    with pytest.raises(ValueError, match="prediction must be one of epsilon, x0, edm"):
        GaussianDiffusion(prediction="v")


def test_the_x0_loss_weight_is_edms_lambda_capped_at_gamma():
    t = torch.arange(1000)
    w = DIFFUSION.x0_loss_weight(t, 5.0)
    ac = torch.as_tensor(DIFFUSION.alphas_cumprod, dtype=torch.float32)
    assert torch.all(w[1:] <= w[:-1]) and torch.all((w >= 1) & (w <= 6))
    assert float(w[0]) == 6.0 and abs(float(w[999]) - 1) < 1e-3  # x_t the answer: capped; pure noise: the regression's 1
    free = w < 6  # below the cap it is EDM's λ(σ) = 1 / (1 − ᾱ_t)
    assert free.sum() > 800 and torch.allclose(w[free], 1 / (1 - ac[free]), rtol=1e-5)


def edm_oracle(x0: torch.Tensor, diffusion: GaussianDiffusion):
    """An edm-model that knows the answer: F = (x0 − √ᾱ·x_t) / √(1−ᾱ), so that its x̂0 is the clean motion."""
    ac = torch.tensor(diffusion.alphas_cumprod, dtype=torch.float64)
    target = diffusion.normalize(x0).double()

    def model(x, t, cond):
        a = ac[t.long()].reshape(-1, 1, 1)
        out = torch.zeros(*x.shape[:2], 22, OUT_CHANNELS, dtype=torch.float64)
        out[..., :6] = ((target - a.sqrt() * x.double()) / (1 - a).sqrt()).reshape(*x.shape[:2], 22, 6)
        return out.reshape(*x.shape[:2], -1).float()
    return model


@pytest.mark.parametrize("steps, eta", [(1, 0.0), (5, 0.0), (20, 1.0)])
def test_an_edm_model_reads_x_t_through_its_skip_and_samples_the_motion_it_knows(steps, eta):
    """x̂0 = √ᾱ·x_t + √(1−ᾱ)·F: the oracle's F gives the motion back through DDIM and in training, and a
    network that gives F = 0 returns x_t itself near t = 0 (it reads its input) and nothing at the top."""
    channels = torch.arange(132.0)
    diffusion = GaussianDiffusion(data_mean=0.2 * torch.sin(channels), data_std=0.2 + 0.05 * torch.cos(channels),
                                  prediction="edm")
    x0, cond = torch.rand(2, 41, 132) * 1.2 - 0.6, torch.zeros(2, 41, 54)
    out = diffusion.ddim_sample(edm_oracle(x0, diffusion), cond, steps, eta, generator=torch.Generator().manual_seed(2))
    assert torch.allclose(out, x0, atol=1e-4)
    assert diffusion.training_losses(edm_oracle(x0, diffusion), x0, cond)["mse"].max() < 1e-9
    zero = torch.zeros(2, 41, 132)
    x_t = torch.randn(2, 41, 132, generator=torch.Generator().manual_seed(3))
    t_low, t_top = torch.zeros(2, dtype=torch.long), torch.full((2,), 999)
    assert torch.allclose(diffusion.predicted_x0(x_t, t_low, zero), x_t, rtol=1e-4, atol=1e-5)  # √ᾱ_0 = 0.99995
    top = float(np.sqrt(diffusion.alphas_cumprod[999]))  # x_t's share at the top step: under 1 %
    assert top < 0.01 and torch.allclose(diffusion.predicted_x0(x_t, t_top, zero), top * x_t, atol=1e-6)
    assert GaussianDiffusion.of(diffusion.schedule()).prediction == "edm" and diffusion.schedule()["clip_x0_deviations"] is None
    # Read as an x̂0-model, the same network gives something else where x_t has a say (below the top step):
    # the prediction is honoured. One step is the top one alone, where x̂0 is F but for x_t's share (< 1 %).
    as_x0 = GaussianDiffusion(data_mean=diffusion.data_mean, data_std=diffusion.data_std, prediction="x0")
    read_as_x0 = as_x0.ddim_sample(edm_oracle(x0, diffusion), cond, steps, eta, generator=torch.Generator().manual_seed(2))
    assert torch.allclose(read_as_x0, x0, atol=0.05) if steps == 1 else not torch.allclose(read_as_x0, x0, atol=1e-2)


def test_the_x0_loss_is_in_raw_units_and_zero_for_the_truth():
    channels = torch.arange(132.0)
    diffusion = GaussianDiffusion(data_mean=0.1 * torch.cos(channels), data_std=0.02 + 0.2 * (1 + torch.sin(channels)),
                                  prediction="x0")
    x0, cond = torch.rand(4, 41, 132) - 0.5, torch.randn(4, 41, 54)
    exact = diffusion.training_losses(x0_oracle(x0, diffusion), x0, cond)
    assert exact["mse"].max() < 1e-10 and torch.allclose(exact["x0"], x0, atol=1e-5)
    off = diffusion.training_losses(x0_oracle(x0 + 0.1, diffusion), x0, cond)
    assert torch.allclose(off["mse"], torch.full((4,), 0.01), rtol=1e-3)  # raw 6D: 0.1², whatever the deviations


def test_unrolled_inputs_are_what_ddim_feeds_the_network():
    diffusion = GaussianDiffusion(prediction="x0")
    x0, noise = torch.rand(64, 41, 132) - 0.5, torch.randn(64, 41, 132)
    schedule = set(ddim_timesteps(5).tolist())
    # With the true x̂0 at the step before, DDIM (η = 0) lands exactly on x0 noised by the same ε.
    x_t, t = diffusion.unrolled_x_t(x0_oracle(x0, diffusion), x0, torch.zeros(64, 41, 54), 5, noise)
    assert set(t.tolist()) <= schedule and len(set(t.tolist())) > 1
    assert torch.allclose(x_t, diffusion.q_sample(x0, t, noise), atol=1e-4)
    # With a wrong x̂0 before, the input carries that error (apart from the top step, noised afresh).
    x_t, t = diffusion.unrolled_x_t(x0_oracle(x0 + 0.5, diffusion), x0, torch.zeros(64, 41, 54), 5, noise)
    top = t == 999
    assert torch.allclose(x_t[top], diffusion.q_sample(x0, t, noise)[top], atol=1e-4)
    assert not torch.allclose(x_t[~top], diffusion.q_sample(x0, t, noise)[~top], atol=1e-2)
    with pytest.raises(ValueError, match="x̂0-models"):
        DIFFUSION.training_losses(x0_oracle(x0, DIFFUSION), x0, torch.zeros(64, 41, 54), unroll_steps=5)
