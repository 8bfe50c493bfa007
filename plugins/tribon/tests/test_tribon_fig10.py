"""Seed 1 Fig. 10 verbatim, and the same block written in other legal ways."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from olp_tribon.reader import TribonReader, block_from_text

FIG10 = Path(__file__).parent / "fixtures" / "fig10.wld"

FIG10_TEXT = (
    "BEGIN_INFO\n"
    "'S6G9';\n"
    "BEGIN_JOINT\n"
    "J-1; 527-FR86A-1;527-FR86A-S1;15.5;18.0;\n"
    "BEGIN_WELD\n"
    "W-1;H;0.707,-0.036,-0.706;525;\n"
    "  BEGIN_SEGMENT\n"
    "  1836,-25,314; 0,0,0 1836,500,314;\n"
    "  END_SEGMENT\n"
    "END_WELD\n"
    "END_JOINT\n"
    "END_INFO\n"
)


def test_fixture_is_fig10_verbatim():
    assert FIG10.read_bytes() == FIG10_TEXT.encode("ascii")


def test_fig10_every_value():
    reader = TribonReader()
    block = reader.read(FIG10)
    assert reader.warnings == []
    assert block.name == "S6G9"
    assert block.source == str(FIG10)
    assert block.base is None and block.info == {}
    assert len(block.joints) == 1
    j = block.joints[0]
    assert (j.id, j.part_a, j.part_b) == ("J-1", "527-FR86A-1", "527-FR86A-S1")
    assert (j.thickness_a_mm, j.thickness_b_mm) == (15.5, 18.0)
    assert j.min_thickness_mm == 15.5
    assert j.source_line == 4
    assert [(p.name, p.thickness_mm) for p in block.parts] == [("527-FR86A-1", 15.5), ("527-FR86A-S1", 18.0)]
    assert len(j.welds) == 1
    w = j.welds[0]
    assert (w.id, w.joint, w.position, w.source_line) == ("W-1", "J-1", "H", 6)
    # |(0.707, -0.036, -0.706)|^2 = 0.499849 + 0.001296 + 0.498436 = 0.999581
    n = math.sqrt(0.999581)
    assert w.torch == pytest.approx((0.707 / n, -0.036 / n, -0.706 / n), rel=1e-14)
    assert math.fsum(c * c for c in w.torch) == pytest.approx(1.0, abs=1e-15)
    assert (w.passes, w.leg_mm, w.conditions) == (1, None, None)
    assert len(w.segments) == 1
    s = w.segments[0]
    assert (s.start, s.mid, s.end, s.kind) == ((1836.0, -25.0, 314.0), None, (1836.0, 500.0, 314.0), "line")
    assert w.declared_length_mm == 525.0
    assert w.length_mm == 525.0  # 500 - (-25)
    assert block.geometry.meshes == [] and block.geometry.source is None


def test_block_from_text_equals_read():
    assert block_from_text(FIG10_TEXT, source=str(FIG10)) == TribonReader().read(FIG10)


def _same(a, b):
    assert a.model_dump() == b.model_dump()


@pytest.mark.parametrize("variant", ["crlf", "cr", "tabs", "spaces", "no_trailing_semicolons", "lowercase",
                                     "bom", "semicolon_mid_end"])
def test_same_block_same_lines(variant):
    ref = block_from_text(FIG10_TEXT)
    text = FIG10_TEXT
    if variant == "crlf":
        text = text.replace("\n", "\r\n")
    elif variant == "cr":
        text = text.replace("\n", "\r")
    elif variant == "tabs":
        text = "\n".join("\t" + line.strip().replace(";", "\t;\t").replace(",", "\t,") for line in
                         text.splitlines()) + "\n"
    elif variant == "spaces":
        text = text.replace(";", " ; ").replace(",", " , ").replace("\n", "   \n")
    elif variant == "no_trailing_semicolons":
        text = "\n".join(line.rstrip(";") for line in text.splitlines())  # and no final newline
    elif variant == "lowercase":
        text = "\n".join(line.lower() if "_" in line and "'" not in line and "J-1" not in line else line
                         for line in text.splitlines())
        assert "begin_segment" in text and "end_info" in text
    elif variant == "bom":
        text = "\ufeff" + text
    elif variant == "semicolon_mid_end":
        text = text.replace("0,0,0 1836", "0,0,0;1836")
    _same(block_from_text(text), ref)


def test_comments_and_blank_lines_change_only_line_numbers():
    text = ("// exported from TRIBON\n# second comment\n\n"
            + FIG10_TEXT.replace("BEGIN_WELD\n", "BEGIN_WELD\n   // the weld\n\n")
            .replace("END_INFO\n", "END_INFO\n\n# end\n"))
    block = block_from_text(text)
    ref = block_from_text(FIG10_TEXT)
    assert block.joints[0].source_line == 4 + 3
    assert block.joints[0].welds[0].source_line == 6 + 3 + 2
    a, b = block.model_dump(), ref.model_dump()
    for d in (a, b):
        d["joints"][0]["source_line"] = None
        d["joints"][0]["welds"][0]["source_line"] = None
    assert a == b


@pytest.mark.parametrize("encoding", ["utf-16", "cp1252"])
def test_other_encodings(tmp_path, encoding):
    p = tmp_path / "fig10.wld"
    text = FIG10_TEXT.replace("'S6G9'", "'S6G9 Blöck'")
    p.write_bytes(text.encode(encoding))
    assert TribonReader().read(p).name == "S6G9 Blöck"


def test_sniff():
    assert TribonReader.sniff(FIG10.read_bytes())
    assert TribonReader.sniff(b"\xef\xbb\xbf  \r\n\tbegin_info\r\n'X';")
    assert TribonReader.sniff("// header\nBEGIN_INFO\n".encode())
    assert TribonReader.sniff(FIG10_TEXT.encode("utf-16"))
    assert not TribonReader.sniff(b"BEGIN_INFOS\n")
    assert not TribonReader.sniff(b"#VRML V2.0 utf8\nShape {}")
    assert not TribonReader.sniff(b"solid cube\n facet normal 0 0 1")
    assert not TribonReader.sniff(b"\x00\x01BEGIN_INFO")
    assert not TribonReader.sniff(b"")
