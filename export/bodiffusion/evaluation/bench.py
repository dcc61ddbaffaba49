"""`bodiffusion bench`: onnxruntime CPU speed of the shipped model and of the paper-size model.

Milliseconds per denoiser forward (batch 1 and 8) and per window of DDIM sampling at 5, 10, 20 and
50 steps (batch 1), medians over repeats, measured side by side in one run.
"""
from __future__ import annotations

import json
import platform
import tempfile
import time
from pathlib import Path

import numpy as np
import onnxruntime as ort
import torch

from ..browser.export_onnx import random_inputs
from ..model.diffusion import GaussianDiffusion
from ..synthesis.inference import DiffusionPredictor, _OnnxDenoiser, numbered

STEPS = (5, 10, 20, 50)


def _median_ms(fn, repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append((time.perf_counter() - start) * 1000)
    return float(np.median(times))


def bench_model(onnx_path: Path, window: int, threads: int, repeats: int) -> dict:
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = threads
    session = ort.InferenceSession(str(onnx_path), opts, providers=["CPUExecutionProvider"])
    out = {}
    for batch in (1, 8):
        feed = random_inputs("diffusion", batch, window)
        out[f"ms_per_forward_b{batch}"] = _median_ms(lambda: session.run(None, feed), repeats)
    cond = random_inputs("diffusion", 1, window)["cond"]
    predictor = DiffusionPredictor(_OnnxDenoiser(session), GaussianDiffusion(), window, 30.0)  # timing only
    for steps in STEPS:
        predictor.steps = steps
        out[f"ms_per_window_{steps}"] = _median_ms(lambda: predictor.predict(cond, numbered(np.zeros(1, int), window)), max(3, repeats // steps))
    return out


def _paper_onnx(tmp: Path) -> Path:
    """The paper-size model (random weights: speed does not depend on them), exported once."""
    from ..browser.export_onnx import export_model
    from ..model.dit import MODEL_CONFIGS
    from ..model.train import save_untrained
    ckpt = tmp / "paper.safetensors"
    save_untrained(ckpt, "diffusion", MODEL_CONFIGS["paper"])
    return export_model(ckpt, tmp, "paper")[0]


def run_bench(shipped: Path, threads: int, repeats: int) -> dict:
    torch.set_num_threads(threads)
    meta = json.loads(shipped.with_suffix(".json").read_text())
    results = {"machine": f"{platform.processor() or platform.machine()}, {threads} onnxruntime thread(s)",
               "models": {}}
    results["models"]["shipped"] = {"file": str(shipped), "model": meta["model"], "parameters": meta["parameters"],
                                    **bench_model(shipped, meta["window"], threads, repeats)}
    with tempfile.TemporaryDirectory() as tmp:
        paper = _paper_onnx(Path(tmp))
        results["models"]["paper"] = {"model": json.loads(paper.with_suffix(".json").read_text())["model"],
                                      **bench_model(paper, meta["window"], threads, repeats)}
    return results


def print_bench(results: dict) -> None:
    print(f"onnxruntime CPU, {results['machine']}; medians in ms")
    cols = ["ms_per_forward_b1", "ms_per_forward_b8"] + [f"ms_per_window_{s}" for s in STEPS]
    print(f"{'model':10s}" + "".join(f"{c.replace('ms_per_', ''):>14s}" for c in cols))
    for name, row in results["models"].items():
        print(f"{name:10s}" + "".join(f"{row[c]:14.2f}" for c in cols))
