"""Does the spread of a diffusion model's samples tell where the shown body is a guess?

The page's spread view draws K samples of a diffusion model around the body it shows. This measures,
on windows of a cache split, the last frame of each window (what a live user sees): the samples'
spread per joint (the norm of the per-coordinate standard deviation of head-relative positions,
cm) and how well it ranks the shown model's own error — rank correlation per joint-frame, within
each joint (averaged: is this frame's knee more uncertain than that frame's knee?), and per window
(mean over joints), and the error of the most uncertain tenth of windows against the rest.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import torch

from ..core.skeleton import NUM_JOINTS, Skeleton
from ..data.dataset import WindowCache
from ..model.pose_losses import PoseLosses
from ..model.train import Batches
from ..synthesis.inference import DiffusionPredictor, Predictor, default_noise, noise_numbers

LOWER_BODY = (1, 2, 4, 5, 7, 8, 10, 11)  # hips, knees, ankles, feet


def rank_correlation(a: np.ndarray, b: np.ndarray) -> float | None:
    """Spearman's ρ (no tie correction: the values are continuous); None where either is constant
    (samples that coincide rank nothing)."""
    if np.ptp(a) == 0 or np.ptp(b) == 0:
        return None
    ra, rb = (np.argsort(np.argsort(np.ravel(v))) for v in (a, b))
    return float(np.corrcoef(ra, rb)[0, 1])


def _last_frame_positions(motion: np.ndarray, losses: PoseLosses) -> np.ndarray:
    """Motions (N, W, 132) → head-relative joint positions of their last frame (N, 22, 3), m."""
    return losses.head_relative_positions(torch.from_numpy(np.ascontiguousarray(motion[:, -1:])))[:, 0].numpy()


def spread_report(shown: Predictor, spread: DiffusionPredictor, cache: WindowCache, skeleton: Skeleton,
                  windows: int = 1024, samples: int = 4, seed: int = 0) -> dict:
    if samples < 2:
        raise ValueError(f"a spread needs at least 2 samples, got {samples}")
    index = np.sort(np.random.default_rng(seed).choice(len(cache), min(windows, len(cache)), replace=False))
    cond, target = (t.numpy() for t in Batches(cache, skeleton, 0).sample(len(index), index))
    starts = cache.starts[index]
    # Each model's noise numbered as the page's live windows number it (one draw for every window where
    # its sidecar says fixed_noise).
    shown_frames, spread_frames = (noise_numbers(default_noise("online", m.fixed_noise), starts, cache.window)
                                   for m in (shown, spread))
    losses = PoseLosses(skeleton, cache.fps)
    truth = _last_frame_positions(target, losses)
    error = np.linalg.norm(_last_frame_positions(shown.predict(cond, shown_frames), losses) - truth, axis=-1)  # (N, 22)
    # Independent samples, each its own seed (the caller's predictor is left as it was).
    drawn = np.stack([_last_frame_positions(replace(spread, seed=seed + s, samples=1).predict(cond, spread_frames), losses)
                      for s in range(samples)])
    per_joint = np.linalg.norm(drawn.std(axis=0), axis=-1)  # (N, 22)
    per_window_spread, per_window_error = per_joint.mean(1), error.mean(1)
    uncertain = np.zeros(len(index), bool)
    uncertain[np.argsort(per_window_spread)[-max(1, len(index) // 10):]] = True
    upper = [j for j in range(NUM_JOINTS) if j not in LOWER_BODY]
    sources = np.asarray(cache.sources)[np.searchsorted(cache.clip_start, starts, side="right") - 1]
    return {
        "windows": len(index), "samples": samples, "steps": spread.steps,
        "shown_mpjpe_cm": 100 * float(error.mean()),
        "spread_cm": {"all": 100 * float(per_joint.mean()), "lower_body": 100 * float(per_joint[:, LOWER_BODY].mean()),
                      "upper_body": 100 * float(per_joint[:, upper].mean())},
        "rank_correlation": {
            "joint_frames": rank_correlation(per_joint, error),
            "within_joint": _mean_or_none([rank_correlation(per_joint[:, j], error[:, j]) for j in range(NUM_JOINTS)]),
            "windows": rank_correlation(per_window_spread, per_window_error)},
        "shown_mpjpe_cm_most_uncertain_tenth": 100 * float(per_window_error[uncertain].mean()),
        "shown_mpjpe_cm_rest": 100 * float(per_window_error[~uncertain].mean()),
        "per_source": {src: {"windows": int((sources == src).sum()),
                             "spread_cm": 100 * float(per_joint[sources == src].mean()),
                             "shown_mpjpe_cm": 100 * float(error[sources == src].mean()),
                             "rank_correlation_windows": rank_correlation(per_window_spread[sources == src],
                                                                          per_window_error[sources == src])}
                       for src in sorted(set(sources)) if (sources == src).sum() > 2},
    }


def _mean_or_none(values: list[float | None]) -> float | None:
    known = [v for v in values if v is not None]
    return float(np.mean(known)) if known else None


def print_spread_report(r: dict) -> None:
    s, c = r["spread_cm"], r["rank_correlation"]
    print(f"{r['windows']} windows, {r['samples']} samples of {r['steps']} steps; shown body MPJPE {r['shown_mpjpe_cm']:.2f} cm")
    print(f"spread {s['all']:.2f} cm (lower body {s['lower_body']:.2f}, upper {s['upper_body']:.2f})")
    rho = lambda v: "none (the samples coincide)" if v is None else f"{v:.3f}"  # noqa: E731
    print(f"rank correlation of spread with the shown body's error: joint-frames {rho(c['joint_frames'])}, "
          f"within joint {rho(c['within_joint'])}, windows {rho(c['windows'])}")
    print(f"shown MPJPE in the most uncertain tenth of windows {r['shown_mpjpe_cm_most_uncertain_tenth']:.2f} cm, "
          f"the rest {r['shown_mpjpe_cm_rest']:.2f} cm")
    for src, v in r["per_source"].items():
        print(f"  {src:10s} {v['windows']:5d} windows  spread {v['spread_cm']:.2f} cm  shown {v['shown_mpjpe_cm']:.2f} cm  "
              f"ρ(windows) {rho(v['rank_correlation_windows'])}")
