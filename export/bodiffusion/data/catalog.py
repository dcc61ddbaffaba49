"""Which clips a mocap folder holds: from its MANIFEST.tsv, or found by walking it.

Also where each clip's true frame rate differs from what its file states, and which split
(train or validation) it belongs to.
"""
from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

from .asfamc import read_amc
from .bvh import read_bvh
from .source import MocapFormatError, SourceMotion

_MOTION_SUFFIXES = (".bvh", ".bvh.gz", ".amc", ".amc.gz")
# CMU's own index: the cgspeed salsa clips of subjects 60 and 61 were captured at 60 fps, though
# their files say 120. Used when a folder has no manifest to say so.
_KNOWN_TRUE_FPS = {re.compile(r"^6[01]_\d+$"): 60.0}
_MANIFEST_FPS = re.compile(r"CMU index says (\d+(?:\.\d+)?) fps")

# Validation split, by performer where the data names one. Bandai names no actors: whole styles
# (each performed as its own persona) are held out instead.
VALIDATION = {
    "bandai": {"styles": {"youthful", "happy"}},
    "cmu": {"subjects": {"02", "61"}},
    "hdm05": {"subjects": {"mm"}},
    "reactidle": {"subjects": {"014", "015"}},
}


@dataclass(frozen=True)
class ClipEntry:
    path: Path
    source: str
    subject: str
    name: str
    fps: float | None  # the true rate where it differs from the file's; None: trust the file
    description: str = ""
    asf: Path | None = None

    @property
    def split(self) -> str:
        rule = VALIDATION.get(self.source, {})
        if self.subject in rule.get("subjects", ()):
            return "val"
        if self.source == "bandai" and _bandai_style(self.name) in rule.get("styles", ()):
            return "val"
        return "train"

    def read(self) -> SourceMotion:
        suffix = "".join(self.path.suffixes[-2:]) if self.path.name.endswith(".gz") else self.path.suffix
        if suffix.startswith(".amc"):
            if self.asf is None:
                raise MocapFormatError(str(self.path), "no ASF skeleton found for this AMC file")
            motion = read_amc(self.asf, self.path)
        else:
            motion = read_bvh(self.path)
        if self.fps:
            motion.fps = self.fps
        return motion


def _bandai_style(name: str) -> str:
    parts = name.split("_")
    return parts[-2] if len(parts) >= 3 else ""


def list_clips(folder: str | Path) -> list[ClipEntry]:
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: not a folder")
    manifest = folder / "MANIFEST.tsv"
    clips = _from_manifest(folder, manifest) if manifest.exists() else _by_walking(folder)
    if not clips:
        raise FileNotFoundError(f"{folder}: no BVH or AMC clips found")
    return clips


def split_entries(folder: str | Path, split: str) -> list[ClipEntry]:
    """The clips of `folder` in `split` ("all": every clip); an error where there are none."""
    entries = [e for e in list_clips(folder) if split == "all" or e.split == split]
    if not entries:
        raise ValueError(f"{folder}: no clips in split {split!r}")
    return entries


def _from_manifest(folder: Path, manifest: Path) -> list[ClipEntry]:
    out = []
    with manifest.open(newline="") as f:
        for row in csv.DictReader(f, delimiter="\t"):
            path = folder / row["path"]
            match = _MANIFEST_FPS.search(row.get("description", ""))
            fps = float(match.group(1)) if match else None
            name = Path(row["clip"]).name
            out.append(ClipEntry(path, row["source"], row["subject"], name, fps,
                                 row.get("description", ""), _find_asf(path, folder)))
    return out


def _by_walking(folder: Path) -> list[ClipEntry]:
    out = []
    for path in sorted(folder.rglob("*")):
        if not path.is_file() or not path.name.lower().endswith(_MOTION_SUFFIXES):
            continue
        name = path.name.split(".")[0]
        source = _guess_source(path.relative_to(folder))
        fps = next((v for pat, v in _KNOWN_TRUE_FPS.items() if source == "cmu" and pat.match(name)), None)
        out.append(ClipEntry(path, source, _guess_subject(source, path, name), name, fps, "", _find_asf(path, folder)))
    return out


def _guess_source(rel: Path) -> str:
    known = {"bandai", "cmu", "hdm05", "reactidle"}
    for part in rel.parts[:-1]:
        if part.lower() in known:
            return part.lower()
    return rel.parts[0] if len(rel.parts) > 1 else "unknown"


def _guess_subject(source: str, path: Path, name: str) -> str:
    if source == "hdm05" and name.startswith("HDM_"):
        return name.split("_")[1]
    if source == "reactidle":
        return name.split("_")[0]
    return path.parent.name


def _find_asf(path: Path, root: Path) -> Path | None:
    """The ASF beside an AMC file: HDM_<actor>.asf[.gz] in the same or a sibling asf/ folder."""
    if not path.name.lower().split(".gz")[0].endswith(".amc"):
        return None
    candidates = [p for d in (path.parent, path.parent.parent / "asf", path.parent.parent)
                  for p in sorted(d.glob("*.asf*")) if p.is_file()]
    if path.name.startswith("HDM_"):
        actor = f"HDM_{path.name.split('_')[1]}."
        named = [p for p in candidates if p.name.startswith(actor)]
        if named:
            return named[0]
    stem = path.name.split("_")[0]
    same = [p for p in candidates if p.name.split(".")[0] == stem]
    return (same or candidates or [None])[0]
