"""Issue 13: programs ``olp fanuc check`` passed although a controller refuses them
(``P[-1]`` in a motion, ``FROBNICATE 7``, 0% and 1000% joint speeds, a NUL byte inside
``UFRAME_NUM``, a CONFIG turn of 99999999999999999999). Each is now one error line naming
file and line, and exit code 2; the programs the FANUC writer makes still pass."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app

PROG = """/PROG  REFUSE
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "";
PROG_SIZE	= 0;
CREATE		= DATE 00-01-01  TIME 00:00:00;
MODIFIED	= DATE 00-01-01  TIME 00:00:00;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 4;
MEMORY_SIZE	= 0;
PROTECT		= READ_WRITE;
DEFAULT_GROUP	= 1,*,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/MN
   1:  UFRAME_NUM=0 ;
   2:  UTOOL_NUM=1 ;
   3:J P[1] 30% FINE    ;
   4:L P[2] 100mm/sec CNT50    ;
/POS
P[1]{
   GP1:
	UF : 0, UT : 1,
	J1=     0.000 deg,	J2=     0.000 deg,	J3=     0.000 deg,
	J4=     0.000 deg,	J5=   -90.000 deg,	J6=     0.000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X =   800.000  mm,	Y =     0.000  mm,	Z =   300.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
/END
"""


def olp(*args):
    return CliRunner().invoke(build_app(), [str(a) for a in args])


def check(tmp_path: Path, old: str | None = None, new: str = "", *, raw: bytes | None = None):
    f = tmp_path / "REFUSE.LS"
    if raw is not None:
        f.write_bytes(raw)
    else:
        assert old is None or old in PROG
        f.write_text(PROG if old is None else PROG.replace(old, new, 1), newline="\r\n")
    return f, olp("fanuc", "check", f)


def test_the_program_itself_passes(tmp_path):
    f, res = check(tmp_path)
    assert res.exit_code == 0, res.output
    assert res.stdout.strip() == f"{f}: ok: REFUSE, 4 lines, 2 positions"


@pytest.mark.parametrize("old, new, line, message", [
    ("J P[1] 30% FINE", "J P[-1] 30% FINE", 18,
     "error: line 3: P[-1]: position numbers are whole numbers from 1 (or R[n]) [motion]"),
    ("J P[1] 30% FINE", "J P[0] 30% FINE", 18, "error: line 3 uses P[0], which /POS does not define"),
    ("J P[1] 30% FINE", "J PR[0] 30% FINE", 18, "error: line 3: PR[0]: position numbers are whole numbers from 1"),
    ("L P[2] 100mm/sec", "L PR[x] 100mm/sec", 19, "error: line 4: PR[x]: position numbers are whole numbers"),
    ("L P[2] 100mm/sec", "L 100mm/sec", 19, "error: line 4: expected the position P[n] or PR[n] after 'L', "
                                            "found '100mm/sec' [motion]"),
    ("UFRAME_NUM=0 ", "FROBNICATE 7 ", 16, "error: line 1: unknown instruction 'FROBNICATE' in 'FROBNICATE 7'"),
    ("J P[1] 30% FINE", "J P[1] 0% FINE", 18, "error: line 3: joint speed 0%: a J move takes 1..100% [motion]"),
    ("J P[1] 30% FINE", "J P[1] 1000% FINE", 18, "error: line 3: joint speed 1000%: a J move takes 1..100% [motion]"),
    ("L P[2] 100mm/sec", "L P[2] 0mm/sec", 19, "error: line 4: speed 0mm/sec: a move's speed must be above 0"),
    ("UFRAME_NUM=0 ", "UFRAME_NUM=-1 ", 16, "error: UFRAME_NUM='-1': expected a frame number 0..9 or R[n] [frame]"),
    ("'N U T, 0, 0, 0'", "'N U T, 1, 0, 0'", 27,
     "error: P[2]: CONFIG turn 1 of J1 needs J1 in (180, 540] deg, outside its limits [-170, 170] on fanuc_m6ib "
     "[config]"),
    ("'N U T, 0, 0, 0'", "'N U T, 0, 0, -2'", 27, "CONFIG turn -2 of J6 needs J6 in (-900, -540] deg"),
])
def test_what_the_controller_refuses_is_an_error_at_its_line(tmp_path, old, new, line, message):
    f, res = check(tmp_path, old, new)
    assert res.exit_code == 2, res.output
    errors = res.stderr.splitlines()
    assert len(errors) == 1 and "Traceback" not in res.output, res.output
    assert errors[0].startswith(f"{f}:{line}") and message in errors[0], errors[0]


def test_a_nul_byte_inside_uframe_num_is_a_control_character(tmp_path):
    f, res = check(tmp_path, raw=PROG.replace("UFRAME_NUM=0", "UFRAME_\x00NUM=0").encode("ascii"))
    assert res.exit_code == 2
    assert res.stderr.strip() == (f"error: {f}:16:15: control character 0x00: an .LS program is printable ASCII text "
                                  "(TAB allowed)")


def test_a_huge_config_turn_is_refused_by_the_parser(tmp_path):
    f, res = check(tmp_path, "'N U T, 0, 0, 0'", "'N U T, 0, 0, 99999999999999999999'")
    assert res.exit_code == 2
    assert res.stderr.strip() == (f"error: {f}:29:29: CONFIG turn numbers (0, 0, 99999999999999999999): at most 8 "
                                  "turns either way are accepted (docs/limits.md)")


@pytest.mark.parametrize("old, new, message", [
    ("X =   800.000  mm", "X = 1e308  mm", "X = 1e308 is out of range: at most 10,000,000 mm in magnitude"),
    ("J5=   -90.000 deg", "J5= -99999999999999999999999 deg", "J5 = -99999999999999999999999 is out of range"),
])
def test_position_values_beyond_the_limit_are_refused(tmp_path, old, new, message):
    f, res = check(tmp_path, old, new)
    assert res.exit_code == 2
    assert message in res.stderr and res.stderr.startswith(f"error: {f}:")


def test_a_fifo_and_a_device_are_not_read(tmp_path):
    import os

    fifo = tmp_path / "P.LS"
    os.mkfifo(fifo)
    res = olp("fanuc", "check", fifo, "/dev/zero")
    assert res.exit_code == 2
    assert res.stderr.splitlines() == [
        f"error: {fifo}: not a regular file (a FIFO (named pipe)): expected an .LS file",
        "error: /dev/zero: not a regular file (a character device): expected an .LS file"]


@pytest.mark.parametrize("instruction", [
    "!a comment", "//L P[1] 100mm/sec FINE", "R[1]=R[1]+1", "PR[2,1]=100", "DO[1]=ON", "WAIT DI[1]=ON",
    "WAIT    .30(sec)", "LBL[1:start]", "JMP LBL[1]", "CALL HOME", "IF R[1]>3,JMP LBL[1]", "FOR R[1]=1 TO 3",
    "ENDFOR", "PAUSE", "ABORT", "END", "MESSAGE[hello]", "UALM[1]", "TIMER[1]=START", "OVERRIDE=50%",
    "PAYLOAD[1]", "Arc Start[1]", "Arc End[1]", "Weave Sine[1]", "Weave End", "Touch Offset PR[1]",
    "Touch Offset End", "Search Start[1] PR[1]", "Search End", "$WAITTMOUT=100", "SELECT R[1]=1,JMP LBL[1]",
    "UFRAME[1]=PR[1]", "UTOOL_NUM=R[2]", "COL DETECT ON", "RUN TASK2",
])
def test_instructions_the_controller_knows_pass(tmp_path, instruction):
    f, res = check(tmp_path, "UFRAME_NUM=0 ", instruction + " ")
    assert res.exit_code == 0, res.output
