"""Every malformed input gives one CadFileError line naming file, line, column and what
was expected."""

from __future__ import annotations

import pytest

from olp_core.errors import CadFileError, UserInputError
from olp_tribon.reader import TribonReader, block_from_text


def doc(*lines: str) -> str:
    return "\n".join(lines) + "\n"


HEAD = ("BEGIN_INFO", "'S6G9';", "BEGIN_JOINT", "J-1; 527-FR86A-1;527-FR86A-S1;15.5;18.0;", "BEGIN_WELD")
WELD = "W-1;H;0.707,-0.036,-0.706;525;"
SEG = "  1836,-25,314; 0,0,0 1836,500,314;"
TAIL = ("END_WELD", "END_JOINT", "END_INFO")


def fig10(seg=SEG, weld=WELD):
    return doc(*HEAD, weld, "  BEGIN_SEGMENT", seg, "  END_SEGMENT", *TAIL)


CASES = {
    # name: (text, line, column, text the message must contain)
    "missing END_SEGMENT": (doc(*HEAD, WELD, "  BEGIN_SEGMENT", SEG, *TAIL), 9, 1,
                            "expected END_SEGMENT to close BEGIN_SEGMENT of line 7, got END_WELD"),
    "missing END_WELD": (doc(*HEAD, WELD, "BEGIN_SEGMENT", SEG, "END_SEGMENT", "END_JOINT", "END_INFO"), 10, 1,
                         "expected END_WELD to close BEGIN_WELD of line 5, got END_JOINT"),
    "missing END_WELD before next weld": (
        doc(*HEAD, WELD, "BEGIN_SEGMENT", SEG, "END_SEGMENT", "BEGIN_WELD"), 10, 1,
        "expected END_WELD to close BEGIN_WELD of line 5, got BEGIN_WELD"),
    "missing END_JOINT": (doc(*HEAD, WELD, "BEGIN_SEGMENT", SEG, "END_SEGMENT", "END_WELD", "END_INFO"), 11, 1,
                          "expected END_JOINT to close BEGIN_JOINT of line 3, got END_INFO"),
    "missing END_INFO": (doc(*HEAD, WELD, "BEGIN_SEGMENT", SEG, "END_SEGMENT", "END_WELD", "END_JOINT"), 11, 10,
                         "unexpected end of file: expected END_INFO to close BEGIN_INFO of line 1"),
    "truncated inside segment": (doc(*HEAD, WELD, "  BEGIN_SEGMENT", SEG), 8, 36,
                                 "unexpected end of file: expected END_SEGMENT to close BEGIN_SEGMENT of line 7"),
    "truncated after BEGIN_WELD": (doc(*HEAD), 5, 11, "unexpected end of file: expected END_WELD to close "
                                                      "BEGIN_WELD of line 5"),
    "bad number": (fig10(seg="  1836,x1.5,314; 0,0,0 1836,500,314;"), 8, 8, "expected a number, got 'x1.5'"),
    "bad thickness": (fig10().replace("15.5;18.0", "15.5;18,0"), 4, 36, "expected a positive plate thickness in mm, "
                                                                       "got '18,0'"),
    "negative thickness": (fig10().replace("15.5;18.0", "-15.5;18.0"), 4, 31,
                           "expected a positive plate thickness in mm, got '-15.5'"),
    "bad declared length": (fig10(weld="W-1;H;0.707,-0.036,-0.706;52S;"), 6, 27,
                            "expected the weld length in mm, got '52S'"),
    "point with 2 coordinates": (fig10(seg="  1836,-25; 0,0,0 1836,500,314;"), 8, 3,
                                 "expected a point x,y,z with 3 coordinates, got 2 ('1836,-25')"),
    "point with 4 coordinates": (fig10(seg="  1836,-25,314; 0,0,0 1836,500,314,7;"), 8, 23,
                                 "expected a point x,y,z with 3 coordinates, got 4 ('1836,500,314,7')"),
    "segment with 2 points": (fig10(seg="  1836,-25,314; 1836,500,314;"), 8, 3,
                              "with 3 points, got 2 points (write mid 0,0,0 for a straight segment)"),
    "segment start not closed by ;": (fig10(seg="  1836,-25,314 0,0,0 1836,500,314;"), 8, 16,
                                      "expected ';' after the start point"),
    "torch with 2 coordinates": (fig10(weld="W-1;H;0.707,-0.036;525;"), 6, 7,
                                 "expected a torch direction x,y,z with 3 coordinates, got 2"),
    "zero torch": (fig10(weld="W-1;H;0,0.0,-0e0;525;"), 6, 7, "the torch direction vector '0,0.0,-0e0' has "
                                                             "length zero"),
    "bad position": (fig10(weld="W-1;H V;0.707,-0.036,-0.706;525;"), 6, 5, "expected a welding position code"),
    "weld with no segments": (doc(*HEAD, WELD, *TAIL), 7, 1, "weld 'W-1' (line 6) has no segments: expected "
                                                             "BEGIN_SEGMENT before END_WELD"),
    "empty segment block": (doc(*HEAD, WELD, "BEGIN_SEGMENT", "END_SEGMENT", *TAIL), 8, 1,
                            "BEGIN_SEGMENT of line 7 has no segment lines"),
    "duplicate weld id": (doc(*HEAD, WELD, "BEGIN_SEGMENT", SEG, "END_SEGMENT", "END_WELD", "BEGIN_WELD",
                              " W-1;V;0,0,1;100;", "BEGIN_SEGMENT", "0,0,0; 0,0,0 0,0,100;", "END_SEGMENT", *TAIL),
                          12, 2, "duplicate weld id 'W-1' in joint 'J-1' (first at line 6)"),
    "duplicate joint id": (doc(*HEAD, WELD, "BEGIN_SEGMENT", SEG, "END_SEGMENT", "END_WELD", "END_JOINT",
                               "BEGIN_JOINT", "  J-1; A; B; 10; 10;", "END_JOINT", "END_INFO"),
                           13, 3, "duplicate joint id 'J-1' (first at line 4)"),
    "collinear arc": (fig10(seg="  1836,-25,314; 1836,100,314 1836,500,314;"), 8, 17,
                      "collinear (or coincide), so no circle passes through them; for a straight segment write "
                      "the mid point as 0,0,0"),
    "arc with start equal to end": (fig10(seg="  0,0,0; 10,10,0 0,0,0;"), 8, 10, "collinear (or coincide)"),
    "unknown keyword": (doc(*HEAD, WELD, "  PASSES 2;", *TAIL), 7, 3,
                        "unknown keyword 'PASSES': expected COND, BEGIN_SEGMENT or END_WELD"),
    "unknown BEGIN_ keyword": (doc(*HEAD, WELD, "BEGIN_SEGMNT", *TAIL), 7, 1, "unknown keyword 'BEGIN_SEGMNT'"),
    "segment outside SEGMENT block": (doc(*HEAD, WELD, SEG, *TAIL), 7, 3,
                                      "expected COND, BEGIN_SEGMENT or END_WELD, got '1836,-25,314; 0,0,0 "
                                      "1836,500,314;'"),
    "BEGIN_SEGMENT in a joint": (doc(*HEAD[:4], "BEGIN_SEGMENT"), 5, 1,
                                 "unexpected BEGIN_SEGMENT inside BEGIN_JOINT (line 3): expected BEGIN_WELD or "
                                 "END_JOINT"),
    "empty file": ("", 1, 1, "empty file: expected a TRIBON welding information file starting with BEGIN_INFO"),
    "only blank lines and comments": ("\n  \r\n// nothing\n", 1, 1, "empty file"),
    "not BEGIN_INFO": ("solid cube\n", 1, 1, "expected BEGIN_INFO, got 'solid cube'"),
    "block name without quotes": (fig10().replace("'S6G9';", "S6G9;"), 2, 1,
                                  "expected the block name in single quotes"),
    "empty block name": (fig10().replace("'S6G9';", "'  ';"), 2, 1, "the block name is empty"),
    "joint line with 4 fields": (fig10().replace(";15.5;18.0;", ";15.5;"), 4, 1,
                                 "expected the joint line 'id; part A; part B; thickness A; thickness B;' (5 fields), "
                                 "got 4 fields"),
    "weld line with 3 fields": (fig10(weld="W-1;H;0.707,-0.036,-0.706;"), 6, 1, "(4 to 6 fields), got 3 fields"),
    "weld line with 7 fields": (fig10(weld="W-1;H;0,0,1;525;1;6;x;"), 6, 21, "(4 to 6 fields), got 7 fields"),
    "fractional passes": (fig10(weld="W-1;H;0,0,1;525;2.5;"), 6, 17, "expected a whole number of passes from 1 "
                                                                      "to 99, got '2.5'"),
    "zero leg": (fig10(weld="W-1;H;0,0,1;525;2;0;"), 6, 19, "expected a positive leg length in mm, got '0'"),
    "keyword instead of weld line": (doc(*HEAD, "END_WELD"), 6, 1, "expected the weld line 'id; position; "
                                                                  "torch x,y,z; length; [passes; leg;]' after "
                                                                  "BEGIN_WELD, got END_WELD"),
    "text after END_INFO": (fig10() + "W-9;H;0,0,1;1;\n", 13, 1, "unexpected text after END_INFO"),
    "second BEGIN_INFO": (fig10() + fig10(), 13, 1, "a second BEGIN_INFO: a file holds one block"),
    "text after BEGIN_WELD keyword": (fig10().replace("BEGIN_WELD", "BEGIN_WELD W-1"), 5, 12,
                                      "unexpected text 'W-1' after BEGIN_WELD"),
    "double comma": (fig10(seg="  1836,,314; 0,0,0 1836,500,314;"), 8, 8, "expected a number before ','"),
    "trailing comma": (fig10(seg="  1836,-25,314; 0,0,0 1836,500,;"), 8, 32, "expected a number after ','"),
    "COND after segment": (doc(*HEAD, WELD, "BEGIN_SEGMENT", SEG, "END_SEGMENT", "COND 250,28,8;", *TAIL), 10, 1,
                           "COND must come before the first BEGIN_SEGMENT of the weld"),
    "COND twice": (doc(*HEAD, WELD, "COND 250,28,8;", "COND 250,28,8;", *TAIL), 8, 1,
                   "a second COND in weld 'W-1' (first at line 7)"),
    "COND with 2 numbers": (doc(*HEAD, WELD, "COND 250,28;", *TAIL), 7, 6, "(3 to 5 numbers separated by ','), "
                                                                           "got 2"),
    "COND zero speed": (doc(*HEAD, WELD, "COND 250, 28, 0;", *TAIL), 7, 15, "expected a positive travel speed in "
                                                                            "mm/s, got 0"),
    "COND negative weave": (doc(*HEAD, WELD, "COND 250,28,8,9,-1;", *TAIL), 7, 17,
                            "expected a weaving amplitude >= 0 mm, got -1"),
    "BASE with 3 numbers": (fig10().replace("'S6G9';", "'S6G9';\nBASE 0,0,0;"), 3, 6,
                            "expected BASE x,y,z,rz (mm, mm, mm, deg) with 4 coordinates, got 3"),
    "BASE twice": (fig10().replace("'S6G9';", "'S6G9';\nBASE 0,0,0,0;\nBASE 1,1,1,1;"), 4, 1,
                   "a second BASE line (first at line 3)"),
    "INFO without =": (fig10().replace("'S6G9';", "'S6G9';\nINFO ship 2201;"), 3, 6, "expected 'INFO key=value;'"),
    "INFO duplicate key": (fig10().replace("'S6G9';", "'S6G9';\nINFO ship=1;\ninfo ship=2;"), 4, 6,
                           "duplicate INFO key 'ship' (first at line 3)"),
    "COND at info level": (fig10().replace("'S6G9';", "'S6G9';\nCOND 1,2,3;"), 3, 1,
                           "unexpected COND inside BEGIN_INFO (line 1): expected BEGIN_JOINT, BASE, INFO or END_INFO"),
    "number out of range": (fig10(seg="  1836,-25,314; 0,0,0 1836,1e999,314;"), 8, 28,
                            "number '1e999' is out of range"),
    "weld id with a space": (fig10(weld="W 1;H;0,0,1;525;2;6;x;"), 6, 21, "(4 to 6 fields), got 7 fields"),
    "control character": ("BEGIN_INFO\n'S6\x07G9';\n", 2, 4, "binary file (control character 0x07)"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_error_line_column_message(name):
    text, line, col, fragment = CASES[name]
    with pytest.raises(CadFileError) as err:
        block_from_text(text, source="blk.wld")
    e = err.value
    assert (e.path, e.line, e.column) == ("blk.wld", line, col), str(e)
    assert fragment in e.message, e.message
    assert str(e) == f"blk.wld:{line}:{col}: {e.message}"
    assert "\n" not in str(e)


def test_errors_are_user_input_errors_exit_2():
    with pytest.raises(UserInputError) as err:
        block_from_text("", source="x")
    assert err.value.exit_code == 2


@pytest.mark.parametrize("data,fragment", [
    (b"BEGIN_INFO\n\x00\x00\x01\x02", "binary file (NUL byte at offset 11)"),
    (bytes(range(256)) * 4, "binary file"),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "binary file"),
    (b"\xff\xfeB\x00\xd8", "binary file (not valid utf-16-le text"),
])
def test_binary_files(tmp_path, data, fragment):
    p = tmp_path / "blk.wld"
    p.write_bytes(data)
    with pytest.raises(CadFileError) as err:
        TribonReader().read(p)
    assert fragment in err.value.message
    assert err.value.path == str(p)
    assert "expected a TRIBON welding information file" in err.value.message


def test_binary_without_nul_names_line(tmp_path):
    p = tmp_path / "blk.wld"
    p.write_bytes(b"BEGIN_INFO\r\n'A';\r\nab\x1bc\r\n")
    with pytest.raises(CadFileError) as err:
        TribonReader().read(p)
    assert (err.value.line, err.value.column) == (3, 3)


def test_empty_file_on_disk(tmp_path):
    p = tmp_path / "empty.wld"
    p.write_bytes(b"")
    with pytest.raises(CadFileError, match=r"empty\.wld:1:1: empty file"):
        TribonReader().read(p)


def test_missing_file(tmp_path):
    with pytest.raises(CadFileError, match="nope.wld: file not found"):
        TribonReader().read(tmp_path / "nope.wld")
