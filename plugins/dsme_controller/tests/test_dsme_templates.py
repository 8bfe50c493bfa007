"""Each simple-geometry template on a hand-made seam: the instruction sequence it produces."""

from __future__ import annotations

import pytest

from olp_core.domain import RobotSequence, SeamSet, SeamVisit, Sequence, WeldingConditions
from olp_core.errors import UserInputError
from olp_core.plan import plan_programs
from olp_dsme_controller.templates import seam_instructions, template_for

COND = WeldingConditions(current_a=260.0, voltage_v=29.0, speed_mm_s=6.0, wire_feed_m_min=10.0, weave_mm=0.0)
TOUCH = ["RMOVL", "RTOUCH", "RIMOV", "RTOUCH"]


def _seam_ops(kit, seam, conditions=COND, fill=True):
    cell = kit.two_robot_cell()
    seq = Sequence(sequencer="t", robots=[RobotSequence(robot="R1", visits=[SeamVisit(seam=seam.id)])])
    prog = plan_programs(SeamSet(block="B", classifier="t", seams=[seam]), seq, cell, "B").programs[0]
    steps = [s for s in prog.steps if s.seam == seam.id]
    return seam_instructions(template_for(seam.geometry_class), seam.id, steps, condition=1,
                             conditions=conditions, fill_conditions=fill), prog


def _arc(cx, cy, r, z, a0, a1, n):
    import math

    return [(round(cx + r * math.cos(math.radians(a0 + (a1 - a0) * i / n)), 3),
             round(cy + r * math.sin(math.radians(a0 + (a1 - a0) * i / n)), 3), z) for i in range(n + 1)]


def test_horizontal_line(kit):
    ops, _ = _seam_ops(kit, kit.make_seam("W-1", [(1000.0, 0.0, 20.0), (1000.0, 500.0, 20.0)]))
    assert [m for m, _ in ops] == ["PSET", "RMOVJ", *TOUCH, "RMOVL", "ARCON", "RMOVL", "ARCOF", "RMOVL"]
    assert ops[3][1] == ("V=035.0", "X1", "Y0", "Z0", "L100", "P00")   # the web, along +X
    assert ops[4][1] == ("V=030.0", "x=-10", "y=0", "z=0", "CRD=BASE")   # back off 10 mm
    assert ops[5][1] == ("V=035.0", "X0", "Y0", "Z-1", "L100", "P00")   # the base plate, down
    assert ops[7][1] == ("C01", "A=260.0", "V=29.0", "S=6.0", "F=10.0", "W=0.0")
    assert ops[8][1][1:] == ("V=006.0", "PL=0")                          # weld at the condition's speed


def test_horizontal_curve_uses_rmovc_through_mid(kit):
    pts = _arc(0.0, 0.0, 200.0, 20.0, 0.0, 90.0, 2)   # start, mid, end of a quarter circle
    seam = kit.make_seam("W-2", pts, geometry="horizontal_curve", roles=["start", "mid", "end"])
    ops, prog = _seam_ops(kit, seam)
    assert [m for m, _ in ops] == ["PSET", "RMOVJ", *TOUCH, "RMOVL", "ARCON", "RMOVC", "ARCOF", "RMOVL"]
    mid, end = ops[8][1][0], ops[8][1][1]
    # rounded to 0.1 mm at the planner's boundary
    assert prog.point(mid).position == (141.4, 141.4, 20.0) and prog.point(end).position == (0.0, 200.0, 20.0)
    # tangent at the start is +Y, torch +X/down: the touch directions are +X and -Z
    assert ops[3][1][1:4] == ("X1", "Y0", "Z0") and ops[5][1][1:4] == ("X0", "Y0", "Z-1")


def test_vertical_line_touches_both_walls_and_welds_with_weave(kit):
    seam = kit.make_seam("W-3", [(0.0, 0.0, 20.0), (0.0, 0.0, 520.0)], geometry="vertical_line", position="V",
                         torch=(0.7071, 0.7071, 0.0))
    weave = WeldingConditions(current_a=230.0, voltage_v=26.5, speed_mm_s=4.5, weave_mm=5.0)
    ops, _ = _seam_ops(kit, seam, conditions=weave)
    assert [m for m, _ in ops] == ["PSET", "RMOVJ", *TOUCH, "RMOVL", "ARCON", "RMOVL", "ARCOF", "RMOVL"]
    assert ops[3][1][1:4] == ("X0", "Y1", "Z0") and ops[5][1][1:4] == ("X1", "Y0", "Z0")
    assert ops[4][1][1:4] == ("x=0", "y=-10", "z=0")
    assert ops[7][1] == ("C01", "A=230.0", "V=26.5", "S=4.5", "W=5.0")
    assert ops[8][1][1] == "V=004.5"
    assert template_for("vertical_line").condition_position == "V"


def test_scallop_has_no_touch(kit):
    pts = _arc(500.0, 0.0, 35.0, 20.0, 180.0, 0.0, 2)
    seam = kit.make_seam("W-4", pts, geometry="scallop", roles=["start", "mid", "end"])
    ops, _ = _seam_ops(kit, seam)
    assert [m for m, _ in ops] == ["PSET", "RMOVJ", "RMOVL", "ARCON", "RMOVC", "ARCOF", "RMOVL"]


def test_hole_is_two_arcs_closing_on_the_start_point(kit):
    pts = _arc(0.0, 0.0, 100.0, 20.0, 0.0, 360.0, 4)       # start, mid, end, mid, start
    seam = kit.make_seam("W-5", pts, geometry="hole", roles=["start", "mid", "end", "mid", "end"])
    ops, _ = _seam_ops(kit, seam, fill=False)
    assert [m for m, _ in ops] == ["PSET", "RMOVJ", "RMOVL", "ARCON", "RMOVC", "RMOVC", "ARCOF", "RMOVL"]
    start = ops[2][1][0]
    assert ops[4][1][2:] == ("V=006.0", "PL=1")   # continuous into the second arc
    assert ops[5][1][1] == start and ops[5][1][3] == "PL=0"   # closes on the start point's name
    assert ops[3][1] == ("C01",)   # standard program: condition number only


def test_spot_dwells(kit):
    seam = kit.make_seam("S-1", [(10.0, 20.0, 30.0)], geometry="spot")
    ops, _ = _seam_ops(kit, seam)
    assert [m for m, _ in ops] == ["PSET", "RMOVJ", "RMOVL", "ARCON", "RMOVL", "ARCOF", "RMOVL"]
    assert ops[4][1][0] == ops[2][1][0] and ops[4][1][-1] == "D1"


def test_template_rejects_steps_that_do_not_fit(kit):
    pts = _arc(0.0, 0.0, 200.0, 20.0, 0.0, 90.0, 2)
    seam = kit.make_seam("W-6", pts, geometry="horizontal_curve", roles=["start", "mid", "end"])
    _, prog = _seam_ops(kit, seam)
    steps = [s for s in prog.steps if s.seam == "W-6"]
    with pytest.raises(UserInputError, match="seam W-6: the horizontal line template welds with move_linear, "
                                              "found move_circular"):
        seam_instructions(template_for("horizontal_line"), "W-6", steps, condition=1, conditions=COND,
                          fill_conditions=False)
    with pytest.raises(UserInputError, match="the hole template does not touch-sense"):
        seam_instructions(template_for("hole"), "W-6", steps, condition=1, conditions=COND, fill_conditions=False)
