"""The dsme writer end to end: two seams, two robots, into a temporary output folder."""

from __future__ import annotations

import math

import pytest
from pydantic import ValidationError

from olp_core.context import StageContext
from olp_core.testing import write_inputs
from olp_core.domain import SeamSet, WeldingConditions
from olp_core.errors import UserInputError
from olp_core.plan import plan_programs
from olp_dsme_controller.program import read_job_program, read_standard_program
from olp_dsme_controller.writer import DsmeProgramWriter


def _run(out, seams, seq, cell, block="B1", job_dir=None, **options):
    out.mkdir(parents=True, exist_ok=True)
    ctx = StageContext(cell=cell, out_dir=out, job_dir=job_dir or out)
    programs = plan_programs(seams, seq, cell, block).programs
    writer = DsmeProgramWriter(DsmeProgramWriter.Options(**options))
    return writer.run(write_inputs(programs, seams), ctx), programs


def _tree(root):
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_two_robots_end_to_end(tmp_path, kit):
    seams, seq, cell = kit.two_seam_job()
    result, programs = _run(tmp_path / "out", seams, seq, cell)
    assert result.writer == "dsme" and [w.robot for w in result.written] == ["R1", "R2"]
    assert result.written[0].files == ["dsme/B1_R1.pgm", "dsme/B1_R1.rpy", "dsme/B1_R1.rule", "dsme/B1_R1.job"]
    out = tmp_path / "out"
    assert (out / "dsme" / "conditions.sqlite").is_file()

    std = read_standard_program(out / "dsme", "B1_R1")
    assert std.unresolved_points() == [] and std.unused_points() == []
    mn = [i.mnemonic for i in std.pgm.instructions]
    assert mn == ["RHOME", "GMOVJ", "PSET", "RMOVJ", "RMOVL", "RTOUCH", "RIMOV", "RTOUCH", "RMOVL", "ARCON",
                  "RMOVL", "ARCOF", "RMOVL", "GMOVJ", "RHOME", "END"]
    assert std.pgm.instructions[9].operands == ("C01",)
    # every rule entry evaluates to the planner's point (A52: within half the 0.1 mm rounding)
    neutral = programs[0]
    for e in std.rule.entries:
        assert math.dist(e.position_mm(), neutral.point(e.name).position) <= 0.05 + 1e-9
    assert [e.code for e in std.rule.entries] == ["G52", "A52", "A52", "A52", "A52", "A52", "G52"]

    job1 = read_job_program(out / "dsme" / "B1_R1.job")
    c = job1.condition(1)
    assert (c.current_a, c.voltage_v, c.speed_mm_s, c.key, c.source) == (265.0, 28.5, 6.5, "H/6/15.5", "database")
    assert job1.block == "B1" and job1.robot == "R1" and [s.id for s in job1.seams] == ["W-1"]
    assert job1.extent_mm == (1765.3, -25.0, 20.0, 6000.0, 600.0, 384.7)
    assert job1.standard.pgm.instructions[9].args()["current_a"] == 265.0
    assert job1.standard.pgm.instructions[10].operands[1] == "V=006.5"

    # W-2 has no leg: 0.4 x 12 mm = 4.8 -> the 5 mm row of the 12-20 mm band
    job2 = read_job_program(out / "dsme" / "B1_R2.job")
    assert job2.condition(1).current_a == 250.0 and job2.condition(1).key == "H/4.8/12"
    # reversed: the weld starts at the seam's end point (y = 600) and ends at its start (y = 0)
    n2 = programs[1]
    arc_on = next(i for i, s in enumerate(n2.steps) if s.kind == "arc_on")
    assert n2.point(n2.steps[arc_on - 1].point).position == (6000.0, 600.0, 20.0)
    assert n2.point(n2.steps[arc_on + 1].point).position == (6000.0, 0.0, 20.0)


def test_byte_identical_on_a_second_run(tmp_path, kit):
    seams, seq, cell = kit.two_seam_job()
    _run(tmp_path / "a", seams, seq, cell)
    _run(tmp_path / "b", seams, seq, cell)
    a, b = _tree(tmp_path / "a"), _tree(tmp_path / "b")
    assert a.keys() == b.keys() and len(a) == 9
    assert a == b


def test_block_name_from_cad_cannot_escape(tmp_path, kit):
    seams, seq, cell = kit.two_seam_job()
    out = tmp_path / "deep" / "out"
    result, _ = _run(out, seams, seq, cell, block="../../x")
    for w in result.written:
        assert w.name in ("x_R1", "x_R2")
        for f in w.files:
            assert (out / f).resolve().is_relative_to(out.resolve())
            assert ".." not in f
    assert not list(tmp_path.glob("x_*")) and not list((tmp_path / "deep").glob("x_*"))
    assert read_job_program(out / "dsme" / "x_R1.job").block == "../../x"


def test_file_conditions_win_and_user_csv(tmp_path, kit):
    seams, seq, cell = kit.two_seam_job()
    given = WeldingConditions(current_a=270.0, voltage_v=30.0, speed_mm_s=5.0, source="file")
    s1 = seams.seams[0].model_copy(update={"conditions": given})
    seams2 = SeamSet(block="B1", classifier="t", seams=[s1, seams.seams[1]])
    (tmp_path / "job").mkdir()
    (tmp_path / "job" / "mine.csv").write_text(
        "position,leg_mm,thickness_min_mm,thickness_max_mm,passes,current_a,voltage_v,speed_mm_s\n"
        "H,5,6,20,1,244,27.0,7.5\n")
    _run(tmp_path / "out", seams2, seq, cell, job_dir=tmp_path / "job", conditions="mine.csv")
    job1 = read_job_program(tmp_path / "out" / "dsme" / "B1_R1.job")
    assert (job1.condition(1).current_a, job1.condition(1).source) == (270.0, "file")
    job2 = read_job_program(tmp_path / "out" / "dsme" / "B1_R2.job")
    assert (job2.condition(1).current_a, job2.condition(1).speed_mm_s) == (244.0, 7.5)
    # the database speed drives the weld move
    weld = [i for i in job2.standard.pgm.instructions if i.mnemonic == "RMOVL"][2]
    assert weld.operands[1] == "V=007.5"


def test_missing_condition_is_a_user_error_naming_the_seam(tmp_path, kit):
    seams, seq, cell = kit.two_seam_job()
    odd = seams.seams[1].model_copy(update={"position": "OH"})
    seams2 = SeamSet(block="B1", classifier="t", seams=[seams.seams[0], odd])
    with pytest.raises(UserInputError, match=r"seam W-2: no welding condition for position=OH leg>=4.8 mm"):
        _run(tmp_path / "out", seams2, seq, cell)


def test_options_reject_unknown_keys():
    with pytest.raises(Exception, match="extra"):
        DsmeProgramWriter.Options(split_by="robot", colour="red")
    with pytest.raises(ValidationError):
        DsmeProgramWriter.Options(split_by="seam")


def test_writer_modules_import_light():
    import subprocess
    import sys

    code = ("import sys, olp_dsme_controller.writer, olp_dsme_controller.program; "
            "print('numpy' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.strip() == "False"
