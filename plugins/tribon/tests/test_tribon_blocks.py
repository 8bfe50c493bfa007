"""Arcs, vertical seams, several joints/welds/segments and the format's extensions
(BASE, INFO, COND, passes, leg)."""

from __future__ import annotations

import math

import pytest

from olp_core.domain import WeldingConditions
from olp_tribon.reader import block_from_text


def test_quarter_circle_arc_length():
    r, c = 400.0, (1000.0, 2000.0, 300.0)
    start = (c[0] + r, c[1], c[2])
    mid = (c[0] + r / math.sqrt(2.0), c[1] + r / math.sqrt(2.0), c[2])
    end = (c[0], c[1] + r, c[2])

    def fmt(p):
        return ",".join(repr(v) for v in p)

    text = f"""BEGIN_INFO
'ARC'
BEGIN_JOINT
J-7; web; flange; 12; 14
BEGIN_WELD
W-1; H; 0, 0, -1; {math.pi * r / 2:.3f}
BEGIN_SEGMENT
{fmt(start)}; {fmt(mid)} {fmt(end)}
END_SEGMENT
END_WELD
END_JOINT
END_INFO
"""
    block = block_from_text(text)
    seg = block.joints[0].welds[0].segments[0]
    assert seg.kind == "arc" and seg.mid == pytest.approx(mid, abs=0)
    assert seg.length_mm() == pytest.approx(math.pi * r / 2, abs=1e-9)
    assert block.joints[0].welds[0].length_mm == pytest.approx(628.3185307179587, abs=1e-9)


def test_semicircle_arc_in_a_vertical_plane():
    # start (0,0,0), mid (0,-100,100), end (0,0,200): half circle of radius 100 about (0,0,100)
    text = ("BEGIN_INFO\n'S'\nBEGIN_JOINT\nJ;a;b;10;10\nBEGIN_WELD\nW;V;1,0,0;314.159\n"
            "BEGIN_SEGMENT\n0,0,0; 0,-100,100 0,0,200\nEND_SEGMENT\nEND_WELD\nEND_JOINT\nEND_INFO\n")
    w = block_from_text(text).joints[0].welds[0]
    assert w.length_mm == pytest.approx(100 * math.pi, abs=1e-9)
    assert w.position == "V" and w.torch == (1.0, 0.0, 0.0)


MULTI = """BEGIN_INFO
'S6G9-FR86';
BEGIN_JOINT
J-1; 527-FR86A-1; 527-FR86A-S1; 15.5; 18.0;
BEGIN_WELD
W-1; H; 0.707,-0.036,-0.706; 825;
  BEGIN_SEGMENT
  1836,-25,314; 0,0,0 1836,500,314;
  1836,500,314; 0,0,0 1836,500,614;
  END_SEGMENT
  BEGIN_SEGMENT
  1836,500,614; 0,0,0 1836,500,614.0;
  END_SEGMENT
END_WELD
BEGIN_WELD
W-2; v; 0,3,4; 300;
  BEGIN_SEGMENT
  2000,0,0; 0,0,0 2000,0,300;
  END_SEGMENT
END_WELD
END_JOINT
BEGIN_JOINT
J-2; 527-FR86A-S1; 527-FR86A-L2; 18.0; 10;
BEGIN_WELD
W-1; OH; 0,0,2; 120;
  BEGIN_SEGMENT
  0,0,1000; 0,0,0 30,40,1000;
  30,40,1000; 0,0,0 -42,136,1000;
  END_SEGMENT
END_WELD
END_JOINT
END_INFO
"""


def test_several_joints_welds_segments():
    block = block_from_text(MULTI, source="multi.wld")
    assert block.name == "S6G9-FR86"
    assert [j.id for j in block.joints] == ["J-1", "J-2"]
    assert [(w.joint, w.id) for w in block.welds()] == [("J-1", "W-1"), ("J-1", "W-2"), ("J-2", "W-1")]
    w1, w2, w3 = block.welds()
    assert [s.kind for s in w1.segments] == ["line", "line", "line"]
    assert [s.length_mm() for s in w1.segments] == [525.0, 300.0, 0.0]
    assert w1.length_mm == 825.0
    # vertical seam along +Z, position code upper-cased, torch (0,3,4)/5
    assert w2.position == "V"
    assert w2.torch == pytest.approx((0.0, 0.6, 0.8), abs=1e-15)
    assert w2.segments[0].start == (2000.0, 0.0, 0.0) and w2.segments[0].end == (2000.0, 0.0, 300.0)
    assert w2.length_mm == 300.0
    # 3-4-5 and 72-96-120 triangles: 50 + 120 mm
    assert w3.position == "OH" and w3.torch == (0.0, 0.0, 1.0)
    assert w3.length_mm == 170.0
    assert [w.source_line for w in block.welds()] == [6, 16, 25]
    assert [(p.name, p.thickness_mm) for p in block.parts] == [
        ("527-FR86A-1", 15.5), ("527-FR86A-S1", 18.0), ("527-FR86A-L2", 10.0)]
    assert block.joint("J-2").min_thickness_mm == 10.0


def test_numbers_ints_decimals_exponents_signs():
    text = ("BEGIN_INFO\n'N'\nBEGIN_JOINT\nJ;a;b;1.5e1;+18.\nBEGIN_WELD\nW;F;-.6,+0.8,0e0;5E2\n"
            "BEGIN_SEGMENT\n+1.0e3,-2.5E-1,.5; 0,0,0 1000,499.75,0.5\nEND_SEGMENT\nEND_WELD\nEND_JOINT\nEND_INFO")
    block = block_from_text(text)
    j = block.joints[0]
    w = j.welds[0]
    assert (j.thickness_a_mm, j.thickness_b_mm) == (15.0, 18.0)
    assert w.torch == pytest.approx((-0.6, 0.8, 0.0), abs=1e-15)
    assert w.segments[0].start == (1000.0, -0.25, 0.5)
    assert w.declared_length_mm == 500.0 and w.length_mm == 500.0


EXTENDED = """BEGIN_INFO
'S6G9';
BASE 12000, -3500.5, 0, 90;
INFO ship=2201;
INFO stage = 'sub assembly; line 2';
info drawing=527-FR86
BEGIN_JOINT
J-1; 527-FR86A-1;527-FR86A-S1;15.5;18.0;
BEGIN_WELD
W-1;H;0.707,-0.036,-0.706;525;
COND 250,28,8;
  BEGIN_SEGMENT
  1836,-25,314; 0,0,0 1836,500,314;
  END_SEGMENT
END_WELD
BEGIN_WELD
W-2;V;0,0.707,0.707;300;2;6.0;
cond 280, 30, 5.5, 9.5, 2
  BEGIN_SEGMENT
  1836,500,0; 0,0,0 1836,500,300;
  END_SEGMENT
END_WELD
BEGIN_WELD
W-3;H;0,0,-1;;3;
  BEGIN_SEGMENT
  0,0,0; 0,0,0 10,0,0;
  END_SEGMENT
END_WELD
BEGIN_WELD
W-4;H;0,0,-1;10;;4.5
COND 200,25,6,8
  BEGIN_SEGMENT
  0,0,0; 0,0,0 10,0,0;
  END_SEGMENT
END_WELD
END_JOINT
END_INFO
"""


def test_base_info_cond_passes_leg():
    block = block_from_text(EXTENDED)
    assert block.base == (12000.0, -3500.5, 0.0, 90.0)
    assert block.info == {"ship": "2201", "stage": "sub assembly; line 2", "drawing": "527-FR86"}
    w1, w2, w3, w4 = block.welds()
    assert (w1.passes, w1.leg_mm) == (1, None)
    assert w1.conditions == WeldingConditions(current_a=250, voltage_v=28, speed_mm_s=8, source="file")
    assert w1.conditions.wire_feed_m_min is None and w1.conditions.weave_mm == 0.0
    assert (w2.passes, w2.leg_mm) == (2, 6.0)
    assert w2.conditions == WeldingConditions(current_a=280, voltage_v=30, speed_mm_s=5.5, wire_feed_m_min=9.5,
                                              weave_mm=2, source="file")
    assert w2.torch == pytest.approx((0.0, math.sqrt(0.5), math.sqrt(0.5)), abs=1e-15)
    assert (w3.declared_length_mm, w3.passes, w3.leg_mm, w3.conditions) == (None, 3, None, None)
    assert (w4.declared_length_mm, w4.passes, w4.leg_mm) == (10.0, 1, 4.5)
    assert w4.conditions.wire_feed_m_min == 8.0 and w4.conditions.weave_mm == 0.0


def test_extensions_round_trip_through_json():
    from olp_core.domain import Block

    block = block_from_text(EXTENDED)
    # computed fields (Segment.kind, Weld.length_mm) are dumped but not accepted back
    # by the core models (extra="forbid"), so they are left out here
    assert Block.model_validate_json(block.model_dump_json(exclude_computed_fields=True)) == block


def test_readme_examples_parse():
    import re
    from pathlib import Path

    readme = (Path(__file__).parents[1] / "README.md").read_text()
    examples = [b for b in re.findall(r"^```[a-z]*\n(.*?)^```", readme, re.S | re.M) if b.startswith("BEGIN_INFO")]
    assert len(examples) == 2
    fig10, extended = (block_from_text(e) for e in examples)
    assert fig10.name == "S6G9" and fig10.welds()[0].length_mm == 525.0
    assert extended.base == (12000.0, -3500.0, 0.0, 90.0)
    assert extended.info == {"ship": "2201", "stage": "sub assembly; line 2"}
    w = extended.welds()[0]
    assert (w.passes, w.leg_mm, w.conditions.weave_mm, w.length_mm) == (2, 6.0, 2.0, 300.0)
