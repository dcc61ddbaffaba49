"""The WASM variant of an exported diffusion model: dynamic int8 (onnxruntime.quantization) of every
weight's matrix product, per output channel, but the input embeddings' and the final linear layer's,
which stay float32. On the validation subset at the live budget (5 steps, offline) this kept MPJPE
(3.11 vs 3.12 cm) where quantising those too lost 70 % (5.30 cm); the activations' quantisation
noise roughly doubles the jitter (0.72 → 1.42 offline), +10 % as the page runs live (1€ filter and
IK: 0.92 → 1.01). The int8 forward on onnxruntime-web's WASM takes about half the float32 one
(`npm run bench`). Static int8 (QDQ, activations calibrated on the 5-step sampler's own inputs,
MinMax or percentile) kept MPJPE too but doubled the jitter again (3.0–3.1 offline): fixed
activation scales step where dynamic ones follow the input."""
from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
from onnxruntime.quantization import QuantType, quantize_dynamic

from .export_onnx import random_inputs, write_sidecar

KEPT_FLOAT = ("'cond_embed'", "'input_proj'", "'final_layer.linear'")  # name scopes of the layers kept in float32
# Quantisation error, not rounding: the largest |int8 − float32| over random inputs, relative to the
# largest output. Measured 2.8 % on the shipped model; a broken graph is off by ~100 %.
MAX_RELATIVE_DIFF = 0.1


def _scopes(node: onnx.NodeProto) -> str:
    return next((p.value for p in node.metadata_props if p.key == "pkg.torch.onnx.name_scopes"), "")


def weight_products(model: onnx.ModelProto) -> tuple[list[str], list[str]]:
    """The MatMul/Gemm nodes with a weight (not activation × activation): those to quantise and those kept."""
    weights = {i.name for i in model.graph.initializer}
    nodes = [n for n in model.graph.node if n.op_type in ("MatMul", "Gemm") and n.input[1] in weights]
    kept = [n.name for n in nodes if any(k in _scopes(n) for k in KEPT_FLOAT)]
    return [n.name for n in nodes if n.name not in kept], kept


def quantize_for_wasm(onnx_path: str | Path) -> tuple[Path, float]:
    """`<name>.onnx` → `<name>.int8.onnx` beside it, checked against the float32 model and named in
    `<name>.json` as its `wasm_variant`; returns the path and the largest relative difference."""
    onnx_path = Path(onnx_path)
    meta = json.loads(onnx_path.with_suffix(".json").read_text())
    if meta["kind"] != "diffusion":
        raise ValueError(f"{onnx_path}: only diffusion models have a WASM variant")
    quantised, kept = weight_products(onnx.load(str(onnx_path)))
    if len(kept) != len(KEPT_FLOAT):
        raise RuntimeError(f"{onnx_path}: found {len(kept)} of the {len(KEPT_FLOAT)} layers kept in float32 by their "
                           "name scopes; was it exported by `bodiffusion export`?")
    out = onnx_path.with_suffix(".int8.onnx")
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp) / "model.onnx"
        # Excluded by name: the quantiser renames the Gemm nodes it rewrites, so it is told what to keep.
        quantize_dynamic(str(onnx_path), str(tmp_path), weight_type=QuantType.QInt8, per_channel=True,
                         nodes_to_exclude=kept)
        made = sum(n.op_type == "MatMulInteger" for n in onnx.load(str(tmp_path)).graph.node)
        if made != len(quantised):
            raise RuntimeError(f"quantising {onnx_path} made {made} int8 products, not {len(quantised)}")
        diff = _relative_diff(onnx_path, tmp_path, meta["window"])
        shutil.copyfile(tmp_path, out)
    meta["wasm_variant"] = out.name  # the page loads this one where it runs on WASM
    write_sidecar(onnx_path.with_suffix(".json"), meta)
    return out, diff


def _relative_diff(reference: Path, variant: Path, window: int) -> float:
    sessions = [ort.InferenceSession(str(p), providers=["CPUExecutionProvider"]) for p in (reference, variant)]
    feed = random_inputs("diffusion", 4, window, seed=3)
    ref, got = (s.run(None, feed)[0] for s in sessions)
    diff = float(np.max(np.abs(got - ref)) / max(1.0, np.max(np.abs(ref))))
    if not diff < MAX_RELATIVE_DIFF:
        raise RuntimeError(f"{variant} differs from {reference} by {diff:.1%} of the output (limit {MAX_RELATIVE_DIFF:.0%})")
    return diff
