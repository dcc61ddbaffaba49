"""From 3-point tracking of any length to a full-body motion, window by window.

A predictor maps conditions (N, W, 54) to motions (N, W, 132): the diffusion model through DDIM,
the regression baseline directly, or the trivial standing body; each runs on torch or on an
ONNX session. Long sequences are cut into windows of W frames (the sequence's first frame is
repeated in front, so that the first frames have windows too):
- offline: windows every `stride` frames (20) and one ending at the last frame, blended where they
  overlap with tent weights, in the world frame;
- online (causal): one window ending at each frame, whose last frame is the output — what live
  tracking gets.
Online, the diffusion model's noise belongs to frames, not to windows: each frame has its own
draw (from the seed and its frame number), the same in every window that holds it. Windows one
frame apart then start from the same noise shifted by a frame, and give neighbouring motions;
independent draws per window made each online frame a different sample of the body (jitter 75 at
5 steps), and one noise for every window pinned the last frame to a noise-determined pose (MPJPE
15 cm). Offline windows each draw their own (`default_noise`). Starting each online window from
the previous one's output, shifted a frame and noised to an intermediate step, drifted (10 steps,
validation subset: from t = 500 MPJPE 15.5 cm, from t = 800 8.47 cm and jitter 10.1, against
8.01 / 11.4 cold), so windows stay independent; the page smooths online poses instead (smoothing.py).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch

from ..core.features import condition, heading, mirror_condition, mirror_motion
from ..core.rotations import axis_rotation, matrix_to_6d, sixd_to_matrix, yaw_rotation
from ..core.skeleton import NUM_JOINTS, Skeleton
from ..model.diffusion import GaussianDiffusion
from ..model.dit import POSE_DIM
from ..model.noise import frame_noise
from .reach import reach_tracking
from .smoothing import OneEuro, smooth_sequence

OFFLINE_STRIDE = 20


class Predictor:
    window: int
    fps: float
    # The model is sampled with one noise for every window wherever it runs (its sidecar's `fixed_noise`).
    fixed_noise: bool = False

    def predict(self, cond: np.ndarray, frames: np.ndarray) -> np.ndarray:
        """Motions (N, W, 132) for the conditions (N, W, 54) of windows whose frames are numbered
        `frames` (N, W); a model that samples takes each frame's noise from its number."""
        raise NotImplementedError


def numbered(starts: np.ndarray, window: int) -> np.ndarray:
    """The frame numbers (N, W) of windows whose first frames are numbered `starts` (N,)."""
    return np.asarray(starts)[:, None] + np.arange(window)


def _batched(fn, cond: np.ndarray, frames: np.ndarray, batch: int) -> np.ndarray:
    return np.concatenate([fn(cond[i:i + batch], frames[i:i + batch]) for i in range(0, len(cond), batch)]) \
        if len(cond) else np.zeros((0, cond.shape[1], POSE_DIM), np.float32)


class _TorchDenoiser:
    def __init__(self, module):
        self.module = module

    def __call__(self, x, t, cond):
        return self.module(x, t, cond)


class _OnnxDenoiser:
    def __init__(self, session):
        self.session = session

    def __call__(self, x, t, cond):
        out = self.session.run(["output"], {"x_t": x.numpy(), "timestep": t.numpy().astype(np.float32),
                                            "cond": cond.numpy()})[0]
        return torch.from_numpy(out)


@dataclass
class DiffusionPredictor(Predictor):
    """DDIM with `steps` respaced steps and η; a window's motion is the mean of `samples` samples
    (a Monte-Carlo estimate of the posterior mean: less error and jitter than one sample, `samples`
    times the work). The noise comes from `seed`, the sample's index and the frame numbers."""

    denoiser: object
    diffusion: GaussianDiffusion
    window: int
    fps: float
    steps: int = 50
    eta: float = 0.0
    samples: int = 1
    seed: int = 0
    batch: int = 256
    fixed_noise: bool = False

    def predict(self, cond: np.ndarray, frames: np.ndarray) -> np.ndarray:
        if self.samples < 1:
            raise ValueError(f"samples must be at least 1, got {self.samples}")
        draws = 1 + self.steps if self.eta > 0 else 1  # x_T, then fresh noise for every step
        k = self.samples

        def run(c, numbers):
            noise = torch.cat([frame_noise(self.seed, numbers, draws, s) for s in range(k)], dim=1)  # samples × windows
            x = self.diffusion.ddim_sample(self.denoiser, torch.from_numpy(c.astype(np.float32)).repeat(k, 1, 1),
                                           self.steps, self.eta, noise=noise[0], step_noise=list(noise[1:]))
            return x.reshape(k, len(c), *x.shape[1:]).mean(dim=0).numpy()
        with torch.no_grad():
            return _batched(run, cond, np.asarray(frames), max(1, self.batch // k))


@dataclass
class RegressionPredictor(Predictor):
    model: object  # torch RegressionModel or onnxruntime session
    window: int
    fps: float
    batch: int = 256

    def predict(self, cond: np.ndarray, frames: np.ndarray) -> np.ndarray:
        def run(c, _):
            c = c.astype(np.float32)
            if isinstance(self.model, torch.nn.Module):
                return self.model(torch.from_numpy(c)).numpy()
            return self.model.run(["motion"], {"cond": c})[0]
        with torch.no_grad():
            return _batched(run, cond, np.asarray(frames), self.batch)


@dataclass
class MirrorAveraged(Predictor):
    """Each window's motion the mean of `inner`'s on the tracking and on its mirror image (left and right
    swapped), mirrored back: both models are trained on mirrored windows too, and where a pose is a guess
    their guesses of a motion and of its mirror image differ, so that the mean errs less than either (as
    the page shows the body, whole validation split: BoDiffusion 4.52 → 4.45 cm at the cost of the second
    of its two samples, which hardly differed, the regression 4.80 → 4.59; the model card's *The mirror image*). Twice `inner`'s forwards, each window beside its mirror image in
    one call as the page runs them (as many windows a call as `inner` runs, twice over: an int8 graph, one
    window a call, scales its activations over a call's whole input, so the pairing must be the page's)."""

    inner: Predictor

    def __post_init__(self):
        self.window, self.fps, self.fixed_noise = self.inner.window, self.inner.fps, self.inner.fixed_noise
        if hasattr(self.inner, "batch"):  # its calls take whole pairs: twice the windows (and their samples)
            k = getattr(self.inner, "samples", 1)
            self.inner = replace(self.inner, batch=2 * max(1, self.inner.batch // k) * k)

    def predict(self, cond: np.ndarray, frames: np.ndarray) -> np.ndarray:
        pairs = np.stack([cond, mirror_condition(cond)], axis=1).reshape(2 * len(cond), *cond.shape[1:])
        out = self.inner.predict(pairs, np.repeat(np.asarray(frames), 2, axis=0))
        out = out.reshape(len(cond), 2, *out.shape[1:])
        return (out[:, 0] + mirror_motion(out[:, 1])) / 2


@dataclass
class StandingPredictor(Predictor):
    """The trivial baseline: a body standing straight with its arms down, facing where the head
    faces (its pelvis then hangs under the head like every prediction's)."""

    window: int = 41
    fps: float = 30.0

    def predict(self, cond: np.ndarray, frames: np.ndarray) -> np.ndarray:
        local = np.broadcast_to(np.eye(3), cond.shape[:2] + (NUM_JOINTS, 3, 3)).copy()
        local[..., 16, :, :] = axis_rotation("Z", np.deg2rad(-75.0))  # left upper arm down
        local[..., 17, :, :] = axis_rotation("Z", np.deg2rad(75.0))
        head_rot = sixd_to_matrix(cond[..., 3:9])  # canonical head rotation → the body's facing
        local[..., 0, :, :] = yaw_rotation(heading(head_rot))
        return matrix_to_6d(local).reshape(cond.shape[:2] + (NUM_JOINTS * 6,)).astype(np.float32)


@dataclass
class ContactEstimator:
    """The foot-contact estimator (model/contact.py) on torch or an ONNX session: conditions (N, W, 54)
    → probabilities (N, 4) that the left and right ankle and toe are planted at each window's last frame."""

    model: object
    window: int = 41
    fps: float = 30.0
    batch: int = 1024

    def predict(self, cond: np.ndarray) -> np.ndarray:
        def run(c, _):
            c = c.astype(np.float32)
            if isinstance(self.model, torch.nn.Module):
                return torch.sigmoid(self.model(torch.from_numpy(c))).numpy()
            return self.model.run(["contact"], {"cond": c})[0]
        with torch.no_grad():
            return _batched(run, cond, np.zeros(len(cond), int), self.batch)

    @classmethod
    def load(cls, path: str) -> "ContactEstimator":
        """A contact checkpoint (.safetensors) or its export (.onnx, with its .json sidecar)."""
        if path.endswith(".onnx"):
            import onnxruntime as ort
            meta = json.loads(Path(path).with_suffix(".json").read_text())
            opts = ort.SessionOptions()
            opts.intra_op_num_threads = torch.get_num_threads()
            return cls(ort.InferenceSession(path, opts, providers=["CPUExecutionProvider"]), meta["window"], meta["fps"])
        from ..model.train_contact import load_contact
        model, meta = load_contact(path)
        return cls(model, meta["window"], meta["fps"])


def contact_estimates(estimator: ContactEstimator, track_rot: np.ndarray, track_pos: np.ndarray) -> np.ndarray:
    """Tracking (F, 3, 3, 3), (F, 3, 3) → contact probabilities (F, 4), each from the causal window ending at its frame."""
    rot, pos, pad = _front_padded(track_rot, track_pos, estimator.window)
    cond, _ = _window_conditions(rot, pos, estimator.fps, np.arange(track_rot.shape[0]) + pad, estimator.window)
    return estimator.predict(cond)


def load_predictor(path: str, steps: int = 50, eta: float = 0.0, seed: int = 0, samples: int = 1,
                   mirror: bool = False) -> Predictor:
    """A checkpoint (.safetensors), an exported model (.onnx with its .json sidecar, or the int8
    variant its sidecar names) or 'standing'; with `mirror`, averaged with its mirror image's (MirrorAveraged)."""
    predictor = _load_predictor(path, steps, eta, seed, samples)
    return MirrorAveraged(predictor) if mirror else predictor


def _load_predictor(path: str, steps: int, eta: float, seed: int, samples: int) -> Predictor:
    if path == "standing":
        return StandingPredictor()
    if path.endswith(".onnx"):
        import onnxruntime as ort
        meta = json.loads(_sidecar_of(Path(path)).read_text())
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = torch.get_num_threads()  # as many as torch was given (--threads)
        session = ort.InferenceSession(path, opts, providers=["CPUExecutionProvider"])
        if meta["kind"] == "regression":
            return RegressionPredictor(session, meta["window"], meta["fps"])
        # The sidecar's WASM variant is dynamically quantised (browser/quantize.py): it scales its activations
        # over the whole input tensor, so that a window's output depends on the windows batched with it: run
        # each alone, as the page does (3 clips a source, 2 steps, online: Bandai 4.59 cm alone against 4.68
        # in batches of 256).
        batch = 1 if meta.get("wasm_variant") == Path(path).name else DiffusionPredictor.batch
        return DiffusionPredictor(_OnnxDenoiser(session), GaussianDiffusion.of(meta["diffusion"]), meta["window"],
                                  meta["fps"], steps, eta, samples, seed, batch, meta["diffusion"].get("fixed_noise", False))
    from ..model.train import load_weights
    model, meta = load_weights(path)
    if meta["kind"] == "regression":
        return RegressionPredictor(model, meta["window"], meta["fps"])
    diffusion = GaussianDiffusion.of(meta)
    return DiffusionPredictor(_TorchDenoiser(model), diffusion, meta["window"], meta["fps"],
                              steps, eta, samples, seed, fixed_noise=FIXED_NOISE[diffusion.prediction])


def _sidecar_of(onnx_path: Path) -> Path:
    """`X.onnx` → `X.json`; a variant `X.int8.onnx` → the `X.json` that names it as its `wasm_variant`."""
    own = onnx_path.with_suffix(".json")
    if own.exists():
        return own
    base = onnx_path.with_name(onnx_path.name.split(".")[0] + ".json")
    if base.exists() and json.loads(base.read_text()).get("wasm_variant") == onnx_path.name:
        return base
    raise FileNotFoundError(f"{onnx_path}: no sidecar ({own.name}, or a {base.name} that names it as its variant)")


def _front_padded(track_rot, track_pos, window):
    """The tracking with its first frame repeated `window` times in front: every frame has a whole
    window ending at it (and a frame before, for velocities)."""
    return (np.concatenate([np.repeat(track_rot[:1], window, axis=0), track_rot]),
            np.concatenate([np.repeat(track_pos[:1], window, axis=0), track_pos]), window)


def _window_conditions(track_rot, track_pos, fps, ends, window):
    """Windows ending at `ends` of the front-padded tracking → conditions, canonical rotations."""
    idx = ends[:, None] + np.arange(-window, 1)  # W + 1 frames: one before, for velocities
    cond, rot_c, _ = condition(track_rot[idx], track_pos[idx], fps)
    return cond, rot_c


def _to_world_6d(motion: np.ndarray, rot_c: np.ndarray) -> np.ndarray:
    """Windows' 6D motions (N, W, 132), root in their canonical frame → root in the world."""
    m = sixd_to_matrix(motion.reshape(*motion.shape[:2], NUM_JOINTS, 6).astype(np.float64))
    m[:, :, 0] = np.swapaxes(rot_c, -1, -2)[:, None] @ m[:, :, 0]
    return matrix_to_6d(m)


# per-frame: each frame its own noise, the same in every window holding it; per-window: each window a draw of
# its own; fixed: every window the same draw (its frames numbered from the window's start), so that an
# online model that reads its noise gives one sample's body throughout, where a noise that moves with the
# frames makes it jitter (EDM-model, validation subset, as shown: jitter 0.91 against 1.31 per frame);
# constant: one noise pose for every frame of every window, so that nothing in the noise moves along a
# window either — what offline windows, every frame of which is drawn, need from such a model.
NOISE_SCHEMES = ("per-frame", "per-window", "fixed", "constant")


# A model that reads its noise (an edm-model's x̂0 starts from x_t) is sampled with one noise for every
# window; the others with their mode's own (`default_noise`).
FIXED_NOISE = {"epsilon": False, "x0": False, "edm": True}


def default_noise(mode: str, fixed: bool = False) -> str:
    """For a model sampled with one noise (`FIXED_NOISE`): online `fixed`, offline `constant` (EDM-model,
    2 370 steps, validation subset, offline, 1 step × 2 samples: jitter 3.47 fixed, 1.17 constant, MPJPE
    4.46 / 4.49 cm; online as shown fixed is the better body, 4.69 against 4.76 cm). Otherwise online,
    per frame (the module's docstring says why); offline, per window: blended windows of independent draws
    average out, where shared frames' noise would correlate them (training clips, 10 steps: MPJPE 7.38 cm
    per window against 7.69 per frame, jitter alike)."""
    if fixed:
        return "fixed" if mode == "online" else "constant"
    return "per-frame" if mode == "online" else "per-window"


def noise_numbers(noise: str, firsts: np.ndarray, window: int) -> np.ndarray:
    """The frame numbers (N, W) that windows whose first frames are numbered `firsts` (N,) take their noise
    from under a scheme of NOISE_SCHEMES: per-frame their own frames', per-window k · W … for window k,
    fixed 0 … W − 1 in every one, constant 0 throughout."""
    if noise not in NOISE_SCHEMES:
        raise ValueError(f"noise must be one of {', '.join(NOISE_SCHEMES)}, not {noise!r}")
    firsts = np.asarray(firsts, np.int64)
    if noise == "constant":
        return np.zeros((len(firsts), window), np.int64)
    return numbered({"per-frame": firsts, "per-window": np.arange(len(firsts)) * window,
                     "fixed": np.zeros(len(firsts), np.int64)}[noise], window)


def synthesize(predictor: Predictor, skeleton: Skeleton, track_rot: np.ndarray, track_pos: np.ndarray,
               mode: str = "offline", noise: str | None = None,
               smoothing: OneEuro | None = None, reach: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Tracking (F, 3, 3, 3) rotations and (F, 3, 3) positions → local rotations (F, 22, 3, 3), root (F, 3).
    `noise`: one of NOISE_SCHEMES; by default the model's or its mode's own (`default_noise`). `smoothing` (online only): the 1€ filter on the poses, as the live page has it.
    `reach`: the head and wrists put at their tracking (reach.py), as the page has it. The page's foot stage
    comes after this (feet.py's `place_feet`, on `contact_estimates`)."""
    noise = noise or default_noise(mode, predictor.fixed_noise)
    if smoothing is not None and mode != "online":
        raise ValueError("smoothing is for online synthesis (offline windows are blended already)")
    w, frames = predictor.window, track_rot.shape[0]
    rot, pos, pad = _front_padded(track_rot, track_pos, w)
    if mode == "online":
        ends = np.arange(frames) + pad
    elif mode == "offline":
        last = frames - 1 + pad
        ends = np.arange(min(pad + w - 1, last), last + 1, OFFLINE_STRIDE)  # the first covers frames 0 … W − 1
        if ends[-1] != last:
            ends = np.append(ends, last)
    else:
        raise ValueError(f"mode must be offline or online, not {mode!r}")
    # Frames are numbered from the first tracking frame (the padding gets −W … −1).
    numbers = noise_numbers(noise, ends - w + 1 - pad, w)
    cond, rot_c = _window_conditions(rot, pos, predictor.fps, ends, w)
    world = _to_world_6d(predictor.predict(cond, numbers), rot_c)
    if mode == "online":
        six = world[:, -1] if smoothing is None else smooth_sequence(world[:, -1], predictor.fps, smoothing)
    else:
        tent = np.minimum(np.arange(1, w + 1), np.arange(w, 0, -1)).astype(np.float64)
        acc = np.zeros((frames + pad, NUM_JOINTS, 6))
        weight = np.zeros(frames + pad)
        for k, e in enumerate(ends):
            acc[e - w + 1:e + 1] += tent[:, None, None] * world[k]
            weight[e - w + 1:e + 1] += tent
        six = acc[pad:] / weight[pad:, None, None]
    local = sixd_to_matrix(six)
    glob, _ = skeleton.forward_kinematics(local, np.zeros((frames, 3)))
    root = track_pos[:, 0] + skeleton.head_to_pelvis(glob)
    if reach:
        local = reach_tracking(skeleton, local, root, track_rot, track_pos)
    return local, root
