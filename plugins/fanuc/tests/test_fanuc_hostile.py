"""``olp fanuc check`` and the .LS writer on hostile input: one line naming file, line and
column, exit code 2, no traceback; a bad file does not stop the others being checked."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app

MINI = """/PROG  MINI
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "";
PROG_SIZE	= 0;
CREATE		= DATE 00-01-01  TIME 00:00:00;
MODIFIED	= DATE 00-01-01  TIME 00:00:00;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 2;
MEMORY_SIZE	= 0;
PROTECT		= READ_WRITE;
DEFAULT_GROUP	= 1,*,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/MN
   1:J P[1] 30% FINE    ;
   2:L P[2] 100mm/sec CNT50    ;
/POS
P[1]{
   GP1:
	UF : 0, UT : 1,
	J1=     0.000 deg,	J2=     0.000 deg,	J3=     0.000 deg,
	J4=     0.000 deg,	J5=   -90.000 deg,	J6=     0.000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 1,
	J1=    10.000 deg,	J2=     0.000 deg,	J3=     0.000 deg,
	J4=     0.000 deg,	J5=   -90.000 deg,	J6=     0.000 deg
};
/END
"""


def olp(*args):
    return CliRunner().invoke(build_app(), [str(a) for a in args])


@pytest.fixture
def mini(tmp_path):
    f = tmp_path / "MINI.LS"
    f.write_text(MINI, newline="\r\n")
    return f


def test_the_mini_program_is_fine(mini):
    res = olp("fanuc", "check", mini)
    assert res.exit_code == 0, res.output
    assert "ok: MINI, 2 lines, 2 positions" in res.stdout


def test_a_folder_and_a_missing_file_are_reported_and_the_rest_still_checked(mini, tmp_path):
    res = olp("fanuc", "check", tmp_path, tmp_path / "nope.LS", mini)
    assert res.exit_code == 2 and "Traceback" not in res.output
    err = res.stderr.splitlines()
    assert err == [f"error: {tmp_path}: is a folder, expected an .LS file",
                   f"error: {tmp_path / 'nope.LS'}: file not found"]
    assert "ok: MINI" in res.stdout


def test_a_huge_line_is_refused_with_its_line(mini, tmp_path):
    f = tmp_path / "HUGE.LS"
    f.write_text(MINI.replace("UFRAME_NUM", "X").replace("   1:J P[1] 30% FINE", "   1:  UFRAME_NUM=" + "0" * 100_000))
    res = olp("fanuc", "check", f)
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert f"{f}:16:1025: line is 100,023 characters long" in res.stderr


def test_a_byte_order_mark_is_named(mini, tmp_path):
    f = tmp_path / "BOM.LS"
    f.write_bytes(b"\xef\xbb\xbf" + MINI.encode("ascii"))
    res = olp("fanuc", "check", f)
    assert res.exit_code == 2
    assert f"{f}:1:1: starts with a UTF-8 byte-order mark" in res.stderr


@pytest.mark.parametrize("old, new, message", [
    ("J P[1] 30% FINE", "J P[1] 30% BLAH", "line 1: expected the speed (n% (or n sec)) and the termination"),
    ("L P[2] 100mm/sec CNT50", "L P[2] 100mm/sec CNT101", "line 2: CNT101: the termination CNT takes 0..100"),
    ("J P[1] 30% FINE", "J P[1] 100mm/sec FINE", "line 1: a J move takes its speed as n% (or n sec), not '100mm/sec'"),
    ("L P[2] 100mm/sec CNT50", "L P[2] 50% CNT50", "line 2: a L move takes its speed as n mm/sec"),
    ("L P[2] 100mm/sec CNT50", "L P[2]", "line 2: expected the speed"),
])
def test_motion_instructions_the_controller_refuses_are_errors(tmp_path, old, new, message):
    f = tmp_path / "BAD.LS"
    f.write_text(MINI.replace(old, new))
    res = olp("fanuc", "check", f)
    assert res.exit_code == 2
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and message in lines[0] and "[motion]" in lines[0], res.output


WLD = """BEGIN_INFO
'Blök-Æ "7"';
BASE 0.0,0.0,0.0,0.0;
BEGIN_JOINT
J-1; P-A; P-B; 16.0; 12.0;
BEGIN_WELD
W-1;H;0.000,0.707,-0.707;793.0;1;6.0;
  BEGIN_SEGMENT
  0.0,744.0,0.0; 0,0,0 793.0,744.0,0.0;
  END_SEGMENT
END_WELD
END_JOINT
END_INFO
"""

JOB = """name: nonascii
cell:
  robots: [{name: R1, model: fanuc_m6ib, base: [400, 200, 450, 0]}]
stages:
  - {stage: read, use: tribon, input: block.wld}
  - {stage: classify, use: simple-geometry}
  - {stage: sequence, use: as-read}
  - {stage: plan, use: standard}
  - {stage: write, use: fanuc}
"""


def test_a_non_ascii_block_name_gives_an_ascii_program(tmp_path):
    (tmp_path / "block.wld").write_text(WLD, encoding="utf-8")
    (tmp_path / "job.yaml").write_text(JOB)
    out = tmp_path / "out"
    res = olp("run", tmp_path / "job.yaml", "--out", out, "--json")
    assert res.exit_code == 0, res.output
    (program,) = json.loads(res.stdout)["programs"]
    text = (out / program).read_bytes().decode("ascii")
    assert 'COMMENT\t\t= "Blok- 7";' in text and "!Blok- 7 R1 ;" in text


def test_a_non_ascii_comment_option_is_refused_before_running(tmp_path):
    (tmp_path / "block.wld").write_text(WLD, encoding="utf-8")
    (tmp_path / "job.yaml").write_text(JOB.replace("use: fanuc}", "use: fanuc, options: {comment: Blök}}"))
    res = olp("validate", tmp_path / "job.yaml")
    assert res.exit_code == 2
    assert "stages[4].options.comment" in res.stderr


def test_long_block_names_keep_each_robots_program_name_apart():
    from olp_fanuc.writer import fanuc_program_name

    block = "FR65-74sl-double-bottom-aft-section-port"
    names = [fanuc_program_name(f"{block}_R{i}") for i in (1, 2, 3)]
    assert names == ["FR65_74SL_DOUBLE_BOTTOM_AFT_SECTI_R1", "FR65_74SL_DOUBLE_BOTTOM_AFT_SECTI_R2",
                     "FR65_74SL_DOUBLE_BOTTOM_AFT_SECTI_R3"]
    assert all(len(n) == 36 for n in names)
    assert fanuc_program_name(f"{block}_R1", 20) == "FR65_74SL_DOUBLE_R1"
