"""The .LS model, writer and parser: exact layout, round trips, line-numbered errors, checks."""

from __future__ import annotations

import pytest

from olp_core.errors import ProgramFileError
from olp_fanuc.checks import check_program, program_name_problems
from olp_fanuc.ls_format import FanucConfig, GroupPosition, LsAttributes, LsLine, LsPosition, LsProgram, fanuc_number
from olp_fanuc.ls_parser import parse_ls, program_from_ls_text, read_ls
from olp_fanuc.ls_writer import ls_text
from olp_fanuc.robot_models import fanuc_m6ib

T = "\t"


def small_program() -> LsProgram:
    return LsProgram(
        name="WELD_A1",
        attr=LsAttributes(comment="seam A1", create="26-03-01 08:15:00", modified="26-03-01 08:15:00",
                          file_name="WELD_A1", line_count=6),
        appl=["  ARC Welding Equipment : 1,*,*,*,*;"],
        lines=[LsLine(text="UFRAME_NUM=0"), LsLine(text="UTOOL_NUM=1"), LsLine(text="J P[1] 30% FINE"),
               LsLine(text="L P[2] 80mm/sec FINE", continuations=["Arc Start[2]"]),
               LsLine(text="C P[3]", continuations=["P[2] WELD_SPEED FINE", "Arc End[2]"]),
               LsLine(text="")],
        positions=[
            LsPosition(number=1, groups=[GroupPosition(uf=0, ut=1, joints=[0.0, -30.0, 30.0, 0.0, 90.0, 0.0])]),
            LsPosition(number=2, groups=[GroupPosition(uf=0, ut=1, config=FanucConfig(flip=True),
                                                       xyzwpr=(1012.5, -0.758, 0.369, 180.0, -0.0001, -12.25))]),
            LsPosition(number=3, groups=[GroupPosition(uf=0, ut=1, config=FanucConfig(up=False, turns=(0, 0, -1)),
                                                       xyzwpr=(990.0, 25.0, 300.0, 179.5, 0.0, 0.0))]),
        ])


EXPECTED = "\r\n".join([
    "/PROG  WELD_A1",
    "/ATTR",
    f"OWNER{T}{T}= MNEDITOR;",
    f'COMMENT{T}{T}= "seam A1";',
    f"PROG_SIZE{T}= 0;",
    f"CREATE{T}{T}= DATE 26-03-01  TIME 08:15:00;",
    f"MODIFIED{T}= DATE 26-03-01  TIME 08:15:00;",
    f"FILE_NAME{T}= WELD_A1;",
    f"VERSION{T}{T}= 0;",
    f"LINE_COUNT{T}= 6;",
    f"MEMORY_SIZE{T}= 0;",
    f"PROTECT{T}{T}= READ_WRITE;",
    f"TCD:  STACK_SIZE{T}= 0,",
    f"      TASK_PRIORITY{T}= 50,",
    f"      TIME_SLICE{T}= 0,",
    f"      BUSY_LAMP_OFF{T}= 0,",
    f"      ABORT_REQUEST{T}= 0,",
    f"      PAUSE_REQUEST{T}= 0;",
    f"DEFAULT_GROUP{T}= 1,*,*,*,*;",
    f"CONTROL_CODE{T}= 00000000 00000000;",
    "/APPL",
    "  ARC Welding Equipment : 1,*,*,*,*;",
    "/MN",
    "   1:  UFRAME_NUM=0 ;",
    "   2:  UTOOL_NUM=1 ;",
    "   3:J P[1] 30% FINE    ;",
    "   4:L P[2] 80mm/sec FINE",
    "    :  Arc Start[2]    ;",
    "   5:C P[3]",
    "    :  P[2] WELD_SPEED FINE",
    "    :  Arc End[2]    ;",
    "   6:   ;",
    "/POS",
    "P[1]{",
    "   GP1:",
    f"{T}UF : 0, UT : 1,{T}",
    f"{T}J1=     0.000 deg,{T}J2=   -30.000 deg,{T}J3=    30.000 deg,",
    f"{T}J4=     0.000 deg,{T}J5=    90.000 deg,{T}J6=     0.000 deg",
    "};",
    "P[2]{",
    "   GP1:",
    f"{T}UF : 0, UT : 1,{T}{T}CONFIG : 'F U T, 0, 0, 0',",
    f"{T}X =  1012.500  mm,{T}Y =     -.758  mm,{T}Z =      .369  mm,",
    f"{T}W =   180.000 deg,{T}P =     -.000 deg,{T}R =   -12.250 deg",
    "};",
    "P[3]{",
    "   GP1:",
    f"{T}UF : 0, UT : 1,{T}{T}CONFIG : 'N D T, 0, 0, -1',",
    f"{T}X =   990.000  mm,{T}Y =    25.000  mm,{T}Z =   300.000  mm,",
    f"{T}W =   179.500 deg,{T}P =     0.000 deg,{T}R =     0.000 deg",
    "};",
    "/END",
]) + "\r\n"


def test_numbers_as_the_controller_writes_them():
    assert fanuc_number(-0.758, 9) == "    -.758"
    assert fanuc_number(0.369, 9) == "     .369"
    assert fanuc_number(0.0, 9) == "    0.000"
    assert fanuc_number(0.0 - 0.0, 9) == "    0.000"  # an exact zero is never -0.000
    assert fanuc_number(-0.0, 9) == "    -.000"  # what "-.000" parses to, so it writes back the same
    assert fanuc_number(-0.0001, 9) == "    -.000"  # a tiny value keeps its sign
    assert fanuc_number(2901.607, 9) == " 2901.607"
    assert fanuc_number(-30.0, 10) == "   -30.000"


def test_writer_layout_is_exact():
    assert ls_text(small_program()) == EXPECTED


def test_round_trip_write_parse_write_is_byte_identical():
    text = ls_text(small_program())
    again = ls_text(program_from_ls_text(text))
    assert again == text
    prog = program_from_ls_text(text)
    assert prog.position(2).groups[0].xyzwpr == (1012.5, -0.758, 0.369, 180.0, -0.0, -12.25)
    assert prog.position(3).groups[0].config == FanucConfig(up=False, turns=(0, 0, -1))
    assert prog.lines[4].continuations == ["P[2] WELD_SPEED FINE", "Arc End[2]"]


HAND_WRITTEN = """/PROG  SPOTS
/ATTR
OWNER = MNEDITOR;
COMMENT = "by hand";
PROG_SIZE = 812;
CREATE = DATE 24-11-02  TIME 10:00:00;
MODIFIED = DATE 24-11-02  TIME 10:05:00;
FILE_NAME = ;
VERSION = 0;
LINE_COUNT = 3;
MEMORY_SIZE = 1200;
PROTECT = READ_WRITE;
TCD:  STACK_SIZE = 300,
      TASK_PRIORITY = 50,
      TIME_SLICE = 0,
      BUSY_LAMP_OFF = 0,
      ABORT_REQUEST = 0,
      PAUSE_REQUEST = 7;
DEFAULT_GROUP = 1,*,*,*,*;
CONTROL_CODE = 00000000 00000000;
LOCAL_REGISTERS = 0,0,0;
/MN
   1:  !two spots;
   2:L P[1:A7] 2000mm/sec CNT100 ;
   3:L P[2] 1500mm/sec FINE
    :  SPOT[SD=2,P=1,S=5,ED=2] ;
/POS
P[1:"A7"]{
   GP1 :
\tUF : 1, UT : 2,\t\tKONFIG : 'N U T,0,0,-1',
\tX =   612.000  mm,\tY = -104.200  mm,\tZ = 35.5  mm,
\tW = 180.000 deg,\tP = -.500 deg,\tR = 90.000 deg
};
P[2]{
   GP1:
\tUF : 1, UT : 2,
\tJ1= 12.000 deg,\tJ2= 30.000 deg,\tJ3= -20.000 deg,
\tJ4= 0.000 deg,\tJ5= -65.000 deg,\tJ6= 181.000 deg
};
/END
"""


def test_hand_written_program_in_controller_layout():
    prog = program_from_ls_text(HAND_WRITTEN)
    assert prog.name == "SPOTS"
    assert prog.attr.tcd[0] == ("STACK_SIZE", 300) and prog.attr.tcd[-1] == ("PAUSE_REQUEST", 7)
    assert prog.attr.extra == [("LOCAL_REGISTERS", "0,0,0")]
    assert prog.attr.comment == "by hand" and prog.attr.prog_size == 812
    p1 = prog.position(1)
    assert p1.comment == "A7"
    g = p1.groups[0]
    assert (g.uf, g.ut) == (1, 2)
    assert g.config == FanucConfig(turns=(0, 0, -1))
    assert g.xyzwpr == (612.0, -104.2, 35.5, 180.0, -0.5, 90.0)
    assert prog.position(2).groups[0].joints == [12.0, 30.0, -20.0, 0.0, -65.0, 181.0]
    assert prog.lines[2].continuations == ["SPOT[SD=2,P=1,S=5,ED=2]"]
    # canonical form: written again it parses to the same program and is then stable
    canon = ls_text(prog)
    assert program_from_ls_text(canon) == prog
    assert ls_text(program_from_ls_text(canon)) == canon


def _broken(old: str, new: str) -> str:
    assert old in EXPECTED
    return EXPECTED.replace(old, new, 1)


@pytest.mark.parametrize("old,new,line,column,words", [
    ("   4:L P[2] 80mm/sec FINE\r\n    :  Arc Start[2]    ;", "   4:L P[2] 80mm/sec FINE\r\n    :  Arc Start[2]",
     28, None, "not ended by ';'"),
    ("   2:  UTOOL_NUM=1 ;", "   3:  UTOOL_NUM=1 ;", 25, 4, "out of order: expected 2"),
    ("CONFIG : 'F U T, 0, 0, 0'", "CONFIG : 'F X T, 0, 0, 0'", 42, 29, "CONFIG"),
    ("Y =     -.758  mm", "Y =     -.7x8  mm", 43, 1, "expected X = value mm"),
    ("W =   180.000 deg", "W =   180.000  mm", 44, 2, "W must be in deg"),
    ("P[3]{\r\n", "P[3]\r\n", 46, 1, "expected 'P[n]{'"),
    ("/END\r\n", "", 52, None, "file ends before /END"),
    ("LINE_COUNT\t= 6;", "LINE_COUNT\t= six;", 10, 14, "LINE_COUNT must be an integer"),
    ("/PROG  WELD_A1", "/PROGRAM WELD_A1", 1, 1, "expected '/PROG  NAME'"),
    ("P[2]{\r\n   GP1:", "P[1]{\r\n   GP1:", 40, 1, "P[1] is defined twice (first on line 34)"),
])
def test_broken_files_give_line_numbered_errors(old, new, line, column, words):
    with pytest.raises(ProgramFileError) as e:
        parse_ls(_broken(old, new), "BROKEN.LS")
    err = e.value
    assert err.path == "BROKEN.LS" and err.line == line, str(err)
    if column is not None:
        assert err.column == column, str(err)
    assert words in err.message
    assert str(err).startswith(f"BROKEN.LS:{line}")


def test_non_ascii_byte_is_reported_with_line_and_column(tmp_path):
    p = tmp_path / "X.LS"
    p.write_bytes(EXPECTED.replace('"seam A1"', '"seam Ä1"').encode("latin-1"))
    with pytest.raises(ProgramFileError) as e:
        read_ls(p)
    assert (e.value.line, e.value.column) == (4, 18)


def test_controller_checks():
    robot = fanuc_m6ib()
    text = _broken("   6:   ;", "   6:J P[9] 10% FINE ;")
    text = text.replace("J5=    90.000 deg", "J5=   150.000 deg")
    text = text.replace("   2:  UTOOL_NUM=1 ;", "   2:  UTOOL_NUM=11 ;")
    problems = check_program(parse_ls(text, "C.LS"), robot)
    errors = {(q.code, q.line, q.column) for q in problems if q.severity == "error"}
    assert ("undefined-position", 32, 8) in errors  # '   6:J P[9]' -> column 8
    assert ("joint-limit", 38, 27) in errors  # J5 = 150 > 140 on the second joint line
    assert ("frame", 25, None) in errors
    assert len(errors) == 3
    assert check_program(parse_ls(EXPECTED), robot) == []


def test_program_name_rules():
    assert program_name_problems("WELD_A1") == []
    assert program_name_problems("1WELD")  # must start with a letter
    assert program_name_problems("WELD-A1")  # '-' is not allowed
    assert program_name_problems("weld")  # lower case is not how the controller stores names
    assert program_name_problems("ABCDEFGHI", max_name_length=8)
    problems = check_program(parse_ls(EXPECTED.replace("/PROG  WELD_A1", "/PROG  weld_a1")))
    assert [q.code for q in problems] == ["name"] and problems[0].line == 1
