"""The tool alone along a weld (olp_core.collision.tool_clearance, olp_core.plan.tool_filter).

A FANUC M-6iB's torch (its gas nozzle: a flat-faced Ø18 mm cylinder whose face is 15 mm
behind the TCP) is put at a 90° fillet between a floor (top face z = 0) and a web (face
x = 800): no arm is placed, only the TCP pose matters. With the torch axis a at work
angle 45° and travel angle θ, c = n·a = cos θ·sin 45° for each plate's normal n, and the
nearest point of the nozzle's rim lies 15·c − 9·√(1 − c²) mm from each plate.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from olp_core.domain import Block, BlockGeometry, Cell, GeometryClass, Mesh, RobotMount, Seam, TeachingPoint
from olp_core.geometry.rotations import matrix_from_rpy_deg, rpy_deg_from_matrix
from olp_core.plan.torch_variants import TorchVariant, seam_with_variant

pytest.importorskip("fcl")


def _box(name: str, lo, hi) -> Mesh:
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1),
         (x0, y1, z1)]
    f = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7),
         (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    return Mesh(name=name, vertices=v, faces=f)


@pytest.fixture(scope="module")
def world():
    from olp_core.collision import CollisionWorld
    from olp_core.plugins import load_plugins

    plugins = load_plugins()
    cell = Cell(robots=[RobotMount(name="R1", model="fanuc_m6ib", base=(0.0, 0.0, 450.0, 0.0))])
    block = Block(name="b", geometry=BlockGeometry(meshes=[_box("FLOOR", (780.0, -600.0, -20.0), (1500.0, 600.0, 0.0)),
                                                           _box("WEB", (780.0, -600.0, 0.0), (800.0, 600.0, 400.0))]))
    return CollisionWorld.for_cell(block, cell, lambda name: plugins.registry.get("robot_model", name).impl())


def _pose(travel_deg: float, y: float = 0.0) -> np.ndarray:
    """TCP at the root (800, y, 0), the torch axis into the joint at 45° work angle, leaning
    ``travel_deg`` along +Y; tool x along +Y."""
    t = math.radians(travel_deg)
    z = np.array([-math.cos(t) * math.sqrt(0.5), math.sin(t), -math.cos(t) * math.sqrt(0.5)])
    x = np.array([0.0, 1.0, 0.0]) - z * z[1]
    x /= np.linalg.norm(x)
    m = np.eye(4)
    m[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    m[:3, 3] = (800.0, y, 0.0)
    return m


def _rim_mm(travel_deg: float) -> float:
    c = math.cos(math.radians(travel_deg)) * math.sqrt(0.5)
    return 15.0 * c - 9.0 * math.sqrt(1.0 - c * c)


@pytest.mark.parametrize("travel", [0.0, 10.0, 20.0, 30.0])
def test_tool_slack_is_the_nozzle_rims_distance_less_its_clearance(world, travel):
    from olp_core.collision.tool_clearance import tool_slack_mm, worst_tool_body

    expected = _rim_mm(travel) - 3.0  # the gas nozzle's clearance: 3 mm; 4.24 mm at 0°, 2.07 mm at 30°
    got = tool_slack_mm(world, "R1", [_pose(travel)])
    assert got[0] == pytest.approx(expected, abs=0.05)
    label, slack, plate = worst_tool_body(world, "R1", _pose(travel))
    assert label == "R1/torch" and slack == pytest.approx(expected, abs=0.05) and plate in ("plate FLOOR", "plate WEB")


def _seam(travels: tuple[float, float]) -> Seam:
    a, b = _pose(travels[0], -200.0), _pose(travels[1], 200.0)
    tp = lambda role, m: TeachingPoint(role=role, position=tuple(m[:3, 3]),  # noqa: E731
                                       rpy_deg=tuple(rpy_deg_from_matrix(m[:3, :3])))
    za, zb = a[:3, 2], b[:3, 2]
    app, ret = a.copy(), b.copy()
    app[:3, 3] -= 100.0 * za
    ret[:3, 3] -= 100.0 * zb
    return Seam(id="W-1", joint="J-1", position="H", geometry_class=GeometryClass.HORIZONTAL_LINE, length_mm=400.0,
                thickness_mm=10.0, torch=tuple(za), points=[tp("start", a), tp("end", b)],
                approach=tp("approach", app), retreat=tp("retreat", ret))


def test_a_weld_whose_nozzle_comes_too_near_is_refused_and_says_where(world):
    from olp_core.plan.tool_filter import tool_problem

    # the rim is 3 mm from the plates at θ ≈ 22.5°: fine up to 15°, too near at 30°
    assert tool_problem(world, "R1", _seam((0.0, 15.0))) == (None, False)
    why, any_roll = tool_problem(world, "R1", _seam((0.0, 30.0)))
    assert why is not None and why.startswith("tool: R1/torch ")
    assert "mm inside its clearance from plate " in why and " at the weld" in why
    assert any_roll  # the nozzle is coaxial with the torch: no roll mends it
    assert tool_problem(world, "R1", _seam((30.0, 0.0)))[0].endswith("at the weld point 1 (no arm pose can help)")


def test_easing_the_travel_angle_brings_both_ends_toward_zero():
    # a wall at each end: drag 25° at the start, push 25° at the end (the classifier's wall rule)
    s = _seam((-25.0, 25.0))
    eased = seam_with_variant(s, TorchVariant(ease_deg=10.0), False)
    leans = [float(np.degrees(np.arcsin(matrix_from_rpy_deg(*tp.rpy_deg)[1, 2]))) for tp in eased.points]
    assert leans == [pytest.approx(-15.0, abs=1e-3), pytest.approx(15.0, abs=1e-3)]
    # the work angle is kept: the axis stays 45° between the plates, seen along the travel
    for tp in eased.points:
        z = matrix_from_rpy_deg(*tp.rpy_deg)[:, 2]
        assert z[0] == pytest.approx(z[2], abs=1e-4)  # rpy kept to 0.001°
    # easing never overshoots zero
    flat = seam_with_variant(s, TorchVariant(ease_deg=40.0), False)
    assert [matrix_from_rpy_deg(*tp.rpy_deg)[1, 2] for tp in flat.points] == [pytest.approx(0.0, abs=1e-4)] * 2


def test_tilts_follow_the_seam_not_the_tool_frame():
    # the same seam with the tool x axis turned 90° about the torch (down, normal to the
    # torch: the classifier's work_plane roll): a travel variant still leans along the seam
    s = _seam((0.0, 0.0))
    turned = s.model_copy(update={"points": [
        tp.model_copy(update={"rpy_deg": tuple(rpy_deg_from_matrix(matrix_from_rpy_deg(*tp.rpy_deg)
                                                                   @ np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])))})
        for tp in s.points]})
    for seam in (s, turned):
        pushed = seam_with_variant(seam, TorchVariant(travel_deg=10.0), False)
        z = matrix_from_rpy_deg(*pushed.points[0].rpy_deg)[:, 2]
        assert z[1] == pytest.approx(math.sin(math.radians(10.0)), abs=1e-4)
        worked = seam_with_variant(seam, TorchVariant(work_deg=10.0), False)
        z = matrix_from_rpy_deg(*worked.points[0].rpy_deg)[:, 2]
        assert z[1] == pytest.approx(0.0, abs=1e-4)  # square to the travel still
        assert math.degrees(math.atan2(-z[2], -z[0])) == pytest.approx(45.0 + 10.0, abs=1e-3) or \
            math.degrees(math.atan2(-z[2], -z[0])) == pytest.approx(45.0 - 10.0, abs=1e-3)
