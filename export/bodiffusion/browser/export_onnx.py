"""`bodiffusion export`: a checkpoint → ONNX (opset 18, dynamic batch) + the JSON sidecar that tells
the browser everything else it needs; verified against torch before it is written."""
from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import onnxruntime as ort
import torch

from ..core.features import CONDITION_DIM, FEATURES_PER_JOINT
from ..core.skeleton import JOINT_NAMES, PARENTS, TRACKED, Skeleton
from ..model.diffusion import GaussianDiffusion
from ..model.dit import OUT_CHANNELS, POSE_DIM
from ..model.train import load_weights
from ..synthesis.inference import FIXED_NOISE, OFFLINE_STRIDE

SIDECAR_FORMAT = 1
OPSET = 18
# Float32 rounding grows with the values: an x̂0-model's outputs are standardised motion, up to ~60
# deviations on random inputs, where an ε-model's stay near 1. So the limit scales with the largest
# output (and is 1e-4 absolute below 1).
MAX_DIFF = 1e-4
# The page's DDIM steps per window. An ε-model needs its steps (5: the fewest at which its spread
# view's samples are bodies). An x̂0-model's estimate hardly depends on x_t, so its later steps refine
# little: on the whole validation split, online, as the page shows it (int8, 1€, IK, foot stage), 2
# steps gave MPJPE 4.907 cm, jitter 1.43 and foot skating 1.84× the ground truth's, 5 steps 4.910 /
# 1.43 / 1.84× — at 2/5 of the forwards, the live latency's largest part (`npm run bench:latency`).
# An edm-model (x̂0 through EDM's skip from x_t, one noise for every window: inference.py's FIXED_NOISE) is
# best at one step (validation subset, as shown, 1.13 h of training: 2 steps no better, 3 worse).
DEFAULT_STEPS = {"epsilon": 5, "x0": 2, "edm": 1}
# The page's default for an ε-model: each window the mean of 4 DDIM samples. On training clips (3 per
# source, 30 s, offline, 10 steps) 1 / 2 / 4 samples gave MPJPE 7.38 / 6.47 / 5.84 cm and jitter
# 4.40 / 3.14 / 2.28; online (5 steps) 10.17 / 9.64 / 8.86 cm. On WASM the page cuts the samples to
# its forward budget (web/lib/model/pageSampling.ts: 5 a window, so one at 5 steps). An x̂0-model's samples coincide (validation subset, 5 steps,
# offline: the mean of 4 gave the one sample's MPJPE 3.27 cm and jitter 0.93 to the second decimal),
# so one is its default everywhere. An edm-model's differ by half a centimetre (its own spread ranks its
# error, ρ 0.65); its reading of the tracking's mirror image differs more, and their mean errs less: one
# sample mirror-averaged (inference.py's MirrorAveraged; 2 forwards, as two samples were) took the shipped
# one's body as the page shows it from 4.517 to 4.455 cm against the mean of two samples (whole validation
# split, int8, 1 step, 2026-12-25; jitter 1.240 → 1.212, skating 1.55 × → 1.49 ×, every source lower).
DEFAULT_SAMPLES = {"epsilon": 4, "x0": 1, "edm": 1}
DEFAULT_MIRROR = {"epsilon": False, "x0": False, "edm": True}
FEATURE_LAYOUT = {
    "per_joint": ["position", "position", "position", "rot6d", "rot6d", "rot6d", "rot6d", "rot6d", "rot6d",
                  "velocity", "velocity", "velocity", "angvel6d", "angvel6d", "angvel6d", "angvel6d",
                  "angvel6d", "angvel6d"],
    "joints": ["head", "left_wrist", "right_wrist"],
    "grouping": "per joint: [p(3), R 6D(6), v m/s(3), 6D of R[t-1]^T R[t](6)] for head, left wrist, right wrist",
    "frame": "canonical window frame: head at the last frame at x = z = 0, its heading along +Z",
    "rot6d": "first two columns of the rotation matrix: [m00, m10, m20, m01, m11, m21]",
}


def random_inputs(kind: str, batch: int, window: int, seed: int = 0) -> dict[str, np.ndarray]:
    """A feed of the exported model's inputs with random values (for tracing, checks and timing)."""
    rng = np.random.default_rng(seed)
    cond = rng.normal(0, 1, (batch, window, CONDITION_DIM)).astype(np.float32)
    if kind == "regression":
        return {"cond": cond}
    return {"x_t": rng.normal(0, 1, (batch, window, POSE_DIM)).astype(np.float32),
            "timestep": rng.integers(0, 1000, batch).astype(np.float32), "cond": cond}


def export_model(checkpoint: str | Path, out_dir: str | Path, name: str | None = None,
                 use_ema: bool = True) -> tuple[Path, Path, float]:
    model, meta = load_weights(checkpoint, use_ema)
    meta = {**meta, "weights": "ema" if use_ema else "model"}
    kind, window = meta["kind"], meta["window"]
    name = name or ("bodiffusion" if kind == "diffusion" else "regression")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    onnx_path, json_path = out_dir / f"{name}.onnx", out_dir / f"{name}.json"
    example = {k: torch.from_numpy(v) for k, v in random_inputs(kind, 2, window).items()}
    batch = torch.export.Dim("batch", min=1, max=4096)
    dynamic = {k: {0: batch} for k in example}
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp) / "model.onnx"
        torch.onnx.export(model, tuple(example.values()), str(tmp_path), dynamo=True, opset_version=OPSET,
                          input_names=list(example), output_names=["motion" if kind == "regression" else "output"],
                          dynamic_shapes=tuple(dynamic.values()), external_data=False)
        diff = verify(model, tmp_path, kind, window)
        onnx_path.write_bytes(tmp_path.read_bytes())
    write_sidecar(json_path, {**sidecar(meta, name), **_kept_contact_model(json_path)})
    return onnx_path, json_path, diff


def _kept_contact_model(json_path: Path) -> dict:
    """The contact model that the sidecar being replaced names, where it is still beside it: a body model
    re-exported keeps the foot stage's estimator (`contact export` names it)."""
    old = json.loads(json_path.read_text()) if json_path.exists() else {}
    contact = old.get("contact_model")
    return {"contact_model": contact} if contact and (json_path.parent / contact).exists() else {}


def files_by_backend(meta: dict, folder: Path) -> dict:
    """Every file beside a body model's sidecar that the page's worker loads on each backend, in its
    order, with its size (the library's progress counts against it): the graph (on WASM the int8
    `wasm_variant`), then the contact model's sidecar and graph. web/lib/model/models.ts checks it."""
    graph = f"{meta['name']}.onnx"
    contact = [meta["contact_model"].removesuffix(".onnx") + ".json", meta["contact_model"]] if meta.get("contact_model") else []
    graphs = {"webgpu": graph, "wasm": meta.get("wasm_variant", graph)}
    return {backend: [{"name": f, "bytes": (folder / f).stat().st_size} for f in (first, *contact)]
            for backend, first in graphs.items()}


def write_sidecar(path: Path, meta: dict) -> None:
    """A body model's sidecar, its `files` (last) listed afresh from the files beside it."""
    meta = {k: v for k, v in meta.items() if k != "files"}
    path.write_text(json.dumps({**meta, "files": files_by_backend(meta, path.parent)}, indent=1))


def verify(model: torch.nn.Module, onnx_path: Path, kind: str, window: int) -> float:
    """Largest |onnxruntime − torch| over random inputs at batch 1 and 5; raises if over
    MAX_DIFF × max(1, the largest |output|)."""
    session = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    worst, scale = 0.0, 1.0
    for batch, seed in ((1, 1), (5, 2)):
        feed = random_inputs(kind, batch, window, seed)
        with torch.no_grad():
            ref = model(*(torch.from_numpy(v) for v in feed.values())).numpy()
        got = session.run(None, feed)[0]
        worst = max(worst, float(np.max(np.abs(got - ref))))
        scale = max(scale, float(np.max(np.abs(ref))))
    if not worst < MAX_DIFF * scale:
        raise RuntimeError(f"exported model differs from torch by {worst:.2e} (limit {MAX_DIFF:g} × {scale:.3g})")
    return worst


def trained_on(final_fit: bool = False, fit_performers: list[str] | None = None) -> str:
    """What a model was fitted to, for its sidecar and the card: after a final fit the validation split
    is no measure of it."""
    if final_fit:
        return "train + val (final fit)"
    return "train + " + ", ".join(fit_performers) if fit_performers else "train"


def sidecar(meta: dict, name: str) -> dict:
    skeleton = Skeleton.load()
    out = {
        "format": SIDECAR_FORMAT,
        "name": name,
        "kind": meta["kind"],
        "model": meta["model"],
        "parameters": meta["parameters"],
        "trained_steps": meta["step"],
        "trained_hours": round(meta["hours"], 3),
        "weights": meta.get("weights", "ema"),
        "trained_on": trained_on(meta.get("train", {}).get("final_fit", False), meta.get("train", {}).get("fit_performers")),
        "fps": meta["fps"],
        "window": meta["window"],
        "offline_stride": OFFLINE_STRIDE,
        "inputs": ["cond"] if meta["kind"] == "regression" else ["x_t", "timestep", "cond"],
        "output": {"name": "motion" if meta["kind"] == "regression" else "output",
                   "channels_per_joint": 6 if meta["kind"] == "regression" else OUT_CHANNELS,
                   "layout": "per joint: 6D local rotation (root: in the canonical frame)" if meta["kind"] == "regression"
                   else f"per joint: {meta.get('prediction', 'epsilon')} 6D, then variance interpolation v 6D"},
        "condition_dim": CONDITION_DIM,
        "features_per_joint": FEATURES_PER_JOINT,
        "feature_layout": FEATURE_LAYOUT,
        "tracked_joints": TRACKED,
        "skeleton": {"joints": JOINT_NAMES, "parents": PARENTS, "offsets": np.round(skeleton.offsets, 6).tolist(),
                     "fingerprint": skeleton.fingerprint()},
    }
    if meta["kind"] == "diffusion":
        schedule = GaussianDiffusion.of(meta).schedule()
        out["diffusion"] = {**schedule, "sampler": "ddim", "default_steps": DEFAULT_STEPS[schedule["prediction"]],
                            "default_samples": DEFAULT_SAMPLES[schedule["prediction"]],
                            "default_mirror": DEFAULT_MIRROR[schedule["prediction"]], "eta": 0.0,
                            "fixed_noise": FIXED_NOISE[schedule["prediction"]]}
    return out


def export_contact(checkpoint: str | Path, out_dir: str | Path, name: str = "contact",
                   body_models: tuple[str, ...] = ("bodiffusion", "regression")) -> tuple[Path, Path, float]:
    """The foot-contact estimator → `<name>.onnx` (cond (B, W, 54) → contact (B, 4), probabilities) and
    its sidecar; the sidecars of `body_models` in `out_dir` then name it as their `contact_model`."""
    from ..model.contact import CONTACT_HEIGHT_M, CONTACT_SPEED_M_S
    from ..model.train_contact import load_contact

    model, meta = load_contact(checkpoint)
    probabilities = torch.nn.Sequential(model, torch.nn.Sigmoid()).eval()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    onnx_path, json_path = out_dir / f"{name}.onnx", out_dir / f"{name}.json"
    example = torch.from_numpy(random_inputs("regression", 2, meta["window"])["cond"])
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp) / "contact.onnx"
        torch.onnx.export(probabilities, (example,), str(tmp_path), dynamo=True, opset_version=OPSET,
                          input_names=["cond"], output_names=["contact"],
                          dynamic_shapes=({0: torch.export.Dim("batch", min=1, max=4096)},), external_data=False)
        diff = verify(probabilities, tmp_path, "regression", meta["window"])
        onnx_path.write_bytes(tmp_path.read_bytes())
    json_path.write_text(json.dumps({
        "format": SIDECAR_FORMAT, "name": name, "kind": "contact", "fps": meta["fps"], "window": meta["window"],
        "parameters": sum(p.numel() for p in model.parameters()), "trained_steps": meta["step"],
        "trained_hours": round(meta["hours"], 3),
        "trained_on": trained_on(meta.get("final_fit", False), meta.get("fit_performers")),
        "inputs": ["cond"], "condition_dim": CONDITION_DIM,
        "output": {"name": "contact", "joints": [JOINT_NAMES[j] for j in (7, 8, 10, 11)],
                   "meaning": "probability that the joint is planted at the window's last frame"},
        "planted": {"speed_below_m_s": CONTACT_SPEED_M_S, "height_below_m": CONTACT_HEIGHT_M.tolist()},
        # Of the validation windows it did not train on (none after a final fit).
        "validation": {} if meta.get("final_fit") else
        {k: round(meta[k], 2) for k in ("contact_fcacc", "contact_f1") if k in meta},
    }, indent=1))
    for body in (out_dir / f"{m}.json" for m in body_models):
        if body.exists():
            write_sidecar(body, {**json.loads(body.read_text()), "contact_model": onnx_path.name})
    return onnx_path, json_path, diff
