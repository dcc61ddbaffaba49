"""From 3-point tracking of any length to a full-body motion, window by window.

A predictor maps conditions (N, W, 54) to motions (N, W, 132): the diffusion model through DDIM,
the regression baseline directly, or the trivial standing body; each runs on torch or on an
ONNX session. Long sequences are cut into windows of W frames (the sequence's first frame is
repeated in front, so that the first frames have windows too):
- offline: windows every `stride` frames (20) and one ending at the last frame, blended where they
  overlap with tent weights, in the world frame;
- online (causal): one window ending at each frame, whose last frame is the output — what live
  tracking gets. Every window of a stream starts DDIM from the same noise (`same_noise`): windows
  one frame apart then give neighbouring motions, where independent draws would make each output
  frame a different sample of the body and the stream would flicker. Offline windows, 20 frames
  apart and blended, draw their own.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from .diffusion import GaussianDiffusion
from .features import condition, heading
from .rotations import axis_rotation, matrix_to_6d, sixd_to_matrix, yaw_rotation
from .skeleton import NUM_JOINTS, Skeleton

OFFLINE_STRIDE = 20


class Predictor:
    window: int
    fps: float

    def predict(self, cond: np.ndarray, same_noise: bool = False) -> np.ndarray:
        """Motions for the conditions; `same_noise`: every window samples from one noise draw."""
        raise NotImplementedError


def _batched(fn, cond: np.ndarray, batch: int) -> np.ndarray:
    return np.concatenate([fn(cond[i:i + batch]) for i in range(0, len(cond), batch)]) if len(cond) else \
        np.zeros((0, cond.shape[1], NUM_JOINTS * 6), np.float32)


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
    """DDIM with `steps` respaced steps and η; the starting noise comes from `seed`, per call."""

    denoiser: object
    window: int
    fps: float
    steps: int = 50
    eta: float = 0.0
    seed: int = 0
    batch: int = 256
    diffusion: GaussianDiffusion = field(default_factory=GaussianDiffusion)

    def predict(self, cond: np.ndarray, same_noise: bool = False) -> np.ndarray:
        diffusion = self.diffusion
        gen = torch.Generator().manual_seed(self.seed)
        one = (1, cond.shape[1], NUM_JOINTS * 6)
        shared = [torch.randn(one, generator=gen) for _ in range(self.steps + 1)] if same_noise else None

        def run(c):
            c = torch.from_numpy(c.astype(np.float32))
            if shared is None:
                return diffusion.ddim_sample(self.denoiser, c, self.steps, self.eta, generator=gen).numpy()
            noise = [z.expand(len(c), -1, -1).contiguous() for z in shared]
            return diffusion.ddim_sample(self.denoiser, c, self.steps, self.eta, noise=noise[0], step_noise=noise[1:]).numpy()
        with torch.no_grad():
            return _batched(run, cond, self.batch)


@dataclass
class RegressionPredictor(Predictor):
    model: object  # torch RegressionModel or onnxruntime session
    window: int
    fps: float
    batch: int = 256

    def predict(self, cond: np.ndarray, same_noise: bool = False) -> np.ndarray:
        def run(c):
            c = c.astype(np.float32)
            if isinstance(self.model, torch.nn.Module):
                return self.model(torch.from_numpy(c)).numpy()
            return self.model.run(["motion"], {"cond": c})[0]
        with torch.no_grad():
            return _batched(run, cond, self.batch)


@dataclass
class StandingPredictor(Predictor):
    """The trivial baseline: a body standing straight with its arms down, facing where the head
    faces (its pelvis then hangs under the head like every prediction's)."""

    window: int = 41
    fps: float = 30.0

    def predict(self, cond: np.ndarray, same_noise: bool = False) -> np.ndarray:
        local = np.broadcast_to(np.eye(3), cond.shape[:2] + (NUM_JOINTS, 3, 3)).copy()
        local[..., 16, :, :] = axis_rotation("Z", np.deg2rad(-75.0))  # left upper arm down
        local[..., 17, :, :] = axis_rotation("Z", np.deg2rad(75.0))
        head_rot = sixd_to_matrix(cond[..., 3:9])  # canonical head rotation → the body's facing
        local[..., 0, :, :] = yaw_rotation(heading(head_rot))
        return matrix_to_6d(local).reshape(cond.shape[:2] + (NUM_JOINTS * 6,)).astype(np.float32)


def load_predictor(path: str, steps: int = 50, eta: float = 0.0, seed: int = 0) -> Predictor:
    """A checkpoint (.safetensors), an exported model (.onnx with its .json sidecar) or 'standing'."""
    if path == "standing":
        return StandingPredictor()
    if path.endswith(".onnx"):
        import json

        import onnxruntime as ort
        meta = json.loads(Path(path).with_suffix(".json").read_text())
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = torch.get_num_threads()  # as many as torch was given (--threads)
        session = ort.InferenceSession(path, opts, providers=["CPUExecutionProvider"])
        if meta["kind"] == "regression":
            return RegressionPredictor(session, meta["window"], meta["fps"])
        return DiffusionPredictor(_OnnxDenoiser(session), meta["window"], meta["fps"], steps, eta, seed,
                                  diffusion=GaussianDiffusion.of(meta["diffusion"]))
    from .train import load_weights
    model, meta = load_weights(path)
    if meta["kind"] == "regression":
        return RegressionPredictor(model, meta["window"], meta["fps"])
    return DiffusionPredictor(_TorchDenoiser(model), meta["window"], meta["fps"], steps, eta, seed,
                              diffusion=GaussianDiffusion.of(meta))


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


def synthesize(predictor: Predictor, skeleton: Skeleton, track_rot: np.ndarray, track_pos: np.ndarray,
               mode: str = "offline", stream_noise: str = "shared") -> tuple[np.ndarray, np.ndarray]:
    """Tracking (F, 3, 3, 3) rotations and (F, 3, 3) positions → local rotations (F, 22, 3, 3), root (F, 3).
    `stream_noise` (online): "shared", one noise for every window, or "per-window" (for comparison)."""
    w, frames = predictor.window, track_rot.shape[0]
    pad = w  # frame 0 repeated: every output frame has a full window (and a previous frame)
    rot = np.concatenate([np.repeat(track_rot[:1], pad, axis=0), track_rot])
    pos = np.concatenate([np.repeat(track_pos[:1], pad, axis=0), track_pos])
    if mode == "online":
        ends = np.arange(frames) + pad
        cond, rot_c = _window_conditions(rot, pos, predictor.fps, ends, w)
        if stream_noise not in ("shared", "per-window"):
            raise ValueError(f"stream_noise must be shared or per-window, not {stream_noise!r}")
        six = _to_world_6d(predictor.predict(cond, same_noise=stream_noise == "shared"), rot_c)[:, -1]
    elif mode == "offline":
        last = frames - 1 + pad
        ends = np.arange(min(pad + w - 1, last), last + 1, OFFLINE_STRIDE)  # the first covers frames 0 … W − 1
        if ends[-1] != last:
            ends = np.append(ends, last)
        cond, rot_c = _window_conditions(rot, pos, predictor.fps, ends, w)
        world = _to_world_6d(predictor.predict(cond), rot_c)
        tent = np.minimum(np.arange(1, w + 1), np.arange(w, 0, -1)).astype(np.float64)
        acc = np.zeros((frames + pad, NUM_JOINTS, 6))
        weight = np.zeros(frames + pad)
        for k, e in enumerate(ends):
            acc[e - w + 1:e + 1] += tent[:, None, None] * world[k]
            weight[e - w + 1:e + 1] += tent
        six = acc[pad:] / weight[pad:, None, None]
    else:
        raise ValueError(f"mode must be offline or online, not {mode!r}")
    local = sixd_to_matrix(six)
    glob, _ = skeleton.forward_kinematics(local, np.zeros((frames, 3)))
    root = track_pos[:, 0] + skeleton.head_to_pelvis(glob)
    return local, root
