"""Realistic torch attitudes of the simple-geometry classifier (olp_core.classify.attitude):
travel and wall angles, scallop torches, constant-orientation holes, the gooseneck roll."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from olp_core.classify.simple_geometry import SimpleGeometryClassifier
from olp_core.context import StageContext
from olp_core.domain import Block, BlockGeometry, Cell, GeometryClass, Joint, Mesh, RobotMount, Segment, Weld
from olp_core.geometry.rotations import matrix_from_rpy_deg

H = math.sqrt(0.5)


def _classify(welds, meshes=(), **opts):
    joints = [Joint(id="J-1", part_a="A", part_b="B", thickness_a_mm=12.0, thickness_b_mm=12.0, welds=list(welds))]
    blk = Block(name="B", joints=joints, geometry=BlockGeometry(meshes=list(meshes)))
    ctx = StageContext(cell=Cell(robots=[RobotMount(name="R1", model="m")]), out_dir=Path("/nonexistent"))
    return SimpleGeometryClassifier(SimpleGeometryClassifier.Options(**opts)).classify(blk, ctx).seams


def _weld(wid, segs, torch, position="H"):
    return Weld(id=wid, joint="J-1", position=position, torch=torch,
                segments=[Segment(start=s[0], end=s[-1], mid=s[1] if len(s) == 3 else None) for s in segs])


def _box(name, extents, centre) -> Mesh:
    b = trimesh.creation.box(extents=extents)
    b.apply_translation(centre)
    return Mesh(name=name, vertices=[tuple(v) for v in b.vertices.tolist()], faces=[tuple(f) for f in b.faces.tolist()])


def tool(tp):
    m = matrix_from_rpy_deg(*tp.rpy_deg)
    return m[:, 0], m[:, 2]


def test_free_fillet_gets_a_10_degree_push_angle_and_the_gooseneck_in_the_work_plane():
    # fillet along +x on the -y side of a web, CAD torch 45° down into the corner
    s = _classify([_weld("W-1", [((0, 0, 0), (1000, 0, 0))], (0, H, -H))])[0]
    x, z = tool(s.points[0])
    a = math.radians(10.0)
    np.testing.assert_allclose(z, (math.sin(a), H * math.cos(a), -H * math.cos(a)), atol=1e-9)
    # tool x: straight down made normal to the torch -> the flange sits above the torch axis
    down = np.array([0, 0, -1.0]) - np.dot([0, 0, -1.0], z) * z
    np.testing.assert_allclose(x, down / np.linalg.norm(down), atol=1e-9)
    assert s.approach.position[2] > 0.0  # the approach is above the plate


def test_wall_beyond_an_end_tilts_the_torch_away_from_it():
    # the same fillet runs into a floor at x = 1000 (its face), a free start at x = 0
    floor = _box("FL", (14, 2000, 800), (1007, 0, 400))
    s = _classify([_weld("W-1", [((0, 0, 0), (1000, 0, 0))], (0, H, -H))], [floor])[0]
    _, z0 = tool(s.points[0])
    _, z1 = tool(s.points[-1])
    assert math.degrees(math.asin(z0[0])) == pytest.approx(10.0)   # push at the free start
    assert math.degrees(math.asin(z1[0])) == pytest.approx(25.0)   # 25° toward the wall: body away from it
    assert any("wall beyond the end" in n for n in s.notes)
    # reversed: the wall behind the start makes it a drag angle there
    s = _classify([_weld("W-1", [((1000, 0, 0), (0, 0, 0))], (0, H, -H))], [floor])[0]
    _, z0 = tool(s.points[0])
    assert math.degrees(math.asin(-z0[0])) == pytest.approx(-25.0)  # travel -x: torch tip points +x (back)


def test_scallop_arcs_get_downward_torches_into_each_face():
    # FR65's scallop: arc on the -x face (x = 0) from the plate up to the web (y = 35),
    # across the 12 mm thickness, arc back down on the +x face (x = 12); CAD torch (0, .707, -.707)
    c = 35.0 * (1 - H)
    segs = [((0, 0, 0), (0, c, 35 * H), (0, 35, 35)), ((0, 35, 35), (12, 35, 35)),
            ((12, 35, 35), (12, c, 35 * H), (12, 0, 0))]
    s = _classify([_weld("W-1", segs, (0, H, -H))])[0]
    assert s.geometry_class == GeometryClass.SCALLOP
    torches = [tool(p)[1] for p in s.points]
    first, second = (0.5, 0.5, -H), (-0.5, 0.5, -H)  # into the face, toward the web, 45° down
    for t, want in zip(torches, [first, first, first, second, second, second]):
        np.testing.assert_allclose(t, want, atol=1e-9)
    assert all(t[2] < -0.7 for t in torches)
    np.testing.assert_allclose(s.approach.position, np.array([0, 0, 0]) - 100.0 * np.array(first), atol=1e-9)
    np.testing.assert_allclose(s.retreat.position, np.array([12, 0, 0]) - 100.0 * np.array(second), atol=1e-9)
    # the orientation is constant along each arc (no wrist winding round a 35 mm arc)
    assert s.points[0].rpy_deg == s.points[1].rpy_deg == s.points[2].rpy_deg


def test_hole_with_a_constant_torch_keeps_a_constant_orientation():
    # a ring in the plane x = 0 (a floor face), torch along the normal +x
    c = np.array([0.0, 1000.0, 430.0])
    r = 260.0
    segs = [(tuple(c + (0, 0, -r)), tuple(c + (0, r, 0)), tuple(c + (0, 0, r))),
            (tuple(c + (0, 0, r)), tuple(c + (0, -r, 0)), tuple(c + (0, 0, -r)))]
    s = _classify([_weld("W-1", segs, (1, 0, 0), position="V")])[0]
    assert s.geometry_class == GeometryClass.HOLE
    assert len({p.rpy_deg for p in s.points}) == 1
    x, z = tool(s.points[0])
    np.testing.assert_allclose(z, (1, 0, 0), atol=1e-9)
    np.testing.assert_allclose(x, (0, 0, -1), atol=1e-9)  # the gooseneck bent up, the flange above


def test_as_the_cad_says_when_asked():
    s = _classify([_weld("W-1", [((0, 0, 0), (1000, 0, 0))], (0, H, -H))], torch_roll="travel",
                  travel_angle_deg=0.0, wall_angle_deg=0.0)[0]
    x, z = tool(s.points[0])
    np.testing.assert_allclose(z, (0, H, -H), atol=1e-9)
    np.testing.assert_allclose(x, (1, 0, 0), atol=1e-9)
