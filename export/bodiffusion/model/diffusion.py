"""Gaussian diffusion for the denoiser, apart from the network (as improved-diffusion keeps it).

The diffusion runs on standardised motion: each of the 132 6D channels minus its training-set
mean, over its standard deviation (raw 6D channels vary by ~0.18, so unit noise would bury them
~30× deeper than the schedule was made for, and the network learnt to lean on x_t instead of the
condition). T = 1000 steps of linear β and a learned variance (Nichol & Dhariwal):
log Σ = f · log β_t + (1 − f) · log β̃_t with f = (v + 1) / 2.

The network predicts either ε (the paper's recipe; L_simple is the MSE of ε) or x̂0 itself
(`prediction="x0"`, as AGRoL and SAGE do for few-step sampling: an ε-model's x̂0 multiplies its
error by √(1−ᾱ)/√ᾱ, 157× at the top step; L_simple is then the MSE of x̂0 in raw 6D units, as the
regression's loss, since standardised units would weigh a channel that hardly moves a million
times over), or F of EDM's preconditioning (`prediction="edm"`, Karras et al. 2022, in this VP
schedule with the data's standardised σ_data = 1: x̂0 = √ᾱ_t · x_t + √(1−ᾱ_t) · F, the same as
−v of v-prediction): where x_t is mostly noise x̂0 is F, so that it can start as the regression,
and as t falls x̂0 leans on x_t by construction, F only correcting it; its L_simple is an
x̂0-model's. The loss is L_simple + λ · L_vlb, the vlb term seeing the mean through a
stop-gradient. Sampling is DDIM over any respaced subset of the timesteps with any η (0:
deterministic from the starting noise). The TypeScript sampler (web/lib) runs the same DDIM loop
from the schedule this module exports.
"""
from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import torch

from ..core.skeleton import NUM_JOINTS
from .dit import OUT_CHANNELS, POSE_DIM

Denoiser = Callable[[torch.Tensor, torch.Tensor, torch.Tensor], torch.Tensor]


def linear_betas(steps: int = 1000, start: float = 1e-4, end: float = 0.02) -> np.ndarray:
    scale = 1000 / steps
    return np.linspace(scale * start, scale * end, steps, dtype=np.float64)


def ddim_timesteps(steps: int, total: int = 1000) -> np.ndarray:
    """`steps` timesteps spread evenly over [0, total), ascending (halves round up, as in JavaScript). One
    step is the top one: sampling starts from pure noise, which only t = total − 1 describes (at t = 0 an
    ε- or EDM-model would take the noise for the motion)."""
    if not 1 <= steps <= total:
        raise ValueError(f"DDIM steps must be between 1 and {total}, got {steps}")
    if steps == 1:
        return np.array([total - 1])
    return np.unique(np.floor(np.linspace(0, total - 1, steps) + 0.5).astype(np.int64))


def split_output(out: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(B, W, 22 · 12) → the prediction (ε or x̂0) and v, each (B, W, 132)."""
    out = out.reshape(*out.shape[:-1], NUM_JOINTS, OUT_CHANNELS)
    return out[..., :6].flatten(-2), out[..., 6:].flatten(-2)


def _normal_kl(mean1, logvar1, mean2, logvar2):
    return 0.5 * (-1.0 + logvar2 - logvar1 + torch.exp(logvar1 - logvar2) + (mean1 - mean2) ** 2 * torch.exp(-logvar2))


PREDICTIONS = ("epsilon", "x0", "edm")
# The sampler's x̂0 clip (standardised deviations) per prediction: an ε-model's x̂0 needs it, an x̂0-model's
# does not (the clip cut off bodies lying on the floor: HDM05's lieDownFloor 20–21 cm off against 7–11 cm
# unclipped; whole validation split offline, 5 steps, HDM05 9.83 → 7.79 cm, pooled 5.01 → 4.94).
CLIP_DEVIATIONS = {"epsilon": 8.0, "x0": None, "edm": None}


class GaussianDiffusion:
    """`data_mean`, `data_std` (132 each): the standardisation; None for the identity.

    Sampling an ε-model clips each x̂0 to ±CLIP_DEVIATIONS["epsilon"] training deviations per channel:
    x̂0 from ε at the top step is poor, and on a channel that hardly moves it would wander hundreds of
    deviations off; an x̂0-model's estimate is used as it is. Chosen on training clips (offline, 10
    steps): ±8 and ±12 gave the best MPJPE and jitter; ±3 was worse, the 6D range [−1, 1] worse
    still, alone or on top of ±8 (clipping channels that live near ±1 bends the ε that DDIM carries
    on with)."""

    def __init__(self, steps: int = 1000, vlb_weight: float = 1.0, data_mean=None, data_std=None,
                 prediction: str = "epsilon"):
        if prediction not in PREDICTIONS:
            raise ValueError(f"prediction must be one of {', '.join(PREDICTIONS)}, not {prediction!r}")
        self.num_timesteps = steps
        self.vlb_weight = vlb_weight
        self.prediction = prediction
        self._mean = torch.zeros(POSE_DIM) if data_mean is None else torch.as_tensor(data_mean, dtype=torch.float32)
        self._std = torch.ones(POSE_DIM) if data_std is None else torch.as_tensor(data_std, dtype=torch.float32)
        if self._mean.shape != (POSE_DIM,) or self._std.shape != (POSE_DIM,) or not bool((self._std > 0).all()):
            raise ValueError(f"data_mean and data_std must be {POSE_DIM} values, the deviations positive")
        b = linear_betas(steps)
        ac = np.cumprod(1.0 - b)
        ac_prev = np.append(1.0, ac[:-1])
        self.betas = b
        self.alphas_cumprod = ac
        post_var = b * (1.0 - ac_prev) / (1.0 - ac)
        as_t = lambda a: torch.tensor(a, dtype=torch.float32)  # noqa: E731
        self._sqrt_ac = as_t(np.sqrt(ac))
        self._sqrt_1m_ac = as_t(np.sqrt(1.0 - ac))
        self._log_beta = as_t(np.log(b))
        self._log_post_var = as_t(np.log(np.append(post_var[1], post_var[1:])))  # clipped at t = 0
        self._post_c0 = as_t(b * np.sqrt(ac_prev) / (1.0 - ac))
        self._post_ct = as_t((1.0 - ac_prev) * np.sqrt(1.0 - b) / (1.0 - ac))

    @classmethod
    def of(cls, meta: dict, **kwargs) -> "GaussianDiffusion":
        """The diffusion a checkpoint's metadata (or an export's `diffusion` entry) describes."""
        return cls(data_mean=meta.get("data_mean"), data_std=meta.get("data_std"),
                   prediction=meta.get("prediction", "epsilon"), **kwargs)

    @property
    def data_mean(self) -> torch.Tensor:
        return self._mean

    @property
    def data_std(self) -> torch.Tensor:
        return self._std

    def normalize(self, motion: torch.Tensor) -> torch.Tensor:
        return (motion - self._mean.to(motion.device)) / self._std.to(motion.device)

    def denormalize(self, x: torch.Tensor) -> torch.Tensor:
        return x * self._std.to(x.device) + self._mean.to(x.device)

    @staticmethod
    def _at(table: torch.Tensor, t: torch.Tensor, like: torch.Tensor) -> torch.Tensor:
        return table.to(like.device)[t].reshape(-1, *([1] * (like.dim() - 1)))

    def q_sample(self, x0: torch.Tensor, t: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        return self._at(self._sqrt_ac, t, x0) * x0 + self._at(self._sqrt_1m_ac, t, x0) * noise

    def _posterior_mean(self, x0, x_t, t):
        return self._at(self._post_c0, t, x_t) * x0 + self._at(self._post_ct, t, x_t) * x_t

    def x0_loss_weight(self, t: torch.Tensor, gamma: float) -> torch.Tensor:
        """1 + min(SNR_t, γ) for each t (B,): EDM's λ(σ) = 1 / (1 − ᾱ_t) = SNR_t + 1 on an x̂0 loss, its SNR
        capped at γ as Min-SNR-γ does (Hang et al. 2023). Unweighted, an x̂0 error at small t is a small
        number beside the top step's, so the network's reading of x_t there is hardly trained; the cap
        keeps t ≈ 0, where x_t is the answer, from taking over, and the top step keeps weight 1."""
        ac = self._sqrt_ac.to(t.device)[t] ** 2
        return 1 + (ac / (1 - ac)).clamp_max(gamma)

    def clip_x0(self, x0: torch.Tensor) -> torch.Tensor:
        """The sampler's x̂0 (standardised), clipped as this prediction needs (CLIP_DEVIATIONS)."""
        clip = CLIP_DEVIATIONS[self.prediction]
        return x0 if clip is None else x0.clamp(-clip, clip)

    @property
    def predicts_x0(self) -> bool:
        """Whether the network gives x̂0 itself or through EDM's skip (else ε): its loss is x̂0's."""
        return self.prediction != "epsilon"

    def predicted_x0(self, x_t: torch.Tensor, t: torch.Tensor, prediction: torch.Tensor) -> torch.Tensor:
        """x̂0 (standardised) from the network's prediction at x_t, t (B,)."""
        return self._x0_of(prediction, x_t, self._at(self._sqrt_ac, t, x_t), self._at(self._sqrt_1m_ac, t, x_t))

    def _x0_of(self, prediction, x_t, sqrt_ac, sqrt_1m_ac):
        """x̂0 from the network's output at x_t, given √ᾱ_t and √(1−ᾱ_t) (tensors or numbers)."""
        if self.prediction == "x0":
            return prediction
        if self.prediction == "edm":
            return sqrt_ac * x_t + sqrt_1m_ac * prediction
        return (x_t - sqrt_1m_ac * prediction) / sqrt_ac

    def unrolled_x_t(self, model: Denoiser, x0: torch.Tensor, cond: torch.Tensor, steps: int,
                     noise: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """x_t as a `steps`-step DDIM (η = 0) feeds it to the network: at a random step k of that
        schedule, x_t is the DDIM update from the model's own x̂0 at step k − 1, whose input was
        x0 noised there (k = 0: x0 noised at the top step). Training on these inputs teaches the
        network to correct its previous estimate, where x0 noised afresh would only teach it to
        read the truth through noise (exposure bias). x0 standardised; returns x_t and t (B,)."""
        ts = torch.as_tensor(ddim_timesteps(steps, self.num_timesteps)[::-1].copy())
        k = torch.randint(0, len(ts), (x0.shape[0],))
        t = ts[k].to(x0.device)
        t_prev = ts[(k - 1).clamp_min(0)].to(x0.device)
        x_prev = self.q_sample(x0, t_prev, noise)
        with torch.no_grad():
            x0_hat = self.predicted_x0(x_prev, t_prev, split_output(model(x_prev, t_prev.float(), cond))[0])
            x0_hat = x0_hat.clamp(-CLIP_DEVIATIONS["epsilon"], CLIP_DEVIATIONS["epsilon"])  # as the shipped model was trained
        eps_hat = (x_prev - self._at(self._sqrt_ac, t_prev, x0) * x0_hat) / self._at(self._sqrt_1m_ac, t_prev, x0)
        stepped = self._at(self._sqrt_ac, t, x0) * x0_hat + self._at(self._sqrt_1m_ac, t, x0) * eps_hat
        return torch.where((k == 0).reshape(-1, *([1] * (x0.dim() - 1))).to(x0.device), x_prev, stepped), t

    def training_losses(self, model: Denoiser, x0: torch.Tensor, cond: torch.Tensor,
                        t: torch.Tensor | None = None, unroll_steps: int | None = None) -> dict[str, torch.Tensor]:
        """Per-sample losses for a batch of motion `x0` (raw 6D): 'mse' (L_simple), 'vb' (L_vlb, nats
        per dim of the standardised motion) and their sum 'loss'; 'x0' is the predicted motion (raw 6D),
        for losses on it elsewhere. `unroll_steps`: x_t as that many DDIM steps give it
        (`unrolled_x_t`, x̂0-models only) instead of x0 noised at a uniform t."""
        raw_x0, x0 = x0, self.normalize(x0)
        noise = torch.randn_like(x0)
        if unroll_steps is not None:
            if not self.predicts_x0 or t is not None:
                raise ValueError("unrolled training inputs are for x̂0-models, at the schedule's own timesteps")
            x_t, t = self.unrolled_x_t(model, x0, cond, unroll_steps, noise)
        else:
            if t is None:
                t = torch.randint(0, self.num_timesteps, (x0.shape[0],), device=x0.device)
            x_t = self.q_sample(x0, t, noise)
        out, v = split_output(model(x_t, t.float(), cond))
        dims = tuple(range(1, x0.dim()))
        x0_hat = self.predicted_x0(x_t, t, out)
        raw_x0_hat = self.denormalize(x0_hat)
        if self.predicts_x0:
            mse = ((raw_x0_hat - raw_x0) ** 2).mean(dim=dims)
        else:
            mse = ((out - noise) ** 2).mean(dim=dims)
        frac = (v + 1) / 2
        logvar = frac * self._at(self._log_beta, t, x_t) + (1 - frac) * self._at(self._log_post_var, t, x_t)
        # Stop-gradient on the mean: the vlb term trains only the variance.
        model_mean = self._posterior_mean(x0_hat.detach(), x_t, t)
        true_mean = self._posterior_mean(x0, x_t, t)
        kl = _normal_kl(true_mean, self._at(self._log_post_var, t, x_t), model_mean, logvar).mean(dim=dims)
        nll = (0.5 * (math.log(2 * math.pi) + logvar + (x0 - model_mean) ** 2 * torch.exp(-logvar))).mean(dim=dims)
        vb = torch.where(t == 0, nll, kl)
        return {"mse": mse, "vb": vb, "loss": mse + self.vlb_weight * vb, "x0": raw_x0_hat, "t": t}

    @torch.no_grad()
    def ddim_sample(self, model: Denoiser, cond: torch.Tensor, steps: int, eta: float = 0.0,
                    noise: torch.Tensor | None = None, generator: torch.Generator | None = None,
                    step_noise: list[torch.Tensor] | None = None) -> torch.Tensor:
        """DDIM from x_T = `noise` (B, W, 132) down to x_0, returned as raw 6D motion. With η > 0,
        fresh noise per step (`step_noise[k]` if given, so that another implementation can be fed
        the same). An ε-model's x̂0 is clipped to ±CLIP_DEVIATIONS["epsilon"] (standardised units)."""
        shape = (cond.shape[0], cond.shape[1], POSE_DIM)
        x = noise if noise is not None else torch.randn(shape, generator=generator)
        ts = ddim_timesteps(steps, self.num_timesteps)[::-1]
        ac = self.alphas_cumprod
        for k, t in enumerate(ts):
            t_prev = ts[k + 1] if k + 1 < len(ts) else -1
            a_t, a_prev = ac[t], (ac[t_prev] if t_prev >= 0 else 1.0)
            prediction, _ = split_output(model(x, torch.full((shape[0],), float(t)), cond))
            x0 = self.clip_x0(self._x0_of(prediction, x, math.sqrt(a_t), math.sqrt(1 - a_t)))
            eps = (x - math.sqrt(a_t) * x0) / math.sqrt(1 - a_t)  # consistent with the clipped x0
            sigma = eta * math.sqrt((1 - a_prev) / (1 - a_t)) * math.sqrt(1 - a_t / a_prev)
            x = math.sqrt(a_prev) * x0 + math.sqrt(max(1 - a_prev - sigma ** 2, 0.0)) * eps
            if sigma > 0:
                z = step_noise[k] if step_noise is not None else torch.randn(shape, generator=generator)
                x = x + sigma * z
        return self.denormalize(x)

    def schedule(self) -> dict:
        """What a sampler elsewhere needs: the ᾱ_t table, the standardisation, what the network
        predicts and the x̂0 clip."""
        listed = lambda v: [float(a) for a in v]  # noqa: E731
        return {"num_timesteps": self.num_timesteps, "beta_schedule": "linear",
                "alphas_cumprod": listed(self.alphas_cumprod), "data_mean": listed(self._mean),
                "data_std": listed(self._std), "prediction": self.prediction,
                "clip_x0_deviations": CLIP_DEVIATIONS[self.prediction]}
