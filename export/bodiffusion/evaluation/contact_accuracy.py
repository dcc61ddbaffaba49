"""`bodiffusion contact evaluate`: contact estimators on every frame of a mocap split, online, from the
tracking alone — what `evaluate --shown` scores as the stage's contact FCAcc / F1, without running a body
model (minutes, not a quarter of an hour) — each alone and, with several, their mean probability (an
ensemble: does averaging draws reach what one does not?)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..core.features import tracked_from_pose
from ..core.skeleton import Skeleton
from ..data.catalog import split_entries
from ..data.dataset import prepare_clip
from ..data.source import MocapFormatError
from ..model.contact import contact_counts, contact_labels, contact_scores
from ..synthesis.feet import FootSettings
from ..synthesis.inference import ContactEstimator, contact_estimates

MEAN = "mean"  # the report's name for the members' mean


def contact_accuracy(estimators: dict[str, ContactEstimator], mocap: str | Path, skeleton: Skeleton,
                     split: str = "val", threshold: float = FootSettings.plant_above) -> dict:
    """{"estimators": {name: {"overall": scores, "per_source": {source: scores}}}, "failed": [why]}: each
    estimator's scores (and their mean's, with several): a joint is planted where its probability is above
    `threshold` (the stage's `plant_above`), scored against the ground truth's labels on every frame after
    each clip's first; the clips that could not be read are named in "failed", as `evaluate` does."""
    if not estimators:
        raise ValueError("contact evaluate: no estimator given")
    rates = {e.fps for e in estimators.values()}
    if len(rates) != 1:
        raise ValueError(f"contact evaluate: the estimators read tracking at different rates {sorted(rates)}")
    fps = rates.pop()
    entries = split_entries(mocap, split)
    names = [*estimators, *([MEAN] if len(estimators) > 1 else [])]
    counts: dict[str, dict[str, dict]] = {n: {} for n in names}  # name → source → summed counts
    failed = []
    for entry in tqdm(entries, desc="contact evaluate", unit="clip"):
        try:
            clip = prepare_clip(entry, skeleton, fps)
        except (MocapFormatError, ValueError) as err:
            failed.append(str(err))
            continue
        track_rot, track_pos = tracked_from_pose(skeleton, clip.local_rot, clip.root_pos)
        truth = contact_labels(skeleton, clip.local_rot, clip.root_pos, fps)
        probs = {n: contact_estimates(e, track_rot, track_pos) for n, e in estimators.items()}
        if MEAN in names:
            probs[MEAN] = np.mean(list(probs.values()), axis=0)
        for n in names:
            got = contact_counts((probs[n] > threshold)[1:], truth)
            mine = counts[n].setdefault(entry.source, dict.fromkeys(got, 0))
            for k, v in got.items():
                mine[k] += v
    if not counts[names[0]]:
        raise ValueError(f"{mocap}: no clip could be read ({len(failed)} failed)")
    return {"estimators": {n: {"overall": contact_scores(_pooled(list(by.values()))),
                               "per_source": {s: contact_scores(c) for s, c in sorted(by.items())}}
                           for n, by in counts.items()},
            "failed": failed}


def _pooled(groups: list[dict]) -> dict:
    return {k: sum(g[k] for g in groups) for k in groups[0]}
