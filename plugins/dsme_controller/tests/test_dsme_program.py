"""The DSME standard program files: Fig. 3 of seed 1 round trip, each instruction, errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from olp_core.errors import ProgramFileError
from olp_dsme_controller.program import (
    Instruction, RuleEntry, format_job, format_pgm, parse_job, parse_pgm, parse_rpy, parse_rule,
    read_standard_program, write_standard_program)

FIXTURES = Path(__file__).parent / "fixtures"


def test_fig3_round_trip_is_byte_identical(tmp_path):
    program = read_standard_program(FIXTURES, "FR65-74sl")
    written = write_standard_program(tmp_path, program)
    assert [p.name for p in written] == ["FR65-74sl.pgm", "FR65-74sl.rpy", "FR65-74sl.rule"]
    for p in written:
        assert p.read_bytes() == (FIXTURES / p.name).read_bytes()


def test_fig3_contents_and_quirks():
    program = read_standard_program(FIXTURES, "FR65-74sl")
    ins = program.pgm.instructions
    assert len(ins) == 12
    assert [i.mnemonic for i in ins] == ["RHOME", "GETP", "GMOVJ", "RHOME", "RMOVJ", "GMOVJ", "GMOVJ", "GETP",
                                         "RMOVL", "RTOUCH", "RIMOV", "RTOUCH"]
    # line 009: V080.0 without '=', PLO (letter O) read as level 0, D0 dwell
    assert ins[8].operands == ("T05", "V080.0", "PLO", "D0")
    assert ins[8].args() == {"point": "T05", "speed_mm_s": 80.0, "pl": 0, "dwell_s": 0.0}
    assert ins[10].args() == {"speed_mm_s": 30.0, "dx_mm": -10.0, "dy_mm": 0.0, "dz_mm": 0.0, "frame": "BASE"}
    assert ins[11].args()["dir_z"] == -1.0 and ins[11].args()["distance_mm"] == 100.0
    assert ins[3].args() == {"speed_pct": 30.0, "home": 2}
    # T01 is used without rpy/rule entries; T06 has entries but is unused
    assert program.unresolved_points() == ["T01"]
    assert program.unused_points() == ["T06"]
    t03 = program.rpy.entries[1]
    assert t03.rpy_deg == (-180.0, -47.0, 180.0) and t03.flags == (1, 1)
    assert program.rule.entries[0].position_mm() == (2064.0, -2389.0, 1680.0)
    assert program.rule.entries[1].numbers == (2734.0, -2389.0, 44.0, 2064.0, -2389.0, 1680.0, 0.0)


def test_a52_position_offset_along_line_and_touch_shift():
    # p1 = (0,0,0), p2 = (30,0,40): unit (0.6, 0, 0.8); s = 10 mm -> (6, 0, 8)
    e = RuleEntry.a52("T09", (0, 0, 0), (30, 0, 40), 10.0)
    assert e.text() == "T09 A52 0.0 0.0 0.0 30.0 0.0 40.0 10.0"
    assert e.position_mm() == pytest.approx((6.0, 0.0, 8.0))
    # the touch shift moves p1 (and so the point); G52 points never move
    assert e.position_mm((1.5, 0.0, -2.0)) == pytest.approx((7.5, 0.0, 6.0))
    assert RuleEntry.g52("T01", (1, 2, 3)).position_mm((5, 5, 5)) == (1.0, 2.0, 3.0)
    # s = 0 is p1 itself
    assert RuleEntry.a52("T02", (1, 2, 3), (9, 9, 9), 0.0).position_mm() == (1.0, 2.0, 3.0)


def test_every_instruction_kind_parses_to_values():
    text = "\n".join([
        ":K.pgm",
        "001 RHOME V=030.0(%) HF=1",
        "002 GETP P01 1.5 -2 0 CRD=BASE",
        "003 GMOVJ T01 V=050.0(%) PL=0",
        "004 RMOVJ T02 V=030.0(%) PL=1",
        "005 PSET P00 0 0 0",
        "006 RMOVL T03 V=080.0 PL=0",
        "007 RTOUCH V=035.0 X0.707 Y-0.707 Z0 L100 P00",
        "008 RIMOV V=030.0 x=0 y=7.1 z=-2.5 CRD=TOOL",
        "009 ARCON C02",
        "010 RMOVC T04 T05 V=006.5 PL=1",
        "011 ARCOF",
        "012 ARCON C03 A=260.0 V=29.5 S=6.0 F=9.5 W=4.0",
        "013 RMOVL T05 V=005.0 PL=0 D1.5",
        "014 ARCOF",
        "015 END",
    ]) + "\n"
    pgm = parse_pgm(text, "K.pgm")
    a = [i.args() for i in pgm.instructions]
    assert a[1] == {"register": "P01", "dx_mm": 1.5, "dy_mm": -2.0, "dz_mm": 0.0, "frame": "BASE"}
    assert a[2] == {"point": "T01", "speed_pct": 50.0, "pl": 0}
    assert a[3]["pl"] == 1
    assert a[4] == {"register": "P00", "x_mm": 0.0, "y_mm": 0.0, "z_mm": 0.0}
    assert a[6] == {"speed_mm_s": 35.0, "dir_x": 0.707, "dir_y": -0.707, "dir_z": 0.0, "distance_mm": 100.0,
                    "register": "P00"}
    assert a[7] == {"speed_mm_s": 30.0, "dx_mm": 0.0, "dy_mm": 7.1, "dz_mm": -2.5, "frame": "TOOL"}
    assert a[8] == {"condition": 2}
    assert a[9] == {"via": "T04", "point": "T05", "speed_mm_s": 6.5, "pl": 1}
    assert a[11] == {"condition": 3, "current_a": 260.0, "voltage_v": 29.5, "speed_mm_s": 6.0,
                     "wire_feed_m_min": 9.5, "weave_mm": 4.0}
    assert a[12]["dwell_s"] == 1.5
    assert a[14] == {} and pgm.instructions[14].mnemonic == "END"
    assert pgm.points_used() == ["T01", "T02", "T03", "T04", "T05"]
    assert format_pgm(pgm) == text


@pytest.mark.parametrize(
    ("text", "line", "column", "fragment"),
    [
        ("001 RHOME V=030.0(%) HF=1\n", 1, 1, "missing header"),
        (":A.pgm\n001 RJUMP T01\n", 2, 5, "unknown mnemonic 'RJUMP'"),
        (":A.pgm\n001 RHOME V=03x.0(%) HF=1\n", 2, 11, "expected V=<speed, % of maximum>(%)"),
        (":A.pgm\n001 RHOME V=030.0(%) HF=1\n003 ARCOF\n", 3, 1, "out of sequence, expected 002"),
        (":A.pgm\n001 RMOVL T5 V=080.0 PL=0\n", 2, 11, "expected a teaching point"),
        (":A.pgm\n001 RTOUCH V=035.0 X1 Y0 Zq L100 P00\n", 2, 26, "expected Z<direction z>"),
        (":A.pgm\n001 RMOVJ T01 V=130.0(%) PL=0\n", 2, None, "outside 0 < V <= 100"),
        (":A.pgm\n001 ARCOF now\n", 2, 11, "unexpected operand 'now'"),
        (":A.pgm\n001 ARCON C01 A=250\n", 2, None, "needs A=, V= and S="),
        (":A.pgm\n001 RMOVJ T01 V=030.0(%)\n", 2, 26, "missing operand"),
    ],
)
def test_pgm_errors_name_file_line_and_column(text, line, column, fragment):
    with pytest.raises(ProgramFileError) as e:
        parse_pgm(text, "A.pgm")
    err = e.value
    assert (err.path, err.line, err.column) == ("A.pgm", line, column)
    assert fragment in err.message
    assert str(err).startswith(f"A.pgm:{line}")


def test_rpy_and_rule_errors():
    with pytest.raises(ProgramFileError) as e:
        parse_rpy(":A.rpy\nT02 = 180 0 0 1 1\nT02 = 90 0 0 1 1\n", "A.rpy")
    assert (e.value.line, e.value.column) == (3, 1)
    assert "duplicate teaching point T02 (first on line 2)" in e.value.message
    with pytest.raises(ProgramFileError) as e:
        parse_rpy(":A.rpy\nT02 = 180 x 0 1 1\n", "A.rpy")
    assert (e.value.line, e.value.column) == (2, 11) and "pitch" in e.value.message
    with pytest.raises(ProgramFileError) as e:
        parse_rule(":A.rule\nT02 G52 1.0 2.0 3.0\nT02 G52 1.0 2.0 3.0\n", "A.rule")
    assert e.value.line == 3 and "duplicate" in e.value.message
    with pytest.raises(ProgramFileError) as e:
        parse_rule(":A.rule\nT02 B77 1.0 2.0 3.0\n", "A.rule")
    assert (e.value.line, e.value.column) == (2, 5) and "unknown rule code 'B77'" in e.value.message
    with pytest.raises(ProgramFileError) as e:
        parse_rule(":A.rule\nT03 A52 1.0 2.0 3.0\n", "A.rule")
    assert "A52 takes 7 numbers, found 3" in e.value.message
    with pytest.raises(ProgramFileError) as e:
        parse_rule(":A.rule\nT03 G52 1.0 2,0 3.0\n", "A.rule")
    assert (e.value.line, e.value.column) == (2, 13)
    with pytest.raises(ProgramFileError) as e:
        parse_rule(":A.rpy\nT03 G52 1.0 2.0 3.0\n", "A.rule")
    assert e.value.line == 1 and "':<name>.rule'" in e.value.message


def test_read_missing_file_and_header_mismatch(tmp_path):
    with pytest.raises(ProgramFileError) as e:
        read_standard_program(tmp_path, "nothing")
    assert e.value.path.endswith("nothing.pgm") and "not found" in e.value.message
    for ext in ("pgm", "rpy", "rule"):
        (tmp_path / f"B.{ext}").write_bytes((FIXTURES / f"FR65-74sl.{ext}").read_bytes())
    with pytest.raises(ProgramFileError) as e:
        read_standard_program(tmp_path, "B")
    assert e.value.line == 1 and "header names 'FR65-74sl', expected 'B'" in e.value.message


def test_constructed_instructions_are_checked():
    assert Instruction(number=1, mnemonic="RMOVL", operands=("T01", "V=080.0", "PL=0")).text() == \
        "001 RMOVL T01 V=080.0 PL=0"
    with pytest.raises(ProgramFileError):
        Instruction(number=1, mnemonic="RMOVL", operands=("T01", "fast"))
    with pytest.raises(ProgramFileError):
        Instruction(number=1, mnemonic="JUMP")


JOB = """:J.job
BLOCK FR65 74
ROBOT R1
PROGRAM J
EXTENT 0.0 0.0 0.0 100.0 50.0 20.0
PLACEMENT 1000.0 0.0 0.0 90.0
COND C01 A=265.0 V=28.5 S=6.5 F=11.5 W=0.0 PASS=1 KEY=H/6/15.5 SRC=database
SEAM W-1 horizontal_line H LEN=500.0 LEG=6.0 T=15.5 C01
END
:J.pgm
001 RHOME V=030.0(%) HF=1
002 ARCON C01 A=265.0 V=28.5 S=6.5 F=11.5 W=0.0
003 ARCOF
004 END
:J.rpy
T01 = 180 -45 90 1 1
:J.rule
T01 G52 1.0 2.0 3.0
"""


def test_job_round_trip_and_values():
    job = parse_job(JOB, "J.job")
    assert format_job(job) == JOB
    assert job.block == "FR65 74" and job.placement == (1000.0, 0.0, 0.0, 90.0)
    assert job.condition(1).current_a == 265.0 and job.condition(1).key == "H/6/15.5"
    assert job.seams[0].leg_mm == 6.0 and job.seams[0].condition == 1
    assert job.standard.pgm.instructions[1].args()["voltage_v"] == 28.5


def test_job_errors_point_at_job_lines():
    bad = JOB.replace("003 ARCOF", "003 ARCOFF")
    with pytest.raises(ProgramFileError) as e:
        parse_job(bad, "J.job")
    assert (e.value.line, e.value.column) == (13, 5) and "ARCOFF" in e.value.message
    with pytest.raises(ProgramFileError) as e:
        parse_job(JOB.replace("END\n:J.pgm", "ENDE\n:J.pgm"), "J.job")
    assert e.value.line == 9 and "unknown job header keyword 'ENDE'" in e.value.message
    with pytest.raises(ProgramFileError) as e:
        parse_job(JOB.replace("S=6.5 F", "S=fast F"), "J.job")
    assert e.value.line == 7 and "S=" in e.value.message


def test_number_formats_in_rpy_from_values():
    from olp_dsme_controller.program import RpyEntry

    assert RpyEntry.from_values("T07", (180.0, -47.04, -0.01)).text() == "T07 = 180 -47 0 1 1"
    assert RpyEntry.from_values("T08", (12.46, 0.0, 90.0)).text() == "T08 = 12.5 0 90 1 1"
    assert math.isclose(RpyEntry.from_values("T08", (12.46, 0.0, 90.0)).rpy_deg[0], 12.5)
