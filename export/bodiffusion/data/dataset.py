"""Turning a mocap folder into cached 30 Hz clips on our skeleton, and training windows from them.

The cache holds, per split, every clip's local rotations as float32 quaternions and its root
path (compact: windows overlap almost entirely, so they are cut on the fly): `<split>.npz` with
quat (N, 22, 4), root (N, 3), clip_start (C + 1,), clip names/sources/subjects, and starts
(K,) of the windows at the configured stride. A window starting at s uses frames s … s + W:
the first only provides the velocities of the W frames that follow.
"""
from __future__ import annotations

import json
import multiprocessing
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..core.rotations import matrix_to_quat, quat_slerp, quat_to_matrix
from ..core.skeleton import Skeleton
from .catalog import ClipEntry, list_clips
from .resample import resample
from .retarget import retarget
from .source import MocapFormatError

CACHE_FORMAT = 1


@dataclass
class PreparedClip:
    entry: ClipEntry
    local_rot: np.ndarray  # (F, 22, 3, 3) at the model rate
    root_pos: np.ndarray  # (F, 3)

    @property
    def frames(self) -> int:
        return self.local_rot.shape[0]


def prepare_clip(entry: ClipEntry, skeleton: Skeleton, fps: float) -> PreparedClip:
    clip = retarget(entry.read(), skeleton)
    rot, root = resample(clip.local_rot, clip.root_pos, clip.fps, fps)
    return PreparedClip(entry, rot, root)


def map_clips(func, entries: list[ClipEntry], workers: int, desc: str):
    """Yields (entry, result or error message) in order, with a progress bar; bad files don't stop it."""
    with multiprocessing.get_context("fork").Pool(workers) if workers > 1 else _Serial() as pool:
        results = pool.imap(func, entries, chunksize=4)
        for entry, result in tqdm(zip(entries, results), total=len(entries), desc=desc, unit="clip"):
            yield entry, result


class _Serial:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def imap(self, func, items, chunksize=1):
        return map(func, items)


class _Preparer:
    def __init__(self, skeleton: Skeleton, fps: float):
        self.skeleton, self.fps = skeleton, fps

    def __call__(self, entry: ClipEntry):
        try:
            clip = prepare_clip(entry, self.skeleton, self.fps)
            return matrix_to_quat(clip.local_rot).astype(np.float32), clip.root_pos.astype(np.float32)
        except (MocapFormatError, ValueError) as err:
            return str(err)


def build_cache(mocap: str | Path, out: str | Path, skeleton: Skeleton, fps: float, window: int,
                stride: int, workers: int) -> dict:
    entries = list_clips(mocap)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    splits: dict[str, dict[str, list]] = {}
    failed, too_short = [], []
    for entry, result in map_clips(_Preparer(skeleton, fps), entries, workers, "build"):
        if isinstance(result, str):
            failed.append(result)
            continue
        quat, root = result
        if quat.shape[0] < window + 1:
            too_short.append(entry.name)
        s = splits.setdefault(entry.split, {k: [] for k in ("quat", "root", "name", "source", "subject")})
        s["quat"].append(quat)
        s["root"].append(root)
        s["name"].append(entry.name)
        s["source"].append(entry.source)
        s["subject"].append(entry.subject)
    summary = {"format": CACHE_FORMAT, "skeleton": skeleton.fingerprint(), "fps": fps, "window": window,
               "stride": stride, "failed": failed,
               "too_short_for_a_window": too_short, "splits": {}}
    for split, s in splits.items():
        lengths = np.array([q.shape[0] for q in s["quat"]])
        clip_start = np.concatenate([[0], np.cumsum(lengths)])
        starts = np.concatenate([clip_start[c] + np.arange(0, n - window, stride)
                                 for c, n in enumerate(lengths) if n >= window + 1] or [np.zeros(0, int)])
        np.savez(out / f"{split}.npz", quat=np.concatenate(s["quat"]), root=np.concatenate(s["root"]),
                 clip_start=clip_start, names=np.array(s["name"]), sources=np.array(s["source"]),
                 subjects=np.array(s["subject"]), starts=starts.astype(np.int64))
        hours = {}
        for src, n in zip(s["source"], lengths):
            hours[src] = hours.get(src, 0.0) + n / fps / 3600
        summary["splits"][split] = {"clips": len(lengths), "windows": int(len(starts)),
                                    "hours": {k: round(v, 3) for k, v in sorted(hours.items())},
                                    "subjects": sorted(set(f"{a}/{b}" for a, b in zip(s["source"], s["subject"])))}
    (out / "meta.json").write_text(json.dumps(summary, indent=1))
    return summary


def fitting_splits(train: "WindowCache", val: "WindowCache", final_fit: bool = False,
                   fit_performers: list[str] | None = None) -> tuple["WindowCache", "WindowCache"]:
    """(what a model trains on, what its validation reads) of a cache's two splits: train and val; with
    `final_fit`, train + val and val (no measure then); with `fit_performers` (validation performers,
    "source/subject"), train + their clips and the rest of val: the final fit's proxy, which says
    whether more performers help the ones still unseen."""
    if final_fit and fit_performers:
        raise ValueError("final_fit trains on the whole validation split: fit_performers would add nothing")
    if final_fit:
        return WindowCache.joined([train, val]), val
    if not fit_performers:
        return train, val
    unknown = set(fit_performers) - set(val.performers)
    if unknown:
        raise ValueError(f"fit_performers {sorted(unknown)} are not validation performers "
                         f"(those are {sorted(set(val.performers))})")
    judged = val.of_performers(set(fit_performers), keep=False)
    if not len(judged):
        raise ValueError("fit_performers name every validation performer: nothing left to judge (that is final_fit)")
    return WindowCache.joined([train, val.of_performers(set(fit_performers))]), judged


class WindowCache:
    """One split of a built cache: cut windows and their (condition, target) pairs."""

    def __init__(self, path: str | Path, skeleton: Skeleton):
        with np.load(path) as data:
            self.quat, self.root = data["quat"], data["root"]
            self.starts, self.clip_start = data["starts"], data["clip_start"]
            self.names, self.sources = list(data["names"]), list(data["sources"])
            self.subjects = list(data["subjects"])
        self.window_sources = np.array(self.sources)[np.searchsorted(self.clip_start, self.starts, side="right") - 1]
        self._draw_cdf: dict[float, np.ndarray] = {}  # per source_balance, made at its first draw
        meta = json.loads((Path(path).parent / "meta.json").read_text())
        if meta.get("format") != CACHE_FORMAT:
            raise ValueError(f"{path}: cache format {meta.get('format')!r}, expected {CACHE_FORMAT}; rebuild it")
        if meta.get("skeleton") != skeleton.fingerprint():
            raise ValueError(f"{path} was built for another skeleton.json; rebuild it with `bodiffusion data build`")
        self.window, self.fps = meta["window"], meta["fps"]

    @classmethod
    def joined(cls, caches: list["WindowCache"]) -> "WindowCache":
        """The splits of one cache as one: their clips one after another (the final fit trains on train + val)."""
        first = caches[0]
        if any((c.window, c.fps) != (first.window, first.fps) for c in caches):
            raise ValueError("only splits of one cache join: their windows or frame rates differ")
        joined = cls.__new__(cls)
        offsets = np.cumsum([0] + [len(c.quat) for c in caches[:-1]])
        joined.quat, joined.root = (np.concatenate([getattr(c, k) for c in caches]) for k in ("quat", "root"))
        joined.starts = np.concatenate([c.starts + o for c, o in zip(caches, offsets)])
        joined.clip_start = np.concatenate([c.clip_start[:-1] + o for c, o in zip(caches, offsets)] + [[len(joined.quat)]])
        joined.names, joined.sources = [n for c in caches for n in c.names], [s for c in caches for s in c.sources]
        joined.subjects = [s for c in caches for s in c.subjects]
        joined.window_sources = np.concatenate([c.window_sources for c in caches])
        joined._draw_cdf, joined.window, joined.fps = {}, first.window, first.fps
        return joined

    @property
    def performers(self) -> list[str]:
        """Each clip's "source/subject" (Bandai's subject is its dataset: it names no actors)."""
        return [f"{a}/{b}" for a, b in zip(self.sources, self.subjects)]

    def of_performers(self, performers: set[str], keep: bool = True) -> "WindowCache":
        """The clips of these performers only (keep) or all but theirs, with their windows."""
        clips = [c for c, p in enumerate(self.performers) if (p in performers) == keep]
        part = self.__class__.__new__(self.__class__)
        frames = [np.arange(self.clip_start[c], self.clip_start[c + 1]) for c in clips]
        part.quat, part.root = (getattr(self, k)[np.concatenate(frames or [np.zeros(0, int)])] for k in ("quat", "root"))
        part.clip_start = np.concatenate([[0], np.cumsum([len(f) for f in frames], dtype=np.int64)])
        clip_of_window = np.searchsorted(self.clip_start, self.starts, side="right") - 1
        starts = [self.starts[clip_of_window == c] - self.clip_start[c] + part.clip_start[i] for i, c in enumerate(clips)]
        part.starts = np.concatenate(starts or [np.zeros(0, np.int64)])
        part.names, part.sources, part.subjects = ([getattr(self, k)[c] for c in clips] for k in ("names", "sources", "subjects"))
        part.window_sources = np.array(part.sources)[np.searchsorted(part.clip_start, part.starts, side="right") - 1]
        part._draw_cdf, part.window, part.fps = {}, self.window, self.fps
        return part

    def __len__(self) -> int:
        return len(self.starts)

    def draw(self, rng: np.random.Generator, size: int, source_balance: float = 0.0) -> np.ndarray:
        """`size` random window indices. Each window is drawn with weight n^-source_balance, n the
        windows of its source: 0 draws the windows as recorded (Bandai 68 % of the training windows,
        HDM05 1.3 %), 1 every source equally often, ½ between (each source ∝ √n)."""
        if not source_balance:
            return rng.integers(0, len(self), size)
        if source_balance not in self._draw_cdf:  # once, not at every batch
            _, of_source, counts = np.unique(self.window_sources, return_inverse=True, return_counts=True)
            cdf = np.cumsum(counts[of_source] ** -float(source_balance))
            self._draw_cdf[source_balance] = cdf / cdf[-1]
        return np.searchsorted(self._draw_cdf[source_balance], rng.random(size), side="right")

    def poses(self, index: np.ndarray, speed: np.ndarray | None = None,
              history: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Local rotations (N, H + W + 1, 22, 3, 3) and root (N, H + W + 1, 3) of the windows at `index`,
        with `history` (H) frames more before each, the clip's first frame held where they reach before
        it, as online inference front-pads a clip's start. With `speed` (N,), window n is its motion
        played `speed[n]` times as fast (slerp between the cached frames), moved back within its clip
        where the faster window would run past the end, and slowed down only as far as a clip too
        short for it requires."""
        starts = self.starts[index]
        steps = np.arange(-history, self.window + 1)
        clip = np.searchsorted(self.clip_start, starts, side="right") - 1
        first, last = self.clip_start[clip], self.clip_start[clip + 1] - 1
        if speed is None:
            frames = np.maximum(starts[:, None] + steps, first[:, None])
            return quat_to_matrix(self.quat[frames].astype(np.float64)), self.root[frames].astype(np.float64)
        speed = np.minimum(speed, (last - first) / self.window)
        starts = np.maximum(first, np.minimum(starts, last - speed * self.window))
        t = np.maximum(starts[:, None] + speed[:, None] * steps, first[:, None])
        i0 = np.minimum(np.floor(t).astype(int), last[:, None] - 1)
        frac = (t - i0)[..., None]
        q0, q1 = self.quat[i0].astype(np.float64), self.quat[i0 + 1].astype(np.float64)
        root = self.root[i0] * (1 - frac) + self.root[i0 + 1] * frac
        return quat_to_matrix(quat_slerp(q0, q1, frac)), root
