import numpy as np
import pytest

from bodiffusion.data.asfamc import read_amc
from bodiffusion.data.source import MocapFormatError

from conftest import MOCAP, needs_mocap

ASF = """:version 1.10
:name test
:units
  mass 1.0
  length 0.45
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name femur
     direction 0 -1 0
     length 9
     axis 0 0 90 XYZ
    dof rx ry rz
  end
  begin
     id 2
     name tibia
     direction 0 -1 0
     length 9
     axis 0 0 0 XYZ
    dof rx
  end
:hierarchy
  begin
    root femur
    femur tibia
  end
"""

AMC = """# comment
:FULLY-SPECIFIED
:DEGREES
1
root 0 20 0 0 0 0
femur 0 0 0
tibia 0
2
root 0 20 0 0 90 0
femur 90 0 0
tibia 90
"""

UNIT_M = 0.0254 / 0.45


def files(tmp_path, asf=ASF, amc=AMC):
    (tmp_path / "s.asf").write_text(asf)
    (tmp_path / "s_01.amc").write_text(amc)
    return tmp_path / "s.asf", tmp_path / "s_01.amc"


def test_bones_become_joints_at_their_start_with_units(tmp_path):
    m = read_amc(*files(tmp_path))
    assert m.names == ["root", "femur", "tibia", "tibia_end"]
    _, pos = m.forward_kinematics()
    np.testing.assert_allclose(pos[0, 0], [0, 20 * UNIT_M, 0])
    np.testing.assert_allclose(pos[0, 3], [0, 2 * UNIT_M, 0], atol=1e-9)  # 20 − 9 − 9 units


def test_dof_rotates_about_the_bone_axis_frame(tmp_path):
    # The femur's axis frame is Rz(90): its rx turns about world +Y, the bone's own length axis,
    # so the knee stays put; the tibia's rx turns about world X and swings the shin horizontal.
    m = read_amc(*files(tmp_path))
    glob, pos = m.forward_kinematics()
    knee, foot = pos[1, 2], pos[1, 3]
    np.testing.assert_allclose(np.linalg.norm(foot - knee), 9 * UNIT_M)
    assert abs(foot[1] - knee[1]) < 1e-9  # shin horizontal after the 90° knee bend
    c = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])  # Rz(90): the femur's axis frame
    np.testing.assert_allclose(m.rotations[0, 1], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(m.rotations[1, 1], c @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0.0]]) @ c.T, atol=1e-12)


@pytest.mark.parametrize("amc, message", [
    (AMC.replace("tibia 90", "tibia 90 1"), "wrong value count for tibia: 2"),
    (AMC.replace("tibia 90", "shin 90"), "unknown bone 'shin'"),
    (AMC.replace("femur 90 0 0", "femur 90 zero 0"), "non-numeric value 'zero'"),
    (AMC.replace("tibia 90\n", ""), "truncated AMC: last frame lacks bones: tibia"),
    (AMC.replace("tibia 0\n", ""), "frame 1 lacks bones: tibia"),
    (":FULLY-SPECIFIED\n:DEGREES\n", "zero frames"),
    (AMC.replace("\n2\n", "\n3\n"), "frame number 3 out of sequence"),
])
def test_bad_amc(tmp_path, amc, message):
    asf, amc_path = files(tmp_path, amc=amc)
    with pytest.raises(MocapFormatError, match=message) as err:
        read_amc(asf, amc_path)
    assert str(amc_path) in str(err.value)


def test_bad_asf(tmp_path):
    asf, amc = files(tmp_path, asf=ASF.replace("femur tibia", "femur knee"))
    with pytest.raises(MocapFormatError, match="hierarchy names unknown bone 'knee'"):
        read_amc(asf, amc)
    asf, amc = files(tmp_path, asf=ASF.replace("dof rx ry rz", "dof rx ry rw"))
    with pytest.raises(MocapFormatError, match="unknown channel name 'rw'"):
        read_amc(asf, amc)


@needs_mocap
def test_reads_hdm05():
    m = read_amc(MOCAP / "hdm05/asf/HDM_bd.asf.gz", MOCAP / "hdm05/amc/HDM_bd_depositFloorR_001_120.amc.gz")
    assert m.frames == 301 and "lhumerus" in m.names
    _, pos = m.forward_kinematics()
    height = pos[0, m.names.index("head"), 1] - pos[0, m.names.index("ltoes"), 1]
    assert 1.3 < height < 1.9  # metres, from the :units length
