"""The joints-csv reader and the point-task classifier (seed 2's configurations)."""

from __future__ import annotations

import numpy as np
import pytest

from olp_core.context import StageContext
from olp_core.domain import Cell, RobotMount
from olp_core.domain.seam import GeometryClass
from olp_core.errors import CadFileError
from olp_core.kinematics.chain import kinematics_for
from olp_core.plugins import load_plugins
from olp_fanuc.joints_reader import JointsCsvReader, read_joint_table
from olp_fanuc.point_task import PointTaskClassifier
from olp_fanuc.robot_models import fanuc_m6ib

CSV = """# two configurations of a test, degrees
point,j1,j2,j3,j4,j5,j6
A,0,0,0,0,-90,0
B,10,20,-10,15,-70,25
"""


@pytest.fixture(scope="module")
def ctx_factory():
    plugins = load_plugins()

    def make(tmp_path, base=(0.0, 0.0, 450.0, 0.0)):
        cell = Cell(robots=[RobotMount(name="R1", model="fanuc_m6ib", base=base)])
        return StageContext(cell=cell, out_dir=tmp_path, plugins=plugins)

    return make


def test_reader_makes_zero_length_welds_at_the_fk_position(tmp_path, ctx_factory):
    p = tmp_path / "pts.csv"
    p.write_text(CSV)
    block = JointsCsvReader().read(p, ctx_factory(tmp_path))
    kin = kinematics_for(fanuc_m6ib())
    welds = block.welds()
    assert [w.id for w in welds] == ["PA", "PB"]
    for w, q in zip(welds, ([0, 0, 0, 0, -90, 0], [10, 20, -10, 15, -70, 25])):
        assert w.joints_deg == q and w.length_mm == 0.0 and w.source_line in (3, 4)
        seg = w.segments[0]
        assert seg.start == seg.end
        assert np.allclose(seg.start, kin.fk(q)[1][:3, 3], atol=1e-5)
    assert block.info["source"] == "two configurations of a test, degrees"
    assert JointsCsvReader.sniff(CSV.encode())


def test_classifier_places_points_with_the_mount_and_keeps_the_configuration(tmp_path, ctx_factory):
    p = tmp_path / "pts.csv"
    p.write_text(CSV)
    ctx = ctx_factory(tmp_path, base=(1000.0, 200.0, 450.0, 90.0))
    block = JointsCsvReader().read(p, ctx)
    seams = PointTaskClassifier(PointTaskClassifier.Options(approach_mm=40.0)).classify(block, ctx).seams
    a = seams[0]
    assert a.geometry_class == GeometryClass.SPOT and a.points[0].joints_deg == [0, 0, 0, 0, -90, 0]
    # at (0,0,0,0,-90,0) the flange is at (765, 0, 600) in the base frame facing down; the
    # torch TCP adds its offsets. Rotated by 90 deg about z and shifted: x -> y.
    kin = kinematics_for(fanuc_m6ib())
    t = kin.fk([0, 0, 0, 0, -90, 0])[1]
    expect = np.array([1000.0 - t[1, 3], 200.0 + t[0, 3], 450.0 + t[2, 3]])
    assert np.allclose(a.points[0].position, expect, atol=1e-5)
    z = np.array(a.torch)
    assert np.allclose(np.array(a.approach.position), np.array(a.points[0].position) - 40.0 * z, atol=1e-5)


@pytest.mark.parametrize("text,line,column,words", [
    ("point,j1,j2,j3,j4,j5,j6\nA,0,0,x,0,0,0\n", 2, 7, "j3 must be a number"),
    ("point,j1,j2,j3,j4,j5\nA,0,0,0,0,0\n", 1, None, "5 joint columns, but the robot model has 6"),
    ("point,j1,j2,j3,j4,j5,k6\n", 1, 22, "unknown column 'k6'"),
    ("point,j1,j2,j3,j4,j5,j6\nA,0,0,0,0,0,0\nA,1,1,1,1,1,1\n", 3, None, "point 'A' appears twice (first on line 2)"),
    ("point,j1,j2,j3,j4,j5,j6\nA,0,0,0,0,0\n", 2, None, "6 values, the header has 7 columns"),
    ("# nothing\n", 1, None, "no header row"),
])
def test_bad_files_give_line_numbered_errors(tmp_path, text, line, column, words):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(CadFileError) as e:
        read_joint_table(p, 6)
    assert e.value.line == line and words in e.value.message, str(e.value)
    if column is not None:
        assert e.value.column == column


def test_configuration_beyond_the_joint_limits_is_an_error(tmp_path, ctx_factory):
    p = tmp_path / "pts.csv"
    p.write_text("point,j1,j2,j3,j4,j5,j6\nA,0,0,0,0,150,0\n")
    with pytest.raises(CadFileError, match=r"pts.csv:2: point A: .*joint_5"):
        JointsCsvReader().read(p, ctx_factory(tmp_path))


@pytest.mark.parametrize("cell, message", [
    ("١٥", "j2 must be a number in degrees, not '١٥'"),
    ("１0", "j2 must be a number in degrees, not '１0'"),
    ("1_0", "j2 must be a number in degrees, not '1_0'"),
    ("nan", "j2 must be a number in degrees, not 'nan'"),
    ("99999999999999999999999", "j2 must be at most 10,000,000 in magnitude, not '99999999999999999999999'"),
])
def test_joint_values_in_ascii_digits_within_the_limit(tmp_path, cell, message):
    # issue 13: float() took non-ASCII digits and any magnitude
    p = tmp_path / "pts.csv"
    p.write_text(f"point,j1,j2,j3,j4,j5,j6\nA,0,{cell},0,0,-90,0\n", encoding="utf-8")
    with pytest.raises(CadFileError) as err:
        read_joint_table(p, 6)
    assert (err.value.line, err.value.column) == (2, 5)
    assert message in err.value.message


def test_a_fifo_is_named_and_not_opened(tmp_path):
    import os

    p = tmp_path / "pts.csv"
    os.mkfifo(p)
    with pytest.raises(CadFileError, match="not a regular file \\(a FIFO \\(named pipe\\)\\)"):
        read_joint_table(p, 6)
