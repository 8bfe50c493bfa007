"""The simple-geometry classifier end to end on Blocks built by hand."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from olp_core.classify.simple_geometry import CASE3_NOTE, SimpleGeometryClassifier
from olp_core.context import StageContext
from olp_core.domain import Block, Cell, GeometryClass, Joint, Placement, RobotMount, Segment, Weld, WeldingConditions
from olp_core.errors import CadFileError
from olp_core.geometry.rotations import matrix_from_rpy_deg

H = math.sqrt(0.5)


def ctx(placement: Placement | None = None) -> StageContext:
    cell = Cell(robots=[RobotMount(name="R1", model="any")], placement=placement or Placement())
    return StageContext(cell=cell, out_dir=Path("/nonexistent"))


def weld(wid, segs, *, torch=(0.0, 0.0, -1.0), position="H", joint="J-1", line=None, **kw) -> Weld:
    segments = [Segment(start=s[0], end=s[-1], mid=s[1] if len(s) == 3 else None) for s in segs]
    return Weld(id=wid, joint=joint, position=position, torch=torch, segments=segments, source_line=line, **kw)


def block(*welds, joints=None, source="blk.txt") -> Block:
    if joints is None:
        joints = [Joint(id="J-1", part_a="A", part_b="B", thickness_a_mm=12.0, thickness_b_mm=10.0,
                        welds=list(welds))]
    return Block(name="B1", source=source, joints=joints)


AS_CAD = dict(torch_roll="travel", travel_angle_deg=0.0, wall_angle_deg=0.0, scallop_torch=False,
              open_side_check=False)
"""The CAD torch as eqs. 1-10 give it (no travel angle, tool x along the travel): the
tests of the equations use it; the realistic attitude is tested in test_classify_attitude.py."""


def classify(b, placement=None, **opts):
    clf = SimpleGeometryClassifier(SimpleGeometryClassifier.Options(**{**AS_CAD, **opts}))
    return clf.classify(b, ctx(placement))


def tool_z(tp) -> np.ndarray:
    return matrix_from_rpy_deg(*tp.rpy_deg)[:, 2]


def tool_x(tp) -> np.ndarray:
    return matrix_from_rpy_deg(*tp.rpy_deg)[:, 0]


# --------------------------------------------------------------------------- seed 1 Fig. 10

FIG10_TORCH = (0.707, -0.036, -0.706)


def fig10_block() -> Block:
    w = weld("W-1", [((1836, -25, 314), (1836, 500, 314))], torch=FIG10_TORCH, declared_length_mm=525, line=7,
             passes=2, leg_mm=6.0,
             conditions=WeldingConditions(current_a=250, voltage_v=28, speed_mm_s=6.0, source="file"))
    j = Joint(id="J-1", part_a="527-FR86A-1", part_b="527-FR86A-S1", thickness_a_mm=15.5, thickness_b_mm=18.0,
              welds=[w])
    return Block(name="S6G9", source="s6g9.wld", joints=[j])


def test_fig10_weld_end_to_end_in_object_frame():
    ss = classify(fig10_block())
    assert ss.block == "S6G9" and ss.classifier == "simple-geometry"
    (s,) = ss.seams
    assert (s.id, s.joint, s.position) == ("W-1", "J-1", "H")
    assert s.geometry_class == GeometryClass.HORIZONTAL_LINE
    assert s.torch_case is None
    assert any("torch case not evaluated" in n for n in s.notes)
    assert s.length_mm == 525.0
    assert s.thickness_mm == 15.5  # thinner plate of 15.5 / 18.0
    assert (s.passes, s.leg_mm, s.conditions.current_a) == (2, 6.0, 250)
    assert s.segment_kinds == ["line"]
    assert [p.role for p in s.points] == ["start", "end"]
    assert s.points[0].position == (1836.0, -25.0, 314.0)
    assert s.points[1].position == (1836.0, 500.0, 314.0)
    n = math.sqrt(0.707**2 + 0.036**2 + 0.706**2)  # 0.99979048...
    unit = np.array(FIG10_TORCH) / n
    np.testing.assert_allclose(s.torch, unit, atol=1e-9)
    for tp in s.points:
        np.testing.assert_allclose(tool_z(tp), unit, atol=1e-9)  # tool z = torch direction
        # tool x = travel (+y) made orthogonal to the torch
        x = np.array([0.0, 1.0, 0.0]) - unit[1] * unit
        np.testing.assert_allclose(tool_x(tp), x / np.linalg.norm(x), atol=1e-9)
    # approach / retreat 100 mm back along the torch axis
    np.testing.assert_allclose(s.approach.position, np.array([1836, -25, 314]) - 100 * unit, atol=1e-9)
    np.testing.assert_allclose(s.approach.position, (1765.2852, -21.3992, 384.6148), atol=1e-4)
    np.testing.assert_allclose(s.retreat.position, np.array([1836, 500, 314]) - 100 * unit, atol=1e-9)
    assert s.approach.rpy_deg == s.points[0].rpy_deg and s.retreat.rpy_deg == s.points[-1].rpy_deg


def test_fig10_weld_placed_with_rz_90():
    ss = classify(fig10_block(), Placement(x_mm=1000, y_mm=0, z_mm=0, rz_deg=90))
    (s,) = ss.seams
    # Rz(90): (x, y) -> (-y, x); then + (1000, 0, 0)
    np.testing.assert_allclose(s.points[0].position, (1025.0, 1836.0, 314.0), atol=1e-9)
    np.testing.assert_allclose(s.points[1].position, (500.0, 1836.0, 314.0), atol=1e-9)
    n = math.sqrt(0.707**2 + 0.036**2 + 0.706**2)
    np.testing.assert_allclose(s.torch, np.array([0.036, 0.707, -0.706]) / n, atol=1e-9)
    np.testing.assert_allclose(tool_z(s.points[0]), s.torch, atol=1e-9)
    np.testing.assert_allclose(s.approach.position, np.array(s.points[0].position) - 100 * np.array(s.torch),
                               atol=1e-9)


def test_flat_line_with_vertical_torch_has_rpy_180_0_90():
    s = classify(block(weld("W-1", [((0, 0, 0), (0, 400, 0))]))).seams[0]
    # z = (0,0,-1), x = (0,1,0), y = z x x = (1,0,0): R = [[0,1,0],[1,0,0],[0,0,-1]]
    assert s.points[0].rpy_deg == pytest.approx((180.0, 0.0, 90.0), abs=1e-9)
    assert s.approach.position == pytest.approx((0.0, 0.0, 100.0))
    assert s.thickness_mm == 10.0


def test_declared_length_mismatch_gets_a_note():
    s = classify(block(weld("W-1", [((0, 0, 0), (0, 400, 0))], declared_length_mm=380))).seams[0]
    assert s.length_mm == 400.0
    assert any("declared length 380.0 mm differs" in n for n in s.notes)


# --------------------------------------------------------------------------- lines

def test_vertical_seam_in_gimbal_lock():
    s = classify(block(weld("W-1", [((0, 0, 0), (0, 0, 500))], torch=(1, 0, 0), position="V"))).seams[0]
    assert s.geometry_class == GeometryClass.VERTICAL_LINE
    assert not any("disagrees" in n for n in s.notes)
    # z = (1,0,0), x = (0,0,1), y = (0,-1,0): r20 = 1 -> pitch -90, roll 0, yaw = atan2(-r12, r11) = 180
    assert s.points[0].rpy_deg == pytest.approx((0.0, -90.0, 180.0), abs=1e-9)


def test_position_code_against_geometry_geometry_wins():
    s = classify(block(weld("W-1", [((0, 0, 0), (0, 0, 500))], torch=(1, 0, 0), position="H"))).seams[0]
    assert s.geometry_class == GeometryClass.VERTICAL_LINE
    assert any("position code H disagrees" in n and "geometry wins" in n for n in s.notes)
    s = classify(block(weld("W-1", [((0, 0, 0), (500, 0, 0))], position="V"))).seams[0]
    assert s.geometry_class == GeometryClass.HORIZONTAL_LINE
    assert any("position code V disagrees" in n for n in s.notes)


def test_near_vertical_and_inclined_lines():
    # 11.3 deg from vertical: a vertical line whatever the code
    s = classify(block(weld("W-1", [((0, 0, 0), (100, 0, 500))], torch=(1, 0, 0), position="V"))).seams[0]
    assert s.geometry_class == GeometryClass.VERTICAL_LINE
    # 45 deg: inclined, the code decides
    inclined = [((0, 0, 0), (300, 0, 300))]
    s = classify(block(weld("W-1", inclined, torch=(0, 1, 0), position="V"))).seams[0]
    assert s.geometry_class == GeometryClass.VERTICAL_LINE
    assert any("inclined line (45.0 deg from vertical) classified by position code V" in n for n in s.notes)
    s = classify(block(weld("W-1", inclined, torch=(0, 1, 0), position="PB"))).seams[0]
    assert s.geometry_class == GeometryClass.HORIZONTAL_LINE
    # 40 deg from vertical, unknown code: the nearer band (vertical)
    s = classify(block(weld("W-1", [((0, 0, 0), (math.tan(math.radians(40)) * 100, 0, 100))],
                            torch=(0, 1, 0), position="Q"))).seams[0]
    assert s.geometry_class == GeometryClass.VERTICAL_LINE
    assert any("not a known code" in n for n in s.notes)


# --------------------------------------------------------------------------- arcs, holes, scallops

def test_horizontal_curve_quarter_circle_carries_the_torch():
    r = 500.0
    c45 = r * H
    arc = ((r, 0, 0), (c45, c45, 0), (0, r, 0))
    s = classify(block(weld("W-1", [arc], torch=(-1, 0, -1)))).seams[0]
    assert s.geometry_class == GeometryClass.HORIZONTAL_CURVE
    assert s.length_mm == pytest.approx(r * math.pi / 2)  # 785.398...
    assert [p.role for p in s.points] == ["start", "mid", "end"]
    np.testing.assert_allclose(s.points[1].position, (c45, c45, 0), atol=1e-9)
    # the torch turns with the tangent about +Z: 0, 45 and 90 degrees
    np.testing.assert_allclose(tool_z(s.points[0]), (-H, 0, -H), atol=1e-9)
    np.testing.assert_allclose(tool_z(s.points[1]), (-0.5, -0.5, -H), atol=1e-9)
    np.testing.assert_allclose(tool_z(s.points[2]), (0, -H, -H), atol=1e-9)
    # travel = tangent: +y at the start, (-H, H, 0) at the mid point, -x at the end
    np.testing.assert_allclose(tool_x(s.points[0]), (0, 1, 0), atol=1e-9)
    np.testing.assert_allclose(tool_x(s.points[2]), (-1, 0, 0), atol=1e-9)
    np.testing.assert_allclose(s.retreat.position, np.array((0, r, 0)) - 100 * np.array((0, -H, -H)), atol=1e-9)


def test_mid_point_is_the_arc_mid_not_the_file_mid():
    # file mid at 30 deg of a 90 deg arc: teaching mid point at 45 deg
    r = 200.0
    arc = ((r, 0, 0), (r * math.cos(math.radians(30)), r * 0.5, 0), (0, r, 0))
    s = classify(block(weld("W-1", [arc]))).seams[0]
    np.testing.assert_allclose(s.points[1].position, (r * H, r * H, 0), atol=1e-9)


def test_hole_of_two_half_circles():
    c = np.array([1000.0, 1000.0, 0.0])
    a1 = (tuple(c + (100, 0, 0)), tuple(c + (0, 100, 0)), tuple(c + (-100, 0, 0)))
    a2 = (tuple(c + (-100, 0, 0)), tuple(c + (0, -100, 0)), tuple(c + (100, 0, 0)))
    s = classify(block(weld("W-1", [a1, a2], torch=(1, 0, -1)))).seams[0]
    assert s.geometry_class == GeometryClass.HOLE
    assert s.length_mm == pytest.approx(2 * math.pi * 100)  # 628.3185...
    assert s.segment_kinds == ["arc", "arc"]
    assert [p.role for p in s.points] == ["start", "mid", "via", "mid", "end"]
    np.testing.assert_allclose([p.position for p in s.points],
                               [c + (100, 0, 0), c + (0, 100, 0), c + (-100, 0, 0), c + (0, -100, 0),
                                c + (100, 0, 0)], atol=1e-9)
    # half way round the torch points the other way in x; a full turn brings it back
    np.testing.assert_allclose(tool_z(s.points[2]), (-H, 0, -H), atol=1e-9)
    np.testing.assert_allclose(tool_z(s.points[4]), (H, 0, -H), atol=1e-9)
    assert s.torch_case is None


def test_scallop_with_short_wraps_in_a_vertical_web():
    segs = [((-60, 0, 0), (-35, 0, 0)), ((-35, 0, 0), (0, 0, 35), (35, 0, 0)), ((35, 0, 0), (60, 0, 0))]
    s = classify(block(weld("W-1", segs, torch=(0, 1, -1), position="V"))).seams[0]
    assert s.geometry_class == GeometryClass.SCALLOP
    assert s.length_mm == pytest.approx(25 + math.pi * 35 + 25)
    assert [p.role for p in s.points] == ["start", "via", "mid", "via", "end"]
    np.testing.assert_allclose(s.points[2].position, (0, 0, 35), atol=1e-9)
    assert s.segment_kinds == ["line", "arc", "line"]


def test_small_arc_with_long_line_or_large_radius_is_a_curve():
    segs = [((-335, 0, 0), (-35, 0, 0)), ((-35, 0, 0), (0, 35, 0), (35, 0, 0))]
    assert classify(block(weld("W-1", segs))).seams[0].geometry_class == GeometryClass.HORIZONTAL_CURVE
    big = [((-80, 0, 0), (0, 80, 0), (80, 0, 0))]
    assert classify(block(weld("W-1", big))).seams[0].geometry_class == GeometryClass.HORIZONTAL_CURVE
    assert classify(block(weld("W-1", big)), scallop_max_radius_mm=80).seams[0].geometry_class == \
        GeometryClass.SCALLOP


# --------------------------------------------------------------------------- torch cases on the chain

def test_case1_from_the_preceding_weld_of_the_joint():
    # 15 mm plate end (W-1), then the 300 mm edge (W-2): the triple of test_case1_eqs_1_to_8_by_hand
    w1 = weld("W-1", [((0, 0, 0), (0, 15, 0))])
    w2 = weld("W-2", [((0, 15, 0), (300, 15, 0))], torch=(0.2, -0.7, -0.7))
    s1, s2 = classify(block(w1, w2)).seams
    assert s1.torch_case is None  # nothing ends at W-1's start
    assert s2.torch_case == 1
    assert any("torch case 1 at vertex 0 (l12 = 15.0 mm, l23 = 300.0 mm, preceding edge: weld W-1)" in n
               for n in s2.notes)
    # eq. 8: u_T1 = (-1, -H, H), u_T2 = (1, -H, H); unit axes with the CAD torch's side of the plate (z < 0)
    np.testing.assert_allclose(tool_z(s2.points[0]), (H, 0.5, -0.5), atol=1e-9)
    np.testing.assert_allclose(tool_z(s2.points[1]), (-H, 0.5, -0.5), atol=1e-9)
    np.testing.assert_allclose(s2.torch, (H, 0.5, -0.5), atol=1e-9)
    np.testing.assert_allclose(s2.approach.position, np.array((0, 15, 0)) - 100 * np.array((H, 0.5, -0.5)),
                               atol=1e-9)
    # the option keeps the CAD torch
    s2b = classify(block(w1, w2), torch_from_cases=False).seams[1]
    assert s2b.torch_case == 1
    np.testing.assert_allclose(tool_z(s2b.points[0]), np.array((0.2, -0.7, -0.7)) / math.sqrt(1.02), atol=1e-9)


def test_case1_inside_one_weld_uses_its_own_previous_segment():
    s = classify(block(weld("W-1", [((0, 0, 0), (0, 15, 0)), ((0, 15, 0), (300, 15, 0))]))).seams[0]
    assert s.torch_case == 1
    assert [p.role for p in s.points] == ["start", "via", "end"]
    np.testing.assert_allclose(tool_z(s.points[1]), (H, 0.5, -0.5), atol=1e-9)  # u_T1 at the corner
    np.testing.assert_allclose(tool_z(s.points[2]), (-H, 0.5, -0.5), atol=1e-9)  # u_T2 at the end
    np.testing.assert_allclose(tool_z(s.points[0]), (0, 0, -1), atol=1e-9)  # CAD torch at the start
    # via: outgoing travel +x made orthogonal to the torch: (1,0,0) - H (H, .5, -.5) = (.5, -H/2, H/2), unit
    np.testing.assert_allclose(tool_x(s.points[1]), (H, -0.5, 0.5), atol=1e-9)


def test_case2_concave_corner():
    w1 = weld("W-1", [((0, 0, 0), (0, 300, 0))])
    w2 = weld("W-2", [((0, 300, 0), (400, 300, 0))])
    s = classify(block(w1, w2)).seams[1]
    assert s.torch_case == 2
    # eq. 9: u_T1 = (-H, 1, H), u_T2 = (H, 1, H), |u| = sqrt(2); down-pointing sense
    np.testing.assert_allclose(tool_z(s.points[0]), (0.5, -H, -0.5), atol=1e-9)
    np.testing.assert_allclose(tool_z(s.points[1]), (-0.5, -H, -0.5), atol=1e-9)


def test_case3_seam_stays_with_its_note_and_case4_keeps_cad_torch():
    w1 = weld("W-1", [((0, 0, 0), (10, 0, 0))])
    w2 = weld("W-2", [((10, 0, 0), (10, 12, 0))])
    ss = classify(block(w1, w2))
    assert len(ss.seams) == 2
    s = ss.seams[1]
    assert s.torch_case == 3 and CASE3_NOTE in s.notes
    assert CASE3_NOTE == "case 3: indeterminate, not weldable by the robot"
    np.testing.assert_allclose(tool_z(s.points[0]), (0, 0, -1), atol=1e-9)
    w1 = weld("W-1", [((0, 0, 0), (100, 0, 0))])
    w2 = weld("W-2", [((100, 0, 0), (100, 50, 0))], torch=(0, 0, -1))
    s = classify(block(w1, w2)).seams[1]
    assert s.torch_case == 4 and CASE3_NOTE not in s.notes
    np.testing.assert_allclose(tool_z(s.points[1]), (0, 0, -1), atol=1e-9)


def test_closed_loop_around_a_stiffener_end_wraps_around():
    corners = [(0, 0, 0), (300, 0, 0), (300, 15, 0), (0, 15, 0)]
    welds = [weld(f"W-{i + 1}", [(corners[i], corners[(i + 1) % 4])]) for i in range(4)]
    ss = classify(block(*welds))
    assert [s.torch_case for s in ss.seams] == [1, 1, 1, 1]
    assert "preceding edge: weld W-4" in ss.seams[0].notes[-1]


def test_straight_continuation_and_vertical_legs_are_not_corners():
    w1 = weld("W-1", [((0, 0, 0), (300, 0, 0))])
    w2 = weld("W-2", [((300, 0, 0), (600, 0, 0))])
    assert classify(block(w1, w2)).seams[1].torch_case is None
    w3 = weld("W-3", [((0, 0, 0), (0, 0, 300))], torch=(1, 0, 0), position="V")
    w4 = weld("W-4", [((0, 0, 300), (300, 0, 300))])
    assert classify(block(w3, w4)).seams[1].torch_case is None


def test_seam_case_priority_three_wins():
    # one weld: 10 -> 12 (case 3 at vertex 1) then 12 -> 300 (case 1 at vertex 2)
    segs = [((0, 0, 0), (10, 0, 0)), ((10, 0, 0), (10, 12, 0)), ((10, 12, 0), (310, 12, 0))]
    s = classify(block(weld("W-1", segs))).seams[0]
    assert s.torch_case == 3 and CASE3_NOTE in s.notes


# --------------------------------------------------------------------------- bad input, ids, options

def test_zero_length_segment_names_file_and_line():
    with pytest.raises(CadFileError) as e:
        classify(block(weld("W-9", [((5, 5, 5), (5, 5, 5))], line=42)))
    assert str(e.value).startswith("blk.txt:42: weld W-9: segment 1 has zero length")


def test_collinear_arc_and_unjoined_segments_are_errors():
    with pytest.raises(CadFileError, match="collinear"):
        classify(block(weld("W-1", [((0, 0, 0), (50, 0, 0), (100, 0, 0))], line=3)))
    with pytest.raises(CadFileError, match="segment 2 starts 5.000 mm from the end of segment 1"):
        classify(block(weld("W-1", [((0, 0, 0), (100, 0, 0)), ((105, 0, 0), (200, 0, 0))])))
    with pytest.raises(CadFileError, match="torch vector"):
        classify(block(weld("W-1", [((0, 0, 0), (100, 0, 0))], torch=(0, 0, 0))))


def test_gaps_within_the_join_tolerance_are_snapped():
    s = classify(block(weld("W-1", [((0, 0, 0), (100, 0, 0)), ((100.5, 0, 0), (200, 0, 0))]))).seams[0]
    assert s.points[1].position == (100.0, 0.0, 0.0)
    assert s.length_mm == pytest.approx(200.0)


def test_repeated_weld_ids_are_qualified_by_joint_or_rejected():
    j1 = Joint(id="J-1", part_a="A", part_b="B", thickness_a_mm=10, thickness_b_mm=10,
               welds=[weld("W-1", [((0, 0, 0), (100, 0, 0))])])
    j2 = Joint(id="J-2", part_a="A", part_b="C", thickness_a_mm=10, thickness_b_mm=8,
               welds=[weld("W-1", [((0, 50, 0), (100, 50, 0))], joint="J-2")])
    ss = classify(block(joints=[j1, j2]))
    assert [s.id for s in ss.seams] == ["J-1/W-1", "J-2/W-1"]
    assert ss.seams[1].thickness_mm == 8
    dup = Joint(id="J-1", part_a="A", part_b="B", thickness_a_mm=10, thickness_b_mm=10,
                welds=[weld("W-1", [((0, 0, 0), (100, 0, 0))]), weld("W-1", [((0, 9, 0), (100, 9, 0))], line=12)])
    with pytest.raises(CadFileError, match="blk.txt:12: weld id W-1 appears twice in joint J-1"):
        classify(block(joints=[dup]))


def test_options_are_validated():
    with pytest.raises(ValidationError):
        SimpleGeometryClassifier.Options(thin_mm=300)
    with pytest.raises(ValidationError):
        SimpleGeometryClassifier.Options(vertical_deg=60, horizontal_deg=45)
    with pytest.raises(ValidationError):
        SimpleGeometryClassifier.Options(vertical_codes=["V", "H"])
    with pytest.raises(ValidationError):
        SimpleGeometryClassifier.Options(clerance_mm=5)  # unknown key


def test_classification_is_deterministic_and_file_ordered():
    c45 = 500 * H
    b = block(weld("W-3", [((500, 0, 0), (c45, c45, 0), (0, 500, 0))], torch=(-1, 0, -1)),
              weld("W-1", [((0, 0, 0), (0, 15, 0))]), weld("W-2", [((0, 15, 0), (300, 15, 0))]))
    a = classify(b, Placement(x_mm=123.4, y_mm=-50, rz_deg=33.3)).model_dump_json()
    again = classify(b, Placement(x_mm=123.4, y_mm=-50, rz_deg=33.3)).model_dump_json()
    assert a == again
    assert [s["id"] for s in json.loads(a)["seams"]] == ["W-3", "W-1", "W-2"]


def test_registering_module_does_not_import_numpy():
    code = ("import sys, olp_core.classify.simple_geometry; "
            "print(sorted(m for m in ('numpy', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_closed_straight_weld_uses_its_own_last_segment():
    corners = [(0, 0, 0), (300, 0, 0), (300, 15, 0), (0, 15, 0)]
    segs = [(corners[i], corners[(i + 1) % 4]) for i in range(4)]
    s = classify(block(weld("W-1", segs))).seams[0]
    assert s.geometry_class == GeometryClass.HORIZONTAL_LINE
    assert "closed straight path" in s.notes
    assert s.torch_case == 1
    assert [p.role for p in s.points] == ["start", "via", "via", "via", "end"]
    assert any("vertex 0" in n and "segment 4 of the same weld" in n for n in s.notes)
    assert sum(n.startswith("torch case 1 at vertex") for n in s.notes) == 4


def test_builtin_registers_simple_geometry():
    from olp_core import builtin

    got = {}
    builtin.olp_register_geometry_classifiers(lambda name, cls: got.setdefault(name, cls))
    assert got == {"simple-geometry": SimpleGeometryClassifier}
