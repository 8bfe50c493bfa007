"""The neutral program planner (seed 1 §4.2, Fig. 12): numbering, via points, touch, reversal, case 3."""

from __future__ import annotations

import math

import pytest
from pydantic import ValidationError

from olp_core.domain import Cell, RobotMount, RobotSequence, Seam, SeamSet, SeamVisit, Sequence, WeldingConditions
from olp_core.domain.seam import TeachingPoint
from olp_core.errors import UserInputError
from olp_core.plan import PlanOptions, plan_programs, touch_directions

TORCH = (0.7071, 0.0, -0.7071)


RPY = (135.0, 0.0, 90.0)
"""Tool z along TORCH, tool x along +Y (the seams' travel)."""


def _tp(role, p):
    return TeachingPoint(role=role, position=p, rpy_deg=RPY)


def seam(sid, points, roles=None, geometry="horizontal_line", **kw) -> Seam:
    roles = roles or ["start"] + ["end"] * (len(points) - 1)
    back = lambda p: tuple(p[i] - 100.0 * TORCH[i] for i in range(3))  # noqa: E731
    return Seam(id=sid, joint="J-1", position="H", geometry_class=geometry, length_mm=500.0, thickness_mm=15.5,
                leg_mm=6.0, torch=TORCH, points=[_tp(r, p) for r, p in zip(roles, points)],
                approach=_tp("approach", back(points[0])), retreat=_tp("retreat", back(points[-1])), **kw)


S1 = seam("W-1", [(1836.0, -25.0, 314.0), (1836.0, 500.0, 314.0)])
S2 = seam("W-2", [(3000.0, 0.0, 20.0), (3000.0, 600.0, 20.0)])
CELL = Cell(robots=[RobotMount(name="R1", model="m"), RobotMount(name="R2", model="m")])


def _plan(visits, seams=(S1, S2), robot="R1", **opts):
    seq = Sequence(sequencer="t", robots=[RobotSequence(robot=robot, visits=visits)])
    return plan_programs(SeamSet(block="B", classifier="t", seams=list(seams)), seq, CELL, "B",
                         PlanOptions(**opts) if opts else None)


def _first_use(prog):
    order = []
    for s in prog.steps:
        for n in (s.via, s.point):
            if n and n not in order:
                order.append(n)
    return order


def test_points_are_numbered_in_order_of_first_use():
    prog = _plan([SeamVisit(seam="W-1"), SeamVisit(seam="W-2")]).programs[0]
    assert prog.name == "B_R1" and prog.robot == "R1" and prog.block == "B"
    names = [p.name for p in prog.points]
    assert names == [f"T{i:02d}" for i in range(1, 15)]
    assert _first_use(prog) == names
    assert [p.role for p in prog.points] == ["via", "approach", "approach", "start", "end", "retreat",
                                             "via", "via", "approach", "approach", "start", "end", "retreat", "via"]
    kinds = [s.kind for s in prog.steps]
    assert kinds[0] == "home" and kinds[-1] == "home"
    assert kinds.count("arc_on") == 2 and kinds.count("touch") == 4


def test_via_points_lift_to_the_safe_height_of_both_seams():
    prog = _plan([SeamVisit(seam="W-1"), SeamVisit(seam="W-2")]).programs[0]
    p = {q.name: q.position for q in prog.points}
    # W-1's highest point is its approach at z = 314 + 70.71; + 100 mm clearance
    assert p["T01"] == (1765.3, -25.0, 484.7)          # from home: above W-1's approach
    assert p["T07"] == (1765.3, 500.0, 484.7)          # above W-1's retreat
    assert p["T08"] == (2929.3, 0.0, 484.7)            # above W-2's approach, same height
    assert p["T14"] == (2929.3, 600.0, 190.7)          # after W-2: its own top 90.71 + 100
    # the via points are travel, not part of a seam
    assert all(s.seam is None for s in prog.steps if s.point in ("T01", "T07", "T08", "T14"))


def test_touch_group_of_a_horizontal_fillet():
    prog = _plan([SeamVisit(seam="W-2")], seams=(S2,)).programs[0]
    steps = [s for s in prog.steps if s.seam == "W-2"]
    assert [s.kind for s in steps] == ["move_joint", "move_linear", "touch", "shift", "touch", "move_linear",
                                       "arc_on", "move_linear", "arc_off", "move_linear"]
    # touch start on the torch axis, 30 mm off the web and 30 mm above the plate
    assert prog.point(steps[1].point).position == (2970.0, 0.0, 50.0)
    assert steps[2].direction == (1.0, 0.0, 0.0) and steps[2].distance_mm == 100.0 and steps[2].speed_mm_s == 35.0
    assert steps[3].offset_mm == (-10.0, 0.0, 0.0)
    assert steps[4].direction == (0.0, 0.0, -1.0)
    assert steps[7].speed_mm_s == 6.0           # no conditions: the default weld speed


def test_touch_directions():
    # seed 1 Fig. 10: torch 0.707,-0.036,-0.706 on a seam along +Y -> web +X, plate -Z
    assert touch_directions((0.707, -0.036, -0.706), (0.0, 1.0, 0.0)) == ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0))
    # a torch 30 deg below horizontal: plates at -75 and +15 deg, 15 deg from the axes (not snapped)
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    web, plate = touch_directions((c, 0.0, -s), (0.0, 1.0, 0.0))
    assert web == (0.966, 0.0, 0.259) and plate == (0.259, 0.0, -0.966)
    assert touch_directions((0.0, 1.0, 0.0), (0.0, 1.0, 0.0)) is None


def test_reversed_visit_welds_end_to_start_and_swaps_approach_and_retreat():
    prog = _plan([SeamVisit(seam="W-2", reversed=True)], seams=(S2,)).programs[0]
    steps = [s for s in prog.steps if s.seam == "W-2"]
    on = [s.kind for s in steps].index("arc_on")
    assert prog.point(steps[0].point).position == (2929.3, 600.0, 90.7)      # W-2's retreat point
    assert prog.point(steps[on - 1].point).position == (3000.0, 600.0, 20.0)  # weld starts at W-2's end
    assert prog.point(steps[on + 1].point).position == (3000.0, 0.0, 20.0)
    assert prog.point(steps[-1].point).position == (2929.3, 0.0, 90.7)       # leaves at W-2's approach
    assert steps[2].direction == (1.0, 0.0, 0.0) and steps[4].direction == (0.0, 0.0, -1.0)


def test_arc_pieces_become_circular_moves_through_the_mid_point():
    arc = seam("W-3", [(200.0, 0.0, 20.0), (141.421, 141.421, 20.0), (0.0, 200.0, 20.0)],
               roles=["start", "mid", "end"], geometry="horizontal_curve")
    prog = _plan([SeamVisit(seam="W-3")], seams=(arc,)).programs[0]
    circ = [s for s in prog.steps if s.kind == "move_circular"]
    assert len(circ) == 1
    assert prog.point(circ[0].via).position == (141.4, 141.4, 20.0) and prog.point(circ[0].via).role == "mid"
    assert prog.point(circ[0].point).position == (0.0, 200.0, 20.0)


def test_holes_and_disabled_touch_get_no_touch_steps():
    hole = seam("W-4", [(100.0, 0.0, 20.0), (0.0, 100.0, 20.0), (-100.0, 0.0, 20.0), (0.0, -100.0, 20.0),
                        (100.0, 0.0, 20.0)], roles=["start", "mid", "end", "mid", "end"], geometry="hole")
    prog = _plan([SeamVisit(seam="W-4")], seams=(hole,)).programs[0]
    assert "touch" not in [s.kind for s in prog.steps]
    circ = [s for s in prog.steps if s.kind == "move_circular"]
    start = next(s for s in prog.steps if s.kind == "arc_on")
    first = prog.steps[prog.steps.index(start) - 1].point
    assert len(circ) == 2 and circ[1].point == first          # the closing point reuses the start's name
    prog = _plan([SeamVisit(seam="W-1")], seams=(S1,), touch=False).programs[0]
    assert "touch" not in [s.kind for s in prog.steps] and len(prog.points) == 6


def test_case_3_seams_are_skipped_and_reported():
    c3 = seam("W-5", [(0.0, 0.0, 20.0), (0.0, 10.0, 20.0)], torch_case=3)
    c3b = seam("W-6", [(0.0, 0.0, 20.0), (0.0, 10.0, 20.0)], torch_case=3)
    seqs = Sequence(sequencer="t", robots=[
        RobotSequence(robot="R1", visits=[SeamVisit(seam="W-5"), SeamVisit(seam="W-1"), SeamVisit(seam="W-6")]),
        RobotSequence(robot="R2", visits=[SeamVisit(seam="W-6")]),
    ])
    res = plan_programs(SeamSet(block="B", classifier="t", seams=[S1, c3, c3b]), seqs, CELL, "B")
    assert [p.robot for p in res.programs] == ["R1"]             # R2 has nothing left to weld
    assert {s.seam for s in res.programs[0].steps} == {None, "W-1"}
    assert [(s.seam, s.robot) for s in res.skipped] == [("W-5", "R1"), ("W-6", "R1"), ("W-6", "R2")]
    assert res.skipped[0].reason.startswith("case 3")


def test_case_3_is_the_typed_torch_case_not_a_note():
    noted = seam("W-6", [(0.0, 0.0, 20.0), (0.0, 10.0, 20.0)], notes=["case 3: both edges shorter than 20 mm"])
    seqs = Sequence(sequencer="t", robots=[RobotSequence(robot="R1", visits=[SeamVisit(seam="W-6")])])
    res = plan_programs(SeamSet(block="B", classifier="t", seams=[noted]), seqs, CELL, "B")
    assert res.skipped == [] and {s.seam for s in res.programs[0].steps} == {None, "W-6"}


def test_seam_conditions_go_on_arc_on_and_set_the_weld_speed():
    c = WeldingConditions(current_a=250.0, voltage_v=28.0, speed_mm_s=7.5)
    s = S2.model_copy(update={"conditions": c})
    prog = _plan([SeamVisit(seam="W-2")], seams=(s,)).programs[0]
    i = [x.kind for x in prog.steps].index("arc_on")
    assert prog.steps[i].conditions == c and prog.steps[i + 1].speed_mm_s == 7.5


def test_bad_sequences_and_options():
    with pytest.raises(UserInputError, match="names seam 'W-9'"):
        _plan([SeamVisit(seam="W-9")])
    with pytest.raises(UserInputError, match="names robot 'R7'"):
        _plan([SeamVisit(seam="W-1")], robot="R7")
    with pytest.raises(ValidationError, match="touch_standoff_mm"):
        PlanOptions(touch_standoff_mm=120.0)
    with pytest.raises(ValidationError):
        PlanOptions(clearance_mm=100.0, colour="red")


def test_deterministic():
    a = _plan([SeamVisit(seam="W-1"), SeamVisit(seam="W-2", reversed=True)])
    b = _plan([SeamVisit(seam="W-1"), SeamVisit(seam="W-2", reversed=True)])
    assert a.model_dump_json() == b.model_dump_json()


def test_via_points_clear_the_plates_between_two_seams_when_the_block_is_given():
    import trimesh

    from olp_core.domain import Block, BlockGeometry, Mesh

    b = trimesh.creation.box(extents=(14.0, 3000.0, 800.0))
    b.apply_translation((2500.0, 300.0, 400.0))  # a floor 800 high between S1 (x 1836) and S2 (x 3000)
    floor = Mesh(name="FL", vertices=[tuple(v) for v in b.vertices.tolist()],
                 faces=[tuple(f) for f in b.faces.tolist()])
    blk = Block(name="B", geometry=BlockGeometry(meshes=[floor]))
    seq = Sequence(sequencer="t", robots=[RobotSequence(robot="R1",
                                                        visits=[SeamVisit(seam="W-1"), SeamVisit(seam="W-2")])])
    ss = SeamSet(block="B", classifier="t", seams=[S1, S2])
    plain = plan_programs(ss, seq, CELL, "B").programs[0]
    aware = plan_programs(ss, seq, CELL, "B", block=blk).programs[0]

    def via_z(prog):
        return [p.position[2] for p in prog.points if p.role == "via"]

    # without the block: 100 mm over the seams' highest point (S1's approach, 314 + 70.7)
    assert via_z(plain)[1:3] == pytest.approx([384.7 + 100.0] * 2, abs=0.06)
    # with it: 100 mm over the floor's top edge on the way from W-1 to W-2
    assert via_z(aware)[1:3] == pytest.approx([900.0, 900.0])
    # the first via (from home, above W-1 only) does not see the floor 600 mm away
    assert via_z(aware)[0] == pytest.approx(via_z(plain)[0])
