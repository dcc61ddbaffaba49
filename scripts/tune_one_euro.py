"""The live page's 1€ filter settings, chosen on training clips (never the validation split):
online synthesis at the live budget (5 DDIM steps, one sample, IK on, as the page runs live) of
3 clips per source, first 10 s, for a grid of (min_cutoff, beta). The choice: the lowest MPJPE among
the settings whose jitter is within 1.25 × the ground truth's, i.e. that take the tremble out.
`.venv/bin/python scripts/tune_one_euro.py [--model public/models/bodiffusion.onnx] --json docs/one-euro-grid.json`"""
import argparse
import itertools
import json

import torch

from bodiffusion.evaluation.evaluate import evaluate
from bodiffusion.synthesis.inference import load_predictor
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.synthesis.smoothing import OneEuro

parser = argparse.ArgumentParser()
parser.add_argument("--model", default="public/models/bodiffusion.onnx")
parser.add_argument("--mocap", default="../shared/mocap")
parser.add_argument("--json", required=True)
args = parser.parse_args()
torch.set_num_threads(1)
skeleton = Skeleton.load()
rows = []
for min_cutoff, beta in [(None, None), *itertools.product((0.5, 1.0, 2.0, 4.0), (0.5, 2.0, 8.0))]:
    settings = None if min_cutoff is None else OneEuro(min_cutoff=min_cutoff, beta=beta)
    report = evaluate(load_predictor(args.model, steps=5), args.mocap, skeleton, "online", split="train",
                      clip_seconds=10, max_clips=3, smoothing=settings, reach=True)
    o = report["overall"]
    rows.append({"min_cutoff": min_cutoff, "beta": beta, "mpjpe_cm": o["mpjpe_cm"], "jitter": o["jitter"],
                 "jitter_gt": o["jitter_gt"], "lower_pe_cm": o["lower_pe_cm"], "frames": report["frames"]})
    print(f"min_cutoff {min_cutoff} beta {beta}: MPJPE {o['mpjpe_cm']:.3f} cm, jitter {o['jitter']:.3f} (GT {o['jitter_gt']:.3f})", flush=True)
calm = [r for r in rows if r["min_cutoff"] is not None and r["jitter"] <= 1.25 * r["jitter_gt"]]
choice = min(calm, key=lambda r: r["mpjpe_cm"]) if calm else None
print("choice:", choice)
with open(args.json, "w") as f:
    json.dump({"rows": rows, "choice": choice, "rule": "lowest MPJPE with jitter <= 1.25 x GT"}, f, indent=1)
