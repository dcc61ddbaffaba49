"""Shared test vectors: Python writes them, pytest and vitest both check against them.

rotations.json: Euler → matrix, 6D ↔ matrix, quaternions, slerp, axis-angle.
fk.json: forward kinematics of hand-built poses on the shipped skeleton.
features.json: a short real clip (CMU 02_01, walking; free for all uses) cut into one window:
tracking, the 54-D condition, the canonical frame and the targets; the condition and targets of its
mirror image (Skeleton.mirror), which mirror_condition and mirror_motion must give from the original's.
sampler.json (+ tiny-denoiser.onnx/.json): DDIM through a small random-weight denoiser, for given
noise, the respaced timesteps, and the values of the frame noise generator (model/noise.py).
synthesis.json (+ tiny-regression.onnx/.json): offline and online sliding-window synthesis of the
features clip's tracking (online also through the 1€ filter, both also with the head and wrists
put at their tracking, and online mirror-averaged), the frame numbers each mode gives its windows' noise, for a model that reads
its noise (fixed_noise) and one that does not, and the 1€ filter alone, with its settings and its
defaults (which the page's DEFAULT_ONE_EURO must equal).
feet.json: the foot stage (synthesis/feet.py) on the features clip's walk, slid, lowered into the
floor and crouched, with contact probabilities that plant and lift each foot, at uneven display
steps, through a lock whose stream's warm-up ends halfway (both creeps pinned); its default settings
and floors (which web/lib/kinematics/feet.ts must equal).
"""
from __future__ import annotations

import json
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from ..core.features import condition, tracked_from_pose, window_sample
from ..core.rotations import (axis_angle_to_matrix, euler_to_matrix, matrix_to_6d, matrix_to_axis_angle,
                              matrix_to_quat, quat_slerp, quat_to_matrix, rotation_between, sixd_to_matrix)
from ..core.skeleton import NUM_JOINTS, Skeleton
from ..data.catalog import list_clips
from ..data.dataset import prepare_clip
from ..synthesis import feet
from ..synthesis.smoothing import OneEuro, OneEuroPoseFilter

FIXTURE_CLIP = "02_01"
FIXTURE_START = 20
FIXTURE_FPS = 30.0
FIXTURE_WINDOW = 41
# The filter's settings the vectors pin (its math, not the page's default); the TypeScript test uses them too.
FIXTURE_ONE_EURO = OneEuro(min_cutoff=1.0, beta=0.5, d_cutoff=1.0)
# 6D inputs a network can emit that have no rotation of their own (zero, parallel or clipped columns).
DEGENERATE_6D = [[0, 0, 0, 0, 0, 0], [1, 1, 1, 1, 1, 1], [0, 0, 0, 0, 1, 0], [1, 0, 0, 2, 0, 0], [0, 1, 0, 0, -3, 0]]


def _round(a) -> list:
    return np.round(np.asarray(a, dtype=np.float64), 9).tolist()


def rotation_vectors(rng: np.random.Generator) -> dict:
    orders = ["XYZ", "ZXY", "ZYX", "YXZ"]
    euler = [{"order": o, "deg": _round(a), "matrix": _round(euler_to_matrix(a, o))}
             for o in orders for a in rng.uniform(-180, 180, (2, 3))]
    mats = euler_to_matrix(rng.uniform(-180, 180, (6, 3)), "ZXY")
    noisy_6d = matrix_to_6d(mats) + rng.normal(0, 0.05, (6, 6))
    q0, q1 = matrix_to_quat(mats[:3]), matrix_to_quat(mats[3:])
    t = np.array([0.0, 0.3, 1.0])
    u = rng.normal(size=(4, 3))
    between = (np.concatenate([u, u[:1], u[:1]]), np.concatenate([rng.normal(size=(4, 3)), 2 * u[:1], -u[:1]]))  # … parallel, opposite
    return {
        "euler": euler,
        "matrices": _round(mats),
        "sixd": _round(matrix_to_6d(mats)),
        "noisy_sixd": _round(noisy_6d),
        "noisy_sixd_matrix": _round(sixd_to_matrix(noisy_6d)),
        "degenerate_sixd": DEGENERATE_6D,
        "degenerate_sixd_matrix": _round(sixd_to_matrix(np.array(DEGENERATE_6D, dtype=np.float64))),
        "quat": _round(matrix_to_quat(mats)),
        "quat_to_matrix": _round(quat_to_matrix(matrix_to_quat(mats))),
        "slerp": {"q0": _round(q0), "q1": _round(q1), "t": _round(t), "out": _round(quat_slerp(q0, q1, t))},
        "axis_angle": _round(matrix_to_axis_angle(mats)),
        "axis_angle_matrix": _round(axis_angle_to_matrix(matrix_to_axis_angle(mats))),
        "between": {"u": _round(between[0]), "v": _round(between[1]), "matrix": _round(rotation_between(*between))},
    }


def fk_vectors(skeleton: Skeleton, rng: np.random.Generator) -> dict:
    poses = []
    tpose = np.broadcast_to(np.eye(3), (NUM_JOINTS, 3, 3)).copy()
    bent = tpose.copy()
    bent[18] = euler_to_matrix(np.array([0.0, 90.0, 0.0]), "XYZ")  # left elbow bent forward
    bent[4] = euler_to_matrix(np.array([90.0, 0.0, 0.0]), "XYZ")  # left knee bent
    turned = bent.copy()
    turned[0] = euler_to_matrix(np.array([0.0, 135.0, 0.0]), "XYZ")
    random = euler_to_matrix(rng.uniform(-60, 60, (NUM_JOINTS, 3)), "ZXY")
    for name, local, root in (("tpose", tpose, [0, 0.96, 0]), ("bent", bent, [0.2, 0.9, -0.3]),
                              ("turned", turned, [1.0, 0.8, 2.0]), ("random", random, [-0.5, 1.0, 0.25])):
        glob_r, glob_p = skeleton.forward_kinematics(local, np.array(root, dtype=np.float64))
        poses.append({"name": name, "local_rot": _round(local), "root_pos": _round(root),
                      "global_rot": _round(glob_r), "global_pos": _round(glob_p),
                      "head_to_pelvis": _round(skeleton.head_to_pelvis(glob_r))})
    return {"offsets": _round(skeleton.offsets), "poses": poses}


def feature_vectors(mocap: str | Path, skeleton: Skeleton) -> dict:
    entry = next(e for e in list_clips(mocap) if e.name == FIXTURE_CLIP)
    clip = prepare_clip(entry, skeleton, FIXTURE_FPS)
    sl = slice(FIXTURE_START, FIXTURE_START + FIXTURE_WINDOW + 1)
    local, root = clip.local_rot[sl], clip.root_pos[sl]
    track_rot, track_pos = tracked_from_pose(skeleton, local, root)
    cond, rot_c, trans_c = condition(track_rot, track_pos, FIXTURE_FPS)
    cond2, target = window_sample(skeleton, local, root, FIXTURE_FPS)
    assert np.allclose(cond, cond2)
    mirror_cond, mirror_target = window_sample(skeleton, *skeleton.mirror(local, root), FIXTURE_FPS)
    return {
        "source": f"CMU Graphics Lab Motion Capture Database, clip {FIXTURE_CLIP} (mocap.cs.cmu.edu), "
                  f"frames {FIXTURE_START}..{FIXTURE_START + FIXTURE_WINDOW} at {FIXTURE_FPS:g} Hz on our skeleton",
        "fps": FIXTURE_FPS, "window": FIXTURE_WINDOW,
        "local_rot": _round(local), "root_pos": _round(root),
        "track_rot": _round(track_rot), "track_pos": _round(track_pos),
        "condition": _round(cond), "canonical_rot": _round(rot_c), "canonical_trans": _round(trans_c),
        "target": _round(target), "mirror_condition": _round(mirror_cond), "mirror_target": _round(mirror_target),
    }


def _random_onnx(out: Path, kind: str, name: str, seed: int) -> Path:
    """A small model of `kind` with random weights (away from adaLN-Zero's all-zero start), exported."""
    import tempfile

    import torch

    from .export_onnx import export_model
    from ..model.dit import MODEL_CONFIGS
    from ..model.train import read_checkpoint, save_checkpoint, save_untrained

    torch.manual_seed(seed)
    with tempfile.TemporaryDirectory() as tmp:
        ckpt = Path(tmp) / "model.safetensors"
        model = save_untrained(ckpt, kind, MODEL_CONFIGS["tiny"])
        for p in model.parameters():
            p.data.normal_(0, 0.05)
        _, meta = read_checkpoint(ckpt)
        if kind == "diffusion":  # a standardisation far from the identity, so that both sides must apply it
            channels = np.arange(132)
            meta.update(data_mean=_round(0.3 * np.sin(channels)), data_std=_round(0.05 + 0.2 * (1 + np.cos(channels))))
        save_checkpoint(ckpt, model, model, torch.optim.AdamW(model.parameters()), meta)
        return export_model(ckpt, out, name)[0]


def sampler_vectors(out: Path, condition_window: np.ndarray) -> dict:
    """What the Python sampler makes of one real condition window through a small random-weight
    denoiser exported to ONNX, for given noise (η = 0 and η > 0, read as an ε- and as an x̂0-model); and
    the frame noise generator's values."""
    import onnxruntime as ort
    import torch

    from ..model.diffusion import GaussianDiffusion, ddim_timesteps
    from ..synthesis.inference import _OnnxDenoiser
    from ..model.noise import frame_noise

    onnx_path = _random_onnx(out, "diffusion", "tiny-denoiser", 7)
    denoiser = _OnnxDenoiser(ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"]))
    cond = torch.from_numpy(condition_window[None].astype(np.float32))
    gen = torch.Generator().manual_seed(11)
    noise = torch.randn(1, cond.shape[1], 132, generator=gen)
    step_noise = [torch.randn(1, cond.shape[1], 132, generator=gen) for _ in range(4)]
    schedule = json.loads(onnx_path.with_suffix(".json").read_text())["diffusion"]
    cases = []
    # The same network read as an x̂0-model too (the sampler differs only in how x̂0 is had).
    for steps, eta, prediction in ((5, 0.0, "epsilon"), (4, 0.5, "epsilon"), (5, 0.0, "x0"), (4, 0.5, "x0"),
                                   (5, 0.0, "edm"), (4, 0.5, "edm")):
        diffusion = GaussianDiffusion.of({**schedule, "prediction": prediction})
        x = diffusion.ddim_sample(denoiser, cond, steps, eta, noise=noise.clone(), step_noise=step_noise)
        cases.append({"steps": steps, "eta": eta, "prediction": prediction, "output": _round(x[0].numpy())})
    frames = [-41, -1, 0, 1, 2, 30_000]  # negative numbers pad the start of an online stream
    frame_noise_case = {"seed": 3, "sample": 2, "draws": 2, "frames": frames,
                        "values": _round(frame_noise(3, np.array(frames), 2, sample=2).numpy())}
    return {"model": onnx_path.name, "condition": _round(condition_window), "noise": _round(noise[0].numpy()),
            "frame_noise": frame_noise_case,
            "step_noise": [_round(z[0].numpy()) for z in step_noise], "cases": cases,
            "timesteps": {str(n): ddim_timesteps(n).tolist() for n in (1, 2, 3, 5, 7, 10, 20, 33, 50, 1000)}}


def synthesis_vectors(out: Path, skeleton: Skeleton, track_rot: np.ndarray, track_pos: np.ndarray) -> dict:
    """Offline and online sliding-window synthesis through a small random-weight regression model
    (deterministic, so the TypeScript windowing can be compared exactly)."""
    import onnxruntime as ort

    from ..synthesis.inference import MirrorAveraged, RegressionPredictor, synthesize

    onnx_path = _random_onnx(out, "regression", "tiny-regression", 8)
    predictor = RegressionPredictor(ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"]),
                                    FIXTURE_WINDOW, FIXTURE_FPS)
    modes = {}
    for name, mode, smoothing, reach in (("offline", "offline", None, False), ("online", "online", None, False),
                                         ("online_one_euro", "online", FIXTURE_ONE_EURO, False),
                                         ("offline_reach", "offline", None, True),
                                         ("online_one_euro_reach", "online", FIXTURE_ONE_EURO, True)):
        local, root = synthesize(predictor, skeleton, track_rot, track_pos, mode, smoothing=smoothing, reach=reach)
        modes[name] = {"local_rot": _round(local), "root_pos": _round(root)}
    local, root = synthesize(MirrorAveraged(predictor), skeleton, track_rot, track_pos, "online")
    modes["online_mirror"] = {"local_rot": _round(local), "root_pos": _round(root)}
    return {"model": onnx_path.name, "modes": modes, "noise_numbers": noise_number_vectors(predictor, skeleton, track_rot, track_pos),
            "one_euro": one_euro_vectors(np.random.default_rng(7))}


class _NumberRecorder:
    """A predictor that keeps the frame numbers it is asked for (its windows' noise) and answers as `inner`."""

    def __init__(self, inner, fixed_noise: bool):
        self.inner, self.window, self.fps, self.fixed_noise = inner, inner.window, inner.fps, fixed_noise
        self.numbers: list[np.ndarray] = []

    def predict(self, cond: np.ndarray, frames: np.ndarray) -> np.ndarray:
        self.numbers.append(np.asarray(frames))
        return self.inner.predict(cond, frames)


def noise_number_vectors(predictor, skeleton: Skeleton, track_rot: np.ndarray, track_pos: np.ndarray) -> dict:
    """The frame numbers synthesize gives each window's noise, every window's in turn, offline on the
    whole clip and online on its first 30 frames, for a model that reads its noise (`fixed`) and one that
    does not: synthesis.ts must number them alike."""
    from ..synthesis.inference import synthesize

    cases = {}
    for fixed in (False, True):
        for mode, frames in (("offline", len(track_rot)), ("online", 30)):
            recorder = _NumberRecorder(predictor, fixed)
            synthesize(recorder, skeleton, track_rot[:frames], track_pos[:frames], mode)
            cases[mode + ("_fixed" if fixed else "")] = {"frames": frames, "numbers": np.concatenate(recorder.numbers).ravel().tolist()}
    return cases


def one_euro_vectors(rng: np.random.Generator) -> dict:
    """The 1€ filter alone on random 6D poses whose frame numbers skip, repeat and go back (a restart)."""
    frames = [0, 1, 2, 5, 6, 6, 7, 3, 4, 40]
    poses = np.cumsum(rng.normal(0, 0.1, (len(frames), NUM_JOINTS, 6)), axis=0)
    f = OneEuroPoseFilter(FIXTURE_FPS, FIXTURE_ONE_EURO)
    out = [f.step(p, n) for p, n in zip(poses, frames)]
    return {"fps": FIXTURE_FPS, "frames": frames, "input": _round(poses), "output": _round(out),
            "settings": asdict(FIXTURE_ONE_EURO), "defaults": asdict(OneEuro())}


def feet_vectors(skeleton: Skeleton, local_rot: np.ndarray, root_pos: np.ndarray, rng: np.random.Generator) -> dict:
    """The foot stage frame by frame on a real walk made hard for it: the body slid along, sunk 8 cm into
    the floor and dropped 30 cm more in its second half (a crouch on straight legs), each foot's contact
    switching on and off, one frame with no estimate, at display steps of 8–40 ms."""
    frames = len(local_rot)
    root = np.array(root_pos, dtype=np.float64)
    root[:, 0] += np.linspace(0.0, 0.2, frames)
    root[:, 1] -= 0.08 + np.clip(np.linspace(-0.3, 0.3, frames), 0.0, None)
    contact = np.clip(np.stack([np.sin(np.arange(frames) / 4 + k) for k in range(4)], axis=-1) + 0.5, 0, 1)
    contact = np.round(contact * rng.uniform(0.6, 1.0, contact.shape), 6)
    dt = np.round(rng.uniform(0.008, 0.04, frames), 6)
    settings = replace(feet.FootSettings(), warmup_s=float(dt.sum() / 2))
    lock = feet.FootLock(skeleton, settings)
    out = [lock.step(local_rot[i], root[i], None if i == 7 else contact[i], float(dt[i])) for i in range(frames)]
    constants = {k: getattr(feet, k) for k in ("ANKLE_FLOOR", "ANKLE_PLANTED", "TOE_FLOOR", "REACH_MARGIN", "OVERREACH",
                                                    "KNEE_HINGE_WEIGHT")}
    return {"local_rot": _round(local_rot), "root_pos": _round(root), "contact": contact.tolist(), "no_contact_frame": 7,
            "dt": dt.tolist(), "output": _round(out), "lock_settings": asdict(settings), "settings": asdict(feet.FootSettings()),
            "constants": constants}


def write_fixtures(mocap: str | Path, out: str | Path) -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(20230101)
    skeleton = Skeleton.load()
    features = feature_vectors(mocap, skeleton)
    files = {"rotations.json": rotation_vectors(rng), "fk.json": fk_vectors(skeleton, rng),
             "features.json": features,
             "sampler.json": sampler_vectors(out, np.array(features["condition"])),
             "synthesis.json": synthesis_vectors(out, skeleton, np.array(features["track_rot"]),
                                                 np.array(features["track_pos"])),
             "feet.json": feet_vectors(skeleton, np.array(features["local_rot"]), np.array(features["root_pos"]), rng)}
    paths = []
    for name, data in files.items():
        path = out / name
        path.write_text(json.dumps(data, separators=(",", ":")))
        paths.append(path)
    return paths
