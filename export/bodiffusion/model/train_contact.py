"""`bodiffusion contact train`: the foot-contact estimator (contact.py) on the window cache.

Random windows of the train split, augmented (mirrored, time-warped, on bodies of other proportions; with
`clip_starts`, some cut as a clip's first frames are shown), labelled at their last frame from the true
motion; AdamW, binary cross-entropy, an EMA of the weights, a JSONL log, a safetensors checkpoint (EMA
weights and the optimiser's state, so that it resumes) and the validation split's contact accuracy at
every checkpoint.
"""
from __future__ import annotations

import copy
import json
import time
from pathlib import Path

import numpy as np
import torch
from safetensors.torch import load_file, save_file
from tqdm import tqdm

from ..core.features import window_sample
from ..core.skeleton import Skeleton
from ..data.clip_start import as_clip_starts
from ..data.dataset import WindowCache, fitting_splits
from ..data.proportions import calibrated_tracking, proportioned, random_scales
from ..data.tracking_noise import noisy_tracking
from .contact import SHORT_DILATIONS, WIDTH, ContactNet, contact_counts, contact_labels, contact_scores, dilations_for


class ContactBatches:
    """(condition (N, W, 54), planted (N, 4) at the last frame) of windows of the cache, each with `history`
    frames more before it (W: the cache's window and those; a clip's first frame held before it). Random windows
    are augmented as the body models' (model/train.py): mirrored half the time, played at a speed in
    [1/TIME_WARP, TIME_WARP] and posed on a body of random proportions (the labels from that body's
    own feet: a longer leg steps further), its source drawn as `source_balance` says (`WindowCache.draw`);
    with `clip_starts`, some are front-padded as a clip's first frames are online (data/clip_start.py); with
    `tracking_noise`, half are read as a headset's (data/tracking_noise.py)."""

    TIME_WARP = 1.25

    def __init__(self, cache: WindowCache, skeleton: Skeleton, seed: int, augment: bool = True,
                 source_balance: float = 0.0, clip_starts: bool = False, history: int = 0, tracking_noise: bool = False):
        self.cache, self.skeleton, self.augment, self.source_balance = cache, skeleton, augment, source_balance
        self.clip_starts, self.history, self.tracking_noise = clip_starts, history, tracking_noise
        self.window = cache.window + history  # the condition's frames
        self.rng = np.random.default_rng(seed)

    def sample(self, size: int, index: np.ndarray | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        augment = index is None and self.augment
        if index is None:
            index = self.cache.draw(self.rng, size, self.source_balance)
        speed = np.exp(self.rng.uniform(-1, 1, len(index)) * np.log(self.TIME_WARP)) if augment else None
        rot, root = self.cache.poses(index, speed, self.history)
        tracking = None
        if augment:
            flip = self.rng.random(len(index)) < 0.5
            rot[flip], root[flip] = self.skeleton.mirror(rot[flip], root[flip])
            if self.clip_starts:
                rot, root = as_clip_starts(self.rng, rot, root)
            body = proportioned(self.skeleton, random_scales(self.rng, len(index)))
            track_rot, track_pos, root = calibrated_tracking(self.skeleton, body, rot, root)
            tracking = noisy_tracking(self.rng, track_rot, track_pos) if self.tracking_noise else (track_rot, track_pos)
        cond, _ = window_sample(self.skeleton, rot, root, self.cache.fps, tracking)
        # The feet of the motion as calibrated: on our skeleton, walking the calibrated path.
        planted = contact_labels(self.skeleton, rot[:, -2:], root[:, -2:], self.cache.fps)[:, -1]
        return torch.from_numpy(cond.astype(np.float32)), torch.from_numpy(planted.astype(np.float32))


def validate(model: ContactNet, batches: ContactBatches, windows: int = 8192) -> dict:
    """Contact scores on a fixed, evenly spread draw of the split's windows (the same every call),
    pooled, per source (`fcacc_<source>`: the new performers are where the estimate fails) and per
    performer (`fcacc_<source>/<subject>`)."""
    index = np.linspace(0, len(batches.cache) - 1, min(windows, len(batches.cache))).astype(int)
    logits, truth = [], []
    with torch.no_grad():
        for i in range(0, len(index), 1024):
            cond, planted = batches.sample(0, index[i:i + 1024])
            logits.append(model(cond))
            truth.append(planted)
    estimate, truth = torch.cat(logits).numpy() > 0, torch.cat(truth).numpy() > 0.5
    cache = batches.cache
    sources = cache.window_sources[index]
    performers = np.array(cache.performers)[np.searchsorted(cache.clip_start, cache.starts[index], side="right") - 1]
    return {**contact_scores(contact_counts(estimate, truth)),
            **{f"fcacc_{s}": contact_scores(contact_counts(estimate[sources == s], truth[sources == s]))["contact_fcacc"]
               for s in np.unique(sources)},
            **{f"fcacc_{p}": contact_scores(contact_counts(estimate[performers == p], truth[performers == p]))["contact_fcacc"]
               for p in np.unique(performers)}}


def _statistics(batches: ContactBatches) -> tuple[torch.Tensor, torch.Tensor]:
    cond = torch.cat([batches.sample(1024, np.arange(k, len(batches.cache), max(1, len(batches.cache) // 1024))[:1024])[0]
                      for k in range(4)]).flatten(0, 1)
    return cond.mean(dim=0), cond.std(dim=0).clamp_min(1e-3)


def train_contact(cache: str | Path, out: str | Path, minutes: float, batch_size: int = 256, lr: float = 1e-3,
                  seed: int = 0, checkpoint_every: int = 200, source_balance: float = 0.0, max_steps: int | None = None,
                  final_fit: bool = False, fit_performers: list[str] | None = None, clip_starts: bool = False,
                  history: int = 0, tracking_noise: bool = False, width: int = WIDTH) -> Path:
    """Trains for `minutes` of this run or up to `max_steps`, whichever ends first; `final_fit` and
    `fit_performers` as the body models' (data.dataset.fitting_splits); `history`: frames of tracking
    it reads before the body models' window (its blocks' dilations grow to span them); `tracking_noise`: half
    the random windows read as a headset's (data/tracking_noise.py); `width`: its channels."""
    skeleton = Skeleton.load()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fit, judged = fitting_splits(WindowCache(f"{cache}/train.npz", skeleton), WindowCache(f"{cache}/val.npz", skeleton),
                                 final_fit, fit_performers)
    batches = ContactBatches(fit, skeleton, seed, source_balance=source_balance, clip_starts=clip_starts, history=history,
                             tracking_noise=tracking_noise)
    val = ContactBatches(judged, skeleton, seed, augment=False, history=history)
    torch.manual_seed(seed)  # its initial weights and dropout: another seed, another draw of the same recipe
    model = ContactNet(width, dilations_for(batches.window) if history else SHORT_DILATIONS)
    ckpt, log = out / "checkpoint.safetensors", out / "log.jsonl"
    opt = torch.optim.AdamW(model.parameters(), lr=lr, weight_decay=1e-2)
    step, hours = 0, 0.0
    if ckpt.exists():  # resume: the EMA weights carry on as the model's
        done = json.loads((out / "meta.json").read_text())
        if done["window"] != val.window:
            raise ValueError(f"{out} was trained on windows of {done['window']} frames; resume it with the same --history")
        tensors = load_file(ckpt)
        model.load_state_dict({k[4:]: v for k, v in tensors.items() if k.startswith("ema.")})
        opt_path = out / "optimizer.safetensors"
        if opt_path.exists():
            saved = load_file(opt_path)
            state = opt.state_dict()
            for i, p in enumerate(model.parameters()):
                state["state"][i] = {"step": saved[f"{i}.step"], "exp_avg": saved[f"{i}.exp_avg"], "exp_avg_sq": saved[f"{i}.exp_avg_sq"]}
            opt.load_state_dict(state)
        step, hours = done["step"], done.get("hours", 0.0)
    else:
        model.mean, model.std = _statistics(batches)
    ema = copy.deepcopy(model).requires_grad_(False).eval()  # (no dropout in what is validated and saved)
    start = time.monotonic()
    end = start + minutes * 60
    bar = tqdm(desc="contact", unit="step", initial=step)
    while time.monotonic() < end and (max_steps is None or step < max_steps):
        cond, planted = batches.sample(batch_size)
        loss = nn_loss(model(cond), planted)
        opt.zero_grad()
        loss.backward()
        opt.step()
        with torch.no_grad():
            for e, p in zip(ema.parameters(), model.parameters()):
                e.lerp_(p, 1e-2 if step < 1000 else 2e-3)
        step += 1
        bar.update(1)
        if step % checkpoint_every == 0 or time.monotonic() >= end or step == max_steps:
            scores = validate(ema, val)
            with log.open("a") as f:
                f.write(json.dumps({"step": step, "loss": float(loss.detach()), **{f"val_{k}": v for k, v in scores.items()}}) + "\n")
            bar.set_postfix(loss=f"{float(loss.detach()):.3f}", val_fcacc=f"{scores['contact_fcacc']:.1f}")
            save_file({f"ema.{k}": v.contiguous() for k, v in ema.state_dict().items()}, ckpt)
            save_file({f"{i}.{k}": v for i, s in opt.state_dict()["state"].items() for k, v in s.items()},
                      out / "optimizer.safetensors")
            (out / "meta.json").write_text(json.dumps({"kind": "contact", "step": step, "window": val.window, "dilations": list(model.dilations), "width": model.width,
                                                       "hours": hours + (time.monotonic() - start) / 3600,
                                                       "fps": val.cache.fps,
                                                       "source_balance": source_balance, "clip_starts": clip_starts, "history": history, "tracking_noise": tracking_noise,
                                                       "final_fit": final_fit,
                                                       "fit_performers": fit_performers, **scores}, indent=1))
    return ckpt


def nn_loss(logits: torch.Tensor, planted: torch.Tensor) -> torch.Tensor:
    return torch.nn.functional.binary_cross_entropy_with_logits(logits, planted)


def load_contact(path: str | Path) -> tuple[ContactNet, dict]:
    """A contact checkpoint → its EMA weights' estimator and its meta.json (window, fps, …)."""
    meta = json.loads((Path(path).parent / "meta.json").read_text())
    model = ContactNet(meta.get("width", WIDTH), tuple(meta.get("dilations", SHORT_DILATIONS)))
    model.load_state_dict({k[4:]: v for k, v in load_file(path).items() if k.startswith("ema.")})
    return model.eval(), meta

