"""Does a diffusion model denoise, i.e. read its noisy input x_t?

On random windows of a cache split (a fixed draw), the true motion noised to t (one noise per
window), the network's x̂0 as the sampler takes it (clipped as its prediction is) and its MPJPE (cm,
head-relative, every frame of the window): an ε-model's falls towards 0 as t → 0, where x_t is
almost the truth; a model that ignores x_t gives the same error at every t. Run on the graph the
page loads (an exported .onnx or its int8 variant) or on a checkpoint.
"""
from __future__ import annotations

import numpy as np
import torch

from ..core.skeleton import Skeleton
from ..data.dataset import WindowCache
from ..model.diffusion import split_output
from ..model.pose_losses import PoseLosses
from ..model.train import Batches
from ..synthesis.inference import DiffusionPredictor

TIMESTEPS = (0, 50, 100, 200, 400, 600, 999)
CURVE_GOAL_CM, CURVE_GOAL_T = 1.0, 100  # issue 25: x̂0 within 1 cm of the truth at every t ≤ 100


def denoising_curve(predictor: DiffusionPredictor, cache: WindowCache, skeleton: Skeleton, windows: int = 256,
                    seed: int = 0, timesteps: tuple[int, ...] = TIMESTEPS) -> dict:
    diffusion, net = predictor.diffusion, predictor.denoiser
    index = np.random.default_rng(seed).choice(len(cache), min(windows, len(cache)), replace=False)
    cond, target = Batches(cache, skeleton, 0).sample(len(index), index)
    losses = PoseLosses(skeleton, cache.fps)
    truth = losses.head_relative_positions(target)
    x0 = diffusion.normalize(target)
    noise = torch.randn(x0.shape, generator=torch.Generator().manual_seed(seed))
    curve = {}
    with torch.no_grad():
        for t in timesteps:
            errors = []
            for i in range(0, len(index), predictor.batch):  # an int8 graph one window a call, as the page runs it
                part = slice(i, i + predictor.batch)
                ts = torch.full((len(x0[part]),), t)
                x_t = diffusion.q_sample(x0[part], ts, noise[part])
                x0_hat = diffusion.predicted_x0(x_t, ts, split_output(net(x_t, ts.float(), cond[part]))[0])
                motion = diffusion.denormalize(diffusion.clip_x0(x0_hat))
                errors.append((losses.head_relative_positions(motion) - truth[part]).norm(dim=-1).mean(dim=(1, 2)))
            curve[str(t)] = 100 * float(torch.cat(errors).mean())
    return {"windows": len(index), "prediction": diffusion.prediction, "mpjpe_cm_at_t": curve}


def print_denoising_curve(report: dict) -> None:
    print(f"{report['model']} ({report['prediction']}, {report['windows']} windows): x̂0 MPJPE given the truth noised to t: "
          + "  ".join(f"t={t} {cm:.2f}" for t, cm in report["mpjpe_cm_at_t"].items()))
