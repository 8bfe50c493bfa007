"""The floor's building blocks (issue 14): footprints, the layout rules, merging blocks with
prefixed ids, and placed_floor with nominal poses. Pure functions on hand-made blocks."""

from __future__ import annotations

import numpy as np
import pytest

from olp_core.context import StageContext
from olp_core.domain import (Block, BlockGeometry, BlockSet, Cell, Floor, FloorBlock, Joint, KeepOut, Mesh, Part,
                             Placement, RobotMount, Segment, Weld)
from olp_core.errors import UserInputError
from olp_core.floor.layout import (FloorLayoutError, check_floor_layout, convex_hull_xy, footprint_mm,
                                   floor_layout_problems, overlap_depth_mm)
from olp_core.floor.merge import block_member, floor_block
from olp_core.floor.place import placed_floor


def plate_block(name: str, size=(2000.0, 1000.0), *, mesh: bool = True) -> Block:
    """A plate ``size`` mm with its corner at {O}'s origin, one straight weld along y at
    x = 500 and one arc."""
    w, h = size
    verts = [(0, 0, 0), (w, 0, 0), (w, h, 0), (0, h, 0), (0, 0, -12), (w, 0, -12), (w, h, -12), (0, h, -12)]
    faces = [(0, 1, 2), (0, 2, 3), (4, 6, 5), (4, 7, 6)]
    welds = [Weld(id="W-1", joint="J-1", position="H", torch=(1.0, 0.0, -1.0),
                  segments=[Segment(start=(500, 100, 0), end=(500, 900, 0))]),
             Weld(id="W-2", joint="J-1", position="H", torch=(0.0, 0.0, -1.0),
                  segments=[Segment(start=(1000, 500, 0), mid=(1100, 600, 0), end=(1200, 500, 0))])]
    return Block(name=name, source=f"{name}.wld", joints=[Joint(id="J-1", part_a="P1", part_b="P2", thickness_a_mm=12,
                                                                  thickness_b_mm=10, welds=welds)],
                 parts=[Part(name="P1", thickness_mm=12), Part(name="P2", thickness_mm=10)],
                 geometry=BlockGeometry(meshes=[Mesh(name="P1", vertices=verts, faces=faces)] if mesh else []),
                 base=(10.0, 20.0, 0.0, 0.0), info={"frame": "65"})


def ctx(floor: Floor | None = None) -> StageContext:
    return StageContext(cell=Cell(robots=[RobotMount(name="R1", model="toy-arm")], floor=floor), out_dir=".",
                        job_name="day1")


def test_the_footprint_is_the_hull_of_the_plates_or_else_of_the_welds():
    hull = footprint_mm(plate_block("A"))
    assert sorted(map(tuple, hull)) == [(0, 0), (0, 1000), (2000, 0), (2000, 1000)]
    bare = footprint_mm(plate_block("A", mesh=False))  # weld points: (500,100), (500,900), the arc's three;
    assert sorted(map(tuple, bare)) == [(500, 100), (500, 900), (1100, 600), (1200, 500)]  # (1000,500) inside
    assert footprint_mm(Block(name="empty")).shape == (0, 2)
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [0.5, 0]])
    assert len(convex_hull_xy(pts)) == 4  # the inner point and the one on an edge are dropped


def test_merging_prefixes_every_id_and_moves_every_point():
    cad = BlockSet(blocks=[FloorBlock(name="A", block=plate_block("FR65")),
                           FloorBlock(name="B", block=plate_block("FR66"))])
    poses = {"A": Placement(), "B": Placement(x_mm=5000.0, y_mm=100.0, z_mm=30.0, rz_deg=90.0)}
    floor = floor_block(cad, poses, name="day1")
    assert floor.name == "day1" and floor.base is None and floor.source is None
    assert [j.id for j in floor.joints] == ["A.J-1", "B.J-1"]
    assert [(j.part_a, j.part_b) for j in floor.joints] == [("A.P1", "A.P2"), ("B.P1", "B.P2")]
    assert [p.name for p in floor.parts] == ["A.P1", "A.P2", "B.P1", "B.P2"]
    assert [m.name for m in floor.geometry.meshes] == ["A.P1", "B.P1"]
    assert [w.id for w in floor.welds()] == ["A.W-1", "A.W-2", "B.W-1", "B.W-2"]
    assert floor.info == {"A.frame": "65", "B.frame": "65"}
    b1, b2 = floor.joints[1].welds
    # (500,100,0) turned 90° about z is (-100,500,0); moved by (5000,100,30): (4900,600,30)
    assert b1.segments[0].start == pytest.approx((4900.0, 600.0, 30.0))
    assert b1.segments[0].end == pytest.approx((4100.0, 600.0, 30.0))
    assert b1.torch == pytest.approx((0.0, 1.0, -1.0), abs=1e-12)  # directions turn, never move
    assert b2.segments[0].mid == pytest.approx((4400.0, 1200.0, 30.0))
    assert b2.length_mm == pytest.approx(floor.joints[0].welds[1].length_mm)
    assert floor.geometry.meshes[1].vertices[2] == pytest.approx((4000.0, 2100.0, 30.0))  # (2000,1000,0)
    assert floor.geometry.meshes[1].faces == floor.geometry.meshes[0].faces
    a, b = floor.members
    assert (a.name, a.pose_source, a.welds, a.source) == ("A", "arranged", 2, "FR65.wld")
    assert b.placement == poses["B"] and b.weld_length_mm == pytest.approx(800.0 + b2.length_mm)
    assert sorted(map(tuple, np.round(b.footprint_mm, 6))) == [(4000, 100), (4000, 2100), (5000, 100), (5000, 2100)]
    assert floor.left_off == []
    assert cad.blocks[1].block.welds()[0].id == "W-1"  # the blocks read are not changed
    again = Block.model_validate_json(floor.model_dump_json())
    assert again == floor


def test_a_pose_of_an_unknown_block_and_a_joint_space_weld_are_refused():
    cad = BlockSet(blocks=[FloorBlock(name="A", block=plate_block("A"))])
    with pytest.raises(KeyError, match="no block named 'Z'"):
        floor_block(cad, {"Z": Placement()})
    spot = plate_block("S")
    spot.joints[0].welds[0].joints_deg = [0.0] * 6
    with pytest.raises(UserInputError, match="block 'S': weld 'W-1' is a robot configuration"):
        floor_block(BlockSet(blocks=[FloorBlock(name="S", block=spot)]), {"S": Placement()})


def test_overlap_depth_touching_is_not_overlap():
    sq = np.array([[0, 0], [1000, 0], [1000, 1000], [0, 1000]], float)
    assert overlap_depth_mm(sq, sq + [1000, 0]) == pytest.approx(0.0)  # sharing an edge
    assert overlap_depth_mm(sq, sq + [1200, 0]) == pytest.approx(-200.0)
    assert overlap_depth_mm(sq, sq + [900, 300]) == pytest.approx(100.0)
    diamond = np.array([[0, -1], [1, 0], [0, 1], [-1, 0]], float) * 500 + [1400, 500]  # its left tip at x=900
    assert overlap_depth_mm(sq, diamond) == pytest.approx(100.0)  # along x; along its own edges' normals 424 mm
    assert overlap_depth_mm(sq, diamond + [150, 0]) < 0


def test_layout_problems_name_both_blocks_the_floor_and_the_keep_out():
    a = block_member("A", plate_block("A"), Placement())
    b = block_member("B", plate_block("B"), Placement(x_mm=1500.0, y_mm=500.0))
    c = block_member("C", plate_block("C"), Placement(x_mm=2000.0))  # touches A along x = 2000
    floor = Floor(x_mm=(0, 4200), y_mm=(0, 2000),
                  keep_out=[KeepOut(label="walkway", x_mm=(4000, 4200), y_mm=(0, 2000))])
    assert floor_layout_problems([a, c], floor) == []  # C touches A and the walkway
    assert floor_layout_problems([a, b, c], floor) == [
        "blocks 'A' and 'B' overlap (by 500.0 mm)", "blocks 'B' and 'C' overlap (by 500.0 mm)"]
    d = block_member("D", plate_block("D"), Placement(x_mm=4300.0, rz_deg=90.0))  # x 3300..4300, y 0..2000
    assert floor_layout_problems([d], floor) == [
        "block 'D' reaches 100.0 mm beyond the floor (x 0..4200 mm, y 0..2000 mm)",
        "block 'D' lies on keep-out area 'walkway' (by 200.0 mm)"]
    assert floor_layout_problems([a, b], None) == ["blocks 'A' and 'B' overlap (by 500.0 mm)"]
    with pytest.raises(FloorLayoutError, match=r"^blocks 'A' and 'B' overlap \(by 500.0 mm\) \(and 1 more\)$"):
        check_floor_layout([a, b, c], floor)
    with pytest.raises(ValueError, match="keep-out 'x' x_mm"):
        KeepOut(label="x", x_mm=(5, 1), y_mm=(0, 1))


def test_placed_floor_with_nominal_poses_leaves_off_the_blocks_it_is_not_given():
    cad = BlockSet(blocks=[FloorBlock(name="A", block=plate_block("A"), placement=Placement()),
                           FloorBlock(name="B", block=plate_block("B"))])
    floor = placed_floor(cad, {"A": Placement()}, ctx(Floor(x_mm=(0, 3000), y_mm=(0, 2000))))
    assert floor.name == "day1" and [m.name for m in floor.members] == ["A"]
    assert floor.members[0].pose_source == "job" and floor.members[0].calibration_ok is None
    assert [(m.name, m.reason) for m in floor.left_off] == [("B", "not placed")]
    assert [w.id for w in floor.welds()] == ["A.W-1", "A.W-2"]
    with pytest.raises(FloorLayoutError, match="block 'A' reaches 1000.0 mm beyond the floor"):
        placed_floor(cad, {"A": Placement(x_mm=2000.0)}, ctx(Floor(x_mm=(0, 3000), y_mm=(0, 2000))))
