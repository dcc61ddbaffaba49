"""The window cache small enough to travel to a GPU machine:
    python scripts/gpu_data.py pack   [--cache cache/data] [--out gpu/cache]   (here)
    python scripts/gpu_data.py unpack [--packed gpu/cache] [--cache cache/data] (there)

A device call sends the working tree and at most 64 MiB in all, and neither `../shared` (the mocap,
210 MB) nor `cache/` (the built cache, 200 MB of float32 quaternions) goes with it. `pack` keeps each
split's quaternions (sign-fixed to w ≥ 0) quantised to 1/8191 per component (≈ 0.01°, under the
mocap's own noise) as int16 differences along time and its roots to 0.1 mm, xz-compressed (train
about 32 MB, val 6 MB); `unpack` writes them back as `bodiffusion data build` does (float32 .npz and
meta.json), which training reads as it reads a cache built there.
"""
from __future__ import annotations

import argparse
import lzma
import shutil
from pathlib import Path

import numpy as np

QUAT_STEP = 1 / 8191
ROOT_STEP = 1e-4  # metres
SPLITS = ("train", "val")


def _packed(values: np.ndarray, step: float, dtype) -> bytes:
    q = np.round(values / step).astype(dtype)
    return lzma.compress(np.diff(q, axis=0, prepend=np.zeros_like(q[:1])).tobytes(), preset=6)


def _unpacked(data: bytes, shape: tuple, step: float, dtype) -> np.ndarray:
    q = np.cumsum(np.frombuffer(lzma.decompress(data), dtype=dtype).reshape(shape), axis=0, dtype=np.int64)
    return (q * step).astype(np.float32)


def pack(cache: Path, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    shutil.copy(cache / "meta.json", out / "meta.json")
    for split in SPLITS:
        with np.load(cache / f"{split}.npz") as d:
            quat = np.where(d["quat"][..., 3:4] < 0, -d["quat"], d["quat"])
            (out / f"{split}.quat.xz").write_bytes(_packed(quat, QUAT_STEP, np.int16))
            (out / f"{split}.root.xz").write_bytes(_packed(d["root"], ROOT_STEP, np.int32))
            np.savez_compressed(out / f"{split}.index.npz", shape=np.array(d["quat"].shape), clip_start=d["clip_start"],
                                names=d["names"], sources=d["sources"], subjects=d["subjects"], starts=d["starts"])
    print(f"packed {cache} into {out}: {sum(p.stat().st_size for p in out.iterdir()) / 2 ** 20:.1f} MiB")


def unpack(packed: Path, cache: Path) -> None:
    cache.mkdir(parents=True, exist_ok=True)
    shutil.copy(packed / "meta.json", cache / "meta.json")
    for split in SPLITS:
        with np.load(packed / f"{split}.index.npz") as index:
            shape = tuple(int(n) for n in index["shape"])
            quat = _unpacked((packed / f"{split}.quat.xz").read_bytes(), shape, QUAT_STEP, np.int16)
            quat /= np.linalg.norm(quat, axis=-1, keepdims=True)
            root = _unpacked((packed / f"{split}.root.xz").read_bytes(), (shape[0], 3), ROOT_STEP, np.int32)
            np.savez(cache / f"{split}.npz", quat=quat, root=root, clip_start=index["clip_start"], names=index["names"],
                     sources=index["sources"], subjects=index["subjects"], starts=index["starts"])
    print(f"unpacked {packed} into {cache}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("pack")
    p.add_argument("--cache", type=Path, default=Path("cache/data"))
    p.add_argument("--out", type=Path, default=Path("gpu/cache"))
    u = sub.add_parser("unpack")
    u.add_argument("--packed", type=Path, default=Path("gpu/cache"))
    u.add_argument("--cache", type=Path, default=Path("cache/data"))
    args = parser.parse_args()
    pack(args.cache, args.out) if args.command == "pack" else unpack(args.packed, args.cache)


if __name__ == "__main__":
    main()
