"""Does a diffusion checkpoint denoise, i.e. read its noisy input x_t? For random validation windows
(fixed draw), the true motion noised to t (one noise per window), the network's x̂0 and its MPJPE
(cm, head-relative, every frame): an ε-model's falls towards 0 as t → 0 (x_t is then almost the
truth); a model that ignores x_t gives the same error at every t.
`.venv/bin/python scripts/denoising_curve.py CHECKPOINT… [--windows 256] [--json out.json]`"""
import argparse
import json

import numpy as np
import torch

from bodiffusion.core.skeleton import Skeleton
from bodiffusion.data.dataset import WindowCache
from bodiffusion.model.diffusion import GaussianDiffusion, split_output
from bodiffusion.model.pose_losses import PoseLosses
from bodiffusion.model.train import Batches, load_weights

TIMESTEPS = (0, 50, 200, 400, 600, 999)

parser = argparse.ArgumentParser()
parser.add_argument("checkpoints", nargs="+")
parser.add_argument("--cache", default="cache/data")
parser.add_argument("--windows", type=int, default=256)
parser.add_argument("--json")
args = parser.parse_args()
torch.set_num_threads(1)
skeleton = Skeleton.load()
cache = WindowCache(f"{args.cache}/val.npz", skeleton)
index = np.random.default_rng(0).choice(len(cache), min(args.windows, len(cache)), replace=False)
cond, target = Batches(cache, skeleton, 0).sample(len(index), index)
losses = PoseLosses(skeleton, cache.fps)
truth = losses.head_relative_positions(target)
report = {}
for path in args.checkpoints:
    model, meta = load_weights(path)
    model.eval()
    diffusion = GaussianDiffusion.of(meta)
    x0 = diffusion.normalize(target)
    noise = torch.randn(x0.shape, generator=torch.Generator().manual_seed(0))
    curve = {}
    with torch.no_grad():
        for t in TIMESTEPS:
            ts = torch.full((len(index),), t)
            x_t = diffusion.q_sample(x0, ts, noise)
            x0_hat = diffusion.predicted_x0(x_t, ts, split_output(model(x_t, ts.float(), cond))[0])
            motion = diffusion.denormalize(diffusion.clip_x0(x0_hat))
            curve[t] = 100 * float((losses.head_relative_positions(motion) - truth).norm(dim=-1).mean())
    report[path] = {"prediction": diffusion.prediction, "mpjpe_cm_at_t": curve}
    print(f"{path} ({diffusion.prediction}): " + "  ".join(f"t={t} {cm:.2f}" for t, cm in curve.items()))
if args.json:
    with open(args.json, "w") as f:
        json.dump({"windows": len(index), "models": report}, f, indent=1)
