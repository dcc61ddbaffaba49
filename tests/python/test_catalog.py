from pathlib import Path

from bodiffusion.data.catalog import list_clips

from synthetic import bvh_text, random_motion, write_bvh
from bodiffusion.core.skeleton import Skeleton


def make_folder(root: Path, with_manifest: bool) -> Path:
    local, pos = random_motion(10)
    text = bvh_text(Skeleton.load(), local, pos)
    for rel in ("cmu/02/02_01.bvh.gz", "cmu/05/05_01.bvh.gz", "cmu/61/61_01.bvh.gz"):
        write_bvh(root / rel, text)
    (root / "hdm05/asf").mkdir(parents=True)
    (root / "hdm05/asf/HDM_mm.asf").write_text("")
    (root / "hdm05/amc").mkdir()
    (root / "hdm05/amc/HDM_mm_walk_001_120.amc").write_text("")
    if with_manifest:
        rows = ["split\tsource\tsubject\tclip\tpath\tframes\tfps\tskeleton\tlicence\tdescription",
                "dev\tcmu\t61\t61_01\tcmu/61/61_01.bvh.gz\t10\t120\tcgspeed-daz\tx\tsalsa [file frame time says 120 fps; CMU index says 60 fps]",
                "dev\tcmu\t05\t05_01\tcmu/05/05_01.bvh.gz\t10\t120\tcgspeed-mb2\tx\tdance"]
        (root / "MANIFEST.tsv").write_text("\n".join(rows) + "\n")
    return root


def test_manifest_gives_true_fps(tmp_path):
    clips = {c.name: c for c in list_clips(make_folder(tmp_path, True))}
    assert set(clips) == {"61_01", "05_01"}
    assert clips["61_01"].fps == 60.0 and clips["05_01"].fps is None
    assert clips["61_01"].split == "val" and clips["05_01"].split == "train"


def test_walking_without_manifest(tmp_path):
    clips = {c.name: c for c in list_clips(make_folder(tmp_path, False))}
    assert set(clips) == {"02_01", "05_01", "61_01", "HDM_mm_walk_001_120"}
    assert clips["61_01"].fps == 60.0  # CMU's index, known without a manifest
    assert clips["02_01"].source == "cmu" and clips["02_01"].subject == "02" and clips["02_01"].split == "val"
    hdm = clips["HDM_mm_walk_001_120"]
    assert hdm.subject == "mm" and hdm.asf.name == "HDM_mm.asf" and hdm.split == "val"
