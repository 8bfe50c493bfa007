"""Seams crossing a border between two robots' zones are split there (olp_core.classify.zone_split)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from olp_core.classify.zone_split import split_at_zone_borders, zone_borders_mm
from olp_core.domain import Cell, Gantry, GeometryClass, RobotMount, Seam, TeachingPoint, Zone
from olp_core.geometry.rotations import matrix_from_rpy_deg
from olp_core.sequencing.zones import robot_for_seam

CELL = Cell(gantry=Gantry(span_x_mm=(0.0, 9500.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0)),
            robots=[RobotMount(name="R1", model="m", gantry=True, zone=Zone(x_min_mm=0.0, x_max_mm=3400.0)),
                    RobotMount(name="R2", model="m", gantry=True, zone=Zone(x_min_mm=3400.0, x_max_mm=5800.0)),
                    RobotMount(name="R3", model="m", gantry=True, zone=Zone(x_min_mm=5800.0, x_max_mm=9500.0))])


def _seam(sid: str, a, b, rpy_a=(180.0, 45.0, 0.0), rpy_b=(180.0, 45.0, 0.0)) -> Seam:
    za, zb = matrix_from_rpy_deg(*rpy_a)[:, 2], matrix_from_rpy_deg(*rpy_b)[:, 2]
    return Seam(id=sid, joint="J-1", position="H", geometry_class=GeometryClass.HORIZONTAL_LINE,
                length_mm=math.dist(a, b), thickness_mm=10.0, torch=tuple(za),
                points=[TeachingPoint(role="start", position=a, rpy_deg=rpy_a),
                        TeachingPoint(role="end", position=b, rpy_deg=rpy_b)],
                approach=TeachingPoint(role="approach", position=tuple(np.subtract(a, 100 * za)), rpy_deg=rpy_a),
                retreat=TeachingPoint(role="retreat", position=tuple(np.subtract(b, 100 * zb)), rpy_deg=rpy_b),
                segment_kinds=["line"])


def test_the_borders_are_where_neighbouring_zones_meet():
    assert zone_borders_mm(CELL) == [3400.0, 5800.0]


def test_a_longitudinal_across_two_borders_becomes_three_passes_one_per_zone():
    s = _seam("W-7", (3000.0, 100.0, 0.0), (6000.0, 100.0, 0.0), rpy_b=(180.0, 45.0, 30.0))
    parts = split_at_zone_borders([s], CELL)
    assert [p.id for p in parts] == ["W-7/1", "W-7/2", "W-7/3"]
    assert [(p.points[0].position[0], p.points[-1].position[0]) for p in parts] == [
        (3000.0, 3400.0), (3400.0, 5800.0), (5800.0, 6000.0)]
    assert sum(p.length_mm for p in parts) == pytest.approx(3000.0, abs=1e-2)
    assert [p.length_mm for p in parts] == [pytest.approx(400.0), pytest.approx(2400.0), pytest.approx(200.0)]
    assert [robot_for_seam(p, CELL) for p in parts] == ["R1", "R2", "R3"]
    # the split point's attitude lies between its neighbours' (yaw 0 → 30° over 3000 mm: 4° at x = 3400)
    assert parts[0].points[-1].rpy_deg[2] == pytest.approx(4.0, abs=1e-3)
    assert parts[1].points[0].rpy_deg == parts[0].points[-1].rpy_deg
    # the approach and retreat at a split keep the seam's 100 mm stand-off along the torch
    z = matrix_from_rpy_deg(*parts[1].points[0].rpy_deg)[:, 2]
    np.testing.assert_allclose(parts[1].approach.position, np.subtract(parts[1].points[0].position, 100 * z), atol=2e-3)
    assert parts[0].approach == s.approach and parts[-1].retreat == s.retreat
    assert [p.points[0].role for p in parts] == ["start"] * 3 and [p.points[-1].role for p in parts] == ["end"] * 3


def test_a_seam_grazing_a_border_or_curved_stays_whole():
    graze = _seam("W-8", (3390.0, 0.0, 0.0), (3450.0, 800.0, 0.0))  # 50 mm beyond the border along X
    curved = _seam("W-9", (3000.0, 0.0, 0.0), (3800.0, 0.0, 0.0)).model_copy(update={"segment_kinds": ["arc"]})
    inside = _seam("W-10", (100.0, 0.0, 0.0), (3000.0, 0.0, 0.0))
    assert split_at_zone_borders([graze, curved, inside], CELL) == [graze, curved, inside]
    one = Cell(robots=[RobotMount(name="R1", model="m")])
    long = _seam("W-11", (0.0, 0.0, 0.0), (9000.0, 0.0, 0.0))
    assert split_at_zone_borders([long], one) == [long]
