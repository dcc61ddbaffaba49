import gzip

import numpy as np
import pytest

from bodiffusion.core.rotations import euler_to_matrix
from bodiffusion.data.bvh import read_bvh
from bodiffusion.data.source import MocapFormatError

GOOD = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
  JOINT Leg
  {
    OFFSET 3 -10 0
    CHANNELS 3 Yrotation Xrotation Zrotation
    End Site
    {
      OFFSET 0 -8 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 10 20 30 0 11 0 5 6 7 40 50 60
4 5 6 0 0 0 0 12 0 0 0 0 0 0 90
"""


def write(tmp_path, text, name="clip.bvh"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_reads_channels_positions_and_end_sites(tmp_path):
    m = read_bvh(write(tmp_path, GOOD))
    assert m.names == ["Hips", "Spine", "Spine_end", "Leg", "Leg_end"]
    assert m.parents == [-1, 0, 1, 0, 3]
    assert m.end_sites == [False, False, True, False, True]
    assert m.frames == 2 and m.fps == pytest.approx(30.0, rel=1e-5)
    np.testing.assert_allclose(m.translations[0, 0], [1, 2, 3])
    np.testing.assert_allclose(m.translations[1, 1], [0, 12, 0])  # position channels replace the offset
    np.testing.assert_allclose(m.translations[0, 3], [3, -10, 0])  # no position channels: the offset
    np.testing.assert_allclose(m.rotations[0, 0], euler_to_matrix(np.array([10, 20, 30]), "ZXY"))
    np.testing.assert_allclose(m.rotations[0, 1], euler_to_matrix(np.array([5, 6, 7]), "XYZ"))
    np.testing.assert_allclose(m.rotations[0, 3], euler_to_matrix(np.array([40, 50, 60]), "YXZ"))
    # Leg rotated 90° about Z in frame 1: its end site (0, -8, 0) swings to +X.
    _, pos = m.forward_kinematics()
    np.testing.assert_allclose(pos[1, 4], np.array([4, 5, 6]) + [3, -10, 0] + [8, 0, 0], atol=1e-9)


def test_reads_gzip_by_content(tmp_path):
    path = tmp_path / "clip.bvh.gz"
    path.write_bytes(gzip.compress(GOOD.encode()))
    assert read_bvh(path).frames == 2


@pytest.mark.parametrize("edit, message, line", [
    (lambda t: t.replace("HIERARCHY\n", ""), "missing HIERARCHY", 1),
    (lambda t: t.rsplit("\n", 2)[0] + "\n", "truncated MOTION block: Frames says 2 but there are 1 rows", 28),
    (lambda t: t.replace("40 50 60\n", "40 50\n"), "wrong value count: 14 values", 28),
    (lambda t: t.replace("4 5 6 0 0 0 0 12 0 0 0 0 0 0 90", "4 5 6 0 0 0 0 12 0 0 0 0 0 0 9x0"), "non-numeric value '9x0'", 29),
    (lambda t: t.split("Frames: 2")[0] + "Frames: 0\nFrame Time: 0.03\n", "zero frames", None),
    (lambda t: t.replace("Yrotation Xrotation Zrotation", "Yrotation Xrotation Wrotation"), "unknown channel name 'Wrotation'", 18),
    (lambda t: t + "7 8 9 0 0 0 0 12 0 0 0 0 0 0 90\n", "Frames says 2 but there are 3 rows", 30),
    (lambda t: t.split("MOTION")[0], "no MOTION block", None),
    (lambda t: t.replace("Frames: 2\n", ""), "truncated MOTION block: expected 'Frames:'", None),
    (lambda t: t.rsplit("\n", 2)[0] + "\n4 5 6 0 0", "truncated MOTION block: last row has 5 of 15 values", 29),
])
def test_bad_files_name_file_line_and_problem(tmp_path, edit, message, line):
    path = write(tmp_path, edit(GOOD))
    with pytest.raises(MocapFormatError) as err:
        read_bvh(path)
    assert message in str(err.value)
    assert str(path) in str(err.value)
    if line is not None:
        assert err.value.line == line


def test_missing_file_is_a_format_error(tmp_path):
    with pytest.raises(MocapFormatError, match="cannot read file"):
        read_bvh(tmp_path / "nope.bvh")


def test_corrupt_gzip(tmp_path):
    path = tmp_path / "clip.bvh.gz"
    path.write_bytes(gzip.compress(GOOD.encode())[:40])
    with pytest.raises(MocapFormatError, match="corrupt gzip"):
        read_bvh(path)
