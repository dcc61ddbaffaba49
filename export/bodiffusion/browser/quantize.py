"""The WASM variant of an exported diffusion model: dynamic int8 (onnxruntime.quantization) of the
weights' matrix products over the frames (attention and MLP), per output channel. The input
embeddings, the final linear layer and the per-window conditioning products (the timestep
embedding and every adaLN modulation) stay float32: the modulation scales and gates whole blocks,
and its activations quantised once per tensor moved the x̂0-model's 2-step poses 2.07 cm (mean per
joint, validation windows run alone) from the float32 graph's; kept float32 0.68 cm, at no cost in
time (one vector a window, where the other products run on 41 frames). Quantising the embeddings
and the final layer too lost 70 % (ε-model, 5.30 cm against 3.11). The int8 forward on
onnxruntime-web's WASM takes about half the float32 one (`npm run bench`). Static int8 (QDQ,
activations calibrated on the 5-step sampler's own inputs, MinMax or percentile) kept MPJPE but
doubled the jitter: fixed activation scales step where dynamic ones follow the input.
"""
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

# Name scopes of the layers kept in float32.
KEPT_FLOAT = ("'cond_embed'", "'input_proj'", "'final_layer.linear'", "'t_embedder.mlp.0'", "'t_embedder.mlp.2'",
              "adaLN_modulation.1'")
# Quantisation error, not rounding: the largest |int8 − float32| over random inputs, relative to the
# largest output. Measured 3.4 % on the shipped x̂0-model and 5.7 % on the ε-model (40 % and 15 % while
# their adaLN modulation was quantised too); a broken graph is off by ~100 %.
MAX_RELATIVE_DIFF = 0.1


def name_scopes(node: onnx.NodeProto) -> str:
    return next((p.value for p in node.metadata_props if p.key == "pkg.torch.onnx.name_scopes"), "")


def weight_products(model: onnx.ModelProto) -> tuple[list[str], list[str]]:
    """The MatMul/Gemm nodes with a weight (not activation × activation): those to quantise and those kept."""
    weights = {i.name for i in model.graph.initializer}
    nodes = [n for n in model.graph.node if n.op_type in ("MatMul", "Gemm") and n.input[1] in weights]
    missing = [k for k in KEPT_FLOAT if not any(k in name_scopes(n) for n in nodes)]
    if missing:
        raise RuntimeError(f"no layer of the name scopes {', '.join(missing)} to keep in float32; was the model "
                           "exported by `bodiffusion export`?")
    kept = [n.name for n in nodes if any(k in name_scopes(n) for k in KEPT_FLOAT)]
    return [n.name for n in nodes if n.name not in kept], kept


def quantize_for_wasm(onnx_path: str | Path) -> tuple[Path, float]:
    """`<name>.onnx` → `<name>.int8.onnx` beside it, checked against the float32 model and named in
    `<name>.json` as its `wasm_variant`; returns the path and the largest relative difference."""
    onnx_path = Path(onnx_path)
    meta = json.loads(onnx_path.with_suffix(".json").read_text())
    if meta["kind"] != "diffusion":
        raise ValueError(f"{onnx_path}: only diffusion models have a WASM variant")
    quantised, kept = weight_products(onnx.load(str(onnx_path)))
    out = onnx_path.with_suffix(".int8.onnx")
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp) / "model.onnx"
        # Excluded by name, twice: in dynamic mode the quantiser first rewrites each Gemm as a MatMul
        # named `<name>_MatMul`, and matches the exclusions against the rewritten graph.
        quantize_dynamic(str(onnx_path), str(tmp_path), weight_type=QuantType.QInt8, per_channel=True,
                         nodes_to_exclude=kept + [f"{name}_MatMul" for name in kept])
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
