"""Touch pairs that meet the seam's own plates wherever the block lies (olp_core.touch_check)."""

from __future__ import annotations

import pytest
import trimesh

from olp_core.domain import Cell, RobotMount, RobotSequence, Seam, SeamSet, SeamVisit, Sequence
from olp_core.domain.block import Block, BlockGeometry, Mesh
from olp_core.domain.seam import TeachingPoint
from olp_core.geometry.raycast import BlockRays
from olp_core.geometry.rotations import matrix_from_torch, rpy_deg_from_matrix
from olp_core.plan import PlanOptions, plan_programs
from olp_core.touch_check import search_directions_along_plate_normals, touch_pair_problem

CELL = Cell(robots=[RobotMount(name="R1", model="m")])
FROM_MINUS_X = (0.7071, 0.0, -0.7071)
"""Torch into the fillet on the web's -X face, 45° down."""


def plate(name, lo, hi) -> Mesh:
    """A box plate from corner ``lo`` to corner ``hi``, mm."""
    b = trimesh.creation.box(extents=[h - low for low, h in zip(lo, hi)])
    b.apply_translation([(low + h) / 2 for low, h in zip(lo, hi)])
    return Mesh(name=name, vertices=[tuple(v) for v in b.vertices.tolist()], faces=[tuple(f) for f in b.faces.tolist()])


def block(*extra: Mesh, web_y=(-400.0, 400.0)) -> Block:
    """A 16 mm base plate (top at z = 0) and a 12 mm web at x = 0 .. 12, 300 mm high."""
    base = plate("BP", (-1000, -1000, -16), (1000, 1000, 0))
    web = plate("WEB", (0, web_y[0], 0), (12, web_y[1], 300))
    return Block(name="B", geometry=BlockGeometry(meshes=[base, web, *extra]))


def tp(role, p, torch=FROM_MINUS_X, travel=(0.0, 1.0, 0.0)) -> TeachingPoint:
    rpy = tuple(round(a, 3) for a in rpy_deg_from_matrix(matrix_from_torch(torch, travel)))
    return TeachingPoint(role=role, position=p, rpy_deg=rpy)


def fillet(points, torch=FROM_MINUS_X) -> Seam:
    a, b = points[0], points[-1]
    back = lambda p: tuple(p[i] - 100.0 * torch[i] for i in range(3))  # noqa: E731
    return Seam(id="W-1", joint="J-1", position="H", geometry_class="horizontal_line", length_mm=800.0,
                thickness_mm=12.0, leg_mm=6.0, torch=torch, points=[tp("start", a), tp("end", b)],
                approach=tp("approach", back(a)), retreat=tp("retreat", back(b)))


def plan(seam, blk, reversed_=False, **opts):
    seq = Sequence(sequencer="t", robots=[RobotSequence(robot="R1", visits=[SeamVisit(seam=seam.id,
                                                                                        reversed=reversed_)])])
    return plan_programs(SeamSet(block="B", classifier="t", seams=[seam]), seq, CELL, "B", PlanOptions(**opts),
                         block=blk)


def touch_steps(result):
    (prog,) = result.programs
    steps = [s for s in prog.steps if s.seam == "W-1"]
    start = next(prog.point(s.point).position for s, n in zip(steps, steps[1:]) if n.kind == "touch")
    return start, [s for s in steps if s.kind == "touch"]


def test_a_plain_fillet_is_touched_square_to_both_plates():
    res = plan(fillet([(0.0, -380.0, 0.0), (0.0, 380.0, 0.0)]), block(), touch_inset_mm=20.0)
    assert res.untouched == []
    start, touches = touch_steps(res)
    assert start == (-30.0, -360.0, 30.0)  # 30 mm off each plate, 20 mm inside the seam
    assert [t.direction for t in touches] == [(1.0, 0.0, 0.0), (0.0, 0.0, -1.0)]


def test_a_search_at_a_plates_end_is_unsound_and_the_planner_moves_inside():
    rays = BlockRays.from_block(block(), CELL.placement)
    web, down = (1.0, 0.0, 0.0), (0.0, 0.0, -1.0)
    kw = dict(backoff_mm=10.0, distance_mm=100.0, tolerance_mm=5.0)
    # at the web's very end (y = -400): a block 5 mm off in +y leaves the web search in the air
    at_end = touch_pair_problem(rays, (0.0, -400.0, 0.0), (-30.0, -400.0, 30.0), web, down, **kw)
    assert at_end == "the web search meets no plate with the block 5 mm off in +y"
    assert touch_pair_problem(rays, (0.0, -380.0, 0.0), (-30.0, -380.0, 30.0), web, down, **kw) is None
    # 5.5 mm from the end a 5 mm tolerance is met; 4 mm from it only a tolerance below 4 mm
    assert touch_pair_problem(rays, (0.0, -394.5, 0.0), (-30.0, -394.5, 30.0), web, down, **kw) is None
    assert touch_pair_problem(rays, (0.0, -396.0, 0.0), (-30.0, -396.0, 30.0), web, down,
                              **{**kw, "tolerance_mm": 3.5}) is None
    assert touch_pair_problem(rays, (0.0, -396.0, 0.0), (-30.0, -396.0, 30.0), web, down, **kw) is not None
    # the planner, asked to touch at the entry point of a seam starting at the web's end,
    # tries its other insets: 40 mm inside is sound
    res = plan(fillet([(0.0, -400.0, 0.0), (0.0, 400.0, 0.0)]), block(), touch_inset_mm=0.0)
    assert res.untouched == [] and touch_steps(res)[0] == (-30.0, -360.0, 30.0)


def test_a_nearer_plate_in_the_way_leaves_the_seam_untouched_with_the_reason():
    bar = plate("BAR", (-20.0, -500.0, 10.0), (-15.0, 500.0, 50.0))  # between the torch and the web
    res = plan(fillet([(0.0, -380.0, 0.0), (0.0, 380.0, 0.0)]), block(bar), touch_inset_mm=20.0)
    (u,) = res.untouched
    assert u.seam == "W-1" and u.robot == "R1"
    assert u.reason.startswith("no sound touch pair (inset 20 mm: the web search meets another plate 10.0 mm "
                               "from its start; inset 0 mm: ")
    (prog,) = res.programs
    assert [s.kind for s in prog.steps if s.seam == "W-1"].count("touch") == 0  # welded at its CAD position
    # without the block nothing is checked: the pair is planned blind
    seq = Sequence(sequencer="t", robots=[RobotSequence(robot="R1", visits=[SeamVisit(seam="W-1")])])
    blind = plan_programs(SeamSet(block="B", classifier="t", seams=[fillet([(0.0, -380.0, 0.0),
                                                                            (0.0, 380.0, 0.0)])]),
                          seq, CELL, "B", PlanOptions(touch_inset_mm=20.0))
    assert blind.untouched == [] and len(touch_steps(blind)[1]) == 2


def test_search_directions_are_turned_onto_the_plate_normals():
    rays = BlockRays.from_block(block(), CELL.placement)
    # a torch with a 10° wall angle gives searches 10° off the plates' normals
    web, down = search_directions_along_plate_normals(rays, (-30.0, 0.0, 30.0), (0.985, 0.0, 0.174),
                                                      (0.174, 0.0, -0.985), distance_mm=100.0)
    assert web == pytest.approx((1.0, 0.0, 0.0), abs=1e-12) and down == pytest.approx((0.0, 0.0, -1.0), abs=1e-12)
    # a plate met at more than 30° from the search is not taken for its plate
    web, _ = search_directions_along_plate_normals(rays, (-30.0, 0.0, 30.0), (0.5, 0.0, 0.866), (0.0, 0.0, -1.0),
                                                   distance_mm=100.0)
    assert web == (0.5, 0.0, 0.866)


def test_a_reversed_seam_round_a_plates_end_is_touched_from_the_face_it_starts_on():
    """Like fr65's bracket wraps: forward the seam starts on the web's -X face, reversed it
    starts on the +X face, and the touch pair follows the entry point's own torch."""
    from_plus_x = (-0.7071, 0.0, -0.7071)
    pts = [tp("start", (0.0, 300.0, 0.0), travel=(0.0, 1.0, 0.0)),
           tp("end", (0.0, 400.0, 0.0), travel=(0.0, 1.0, 0.0)),
           tp("end", (12.0, 400.0, 0.0), torch=from_plus_x, travel=(0.0, -1.0, 0.0)),
           tp("end", (12.0, 300.0, 0.0), torch=from_plus_x, travel=(0.0, -1.0, 0.0))]
    seam = Seam(id="W-1", joint="J-1", position="H", geometry_class="horizontal_line", length_mm=212.0,
                thickness_mm=12.0, leg_mm=6.0, torch=FROM_MINUS_X, points=pts,
                approach=tp("approach", (-70.7, 300.0, 70.7)),
                retreat=tp("retreat", (82.7, 300.0, 70.7), torch=from_plus_x, travel=(0.0, -1.0, 0.0)))
    fwd = plan(seam, block(web_y=(-400.0, 400.0)), touch_inset_mm=20.0)
    rev = plan(seam, block(web_y=(-400.0, 400.0)), reversed_=True, touch_inset_mm=20.0)
    assert fwd.untouched == [] and rev.untouched == []
    assert touch_steps(fwd)[0] == (-30.0, 320.0, 30.0)
    start, touches = touch_steps(rev)
    assert start == (42.0, 320.0, 30.0)  # 30 mm off the web's +X face (x = 12)
    assert [t.direction for t in touches] == [(-1.0, 0.0, 0.0), (0.0, 0.0, -1.0)]
