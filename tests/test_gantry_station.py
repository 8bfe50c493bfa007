"""The gantry station of a whole seam, the bridge margin inside a zone, and the gantry modes
of the solver (hold a station, track at a fixed heading)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from olp_core.domain import Cell, Gantry, RobotMount, Zone
from olp_core.geometry.rotations import pose_from_xyzwpr
from olp_core.kinematics.solver import RobotSolver
from olp_core.plugins import load_plugins

H = math.sqrt(0.5)


@pytest.fixture(scope="module")
def model():
    return load_plugins().registry.get("robot_model", "dsme_gantry_robot").impl()


def _cell(zone=(0.0, 9500.0)):
    return Cell(gantry=Gantry(span_x_mm=(0.0, 9500.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0)),
                robots=[RobotMount(name="G1", model="dsme_gantry_robot", gantry=True,
                                   zone=Zone(x_min_mm=zone[0], x_max_mm=zone[1]))])


def test_seam_station_is_the_rule_at_the_middle_with_the_mean_heading(model):
    cell = _cell()
    s = RobotSolver(model, cell.robots[0], cell, gantry_params={"standoff_mm": 500.0, "height_mm": 1900.0})
    pts = np.array([[1000.0, 744.0, 0.0], [1800.0, 744.0, 0.0], [1400.0, 744.0, 100.0]])
    torches = np.array([[0.0, H, -H], [0.1, H, -H], [-0.1, H, -H]])  # mean points +y
    st = s.gantry.seam_station(pts, torches, previous_deg=0.0)
    # middle of the bounding box (1400, 744, 50); heading +y = 90°; 500 mm behind, 1900 above
    np.testing.assert_allclose(st, (1400.0, 744.0 - 500.0, 50.0 + 1900.0, 90.0), atol=1e-9)


def test_zone_margin_keeps_the_bridge_inside_the_zone(model):
    cell = _cell((3400.0, 5800.0))
    s = RobotSolver(model, cell.robots[0], cell, gantry_params={"zone_margin_mm": 450.0})
    assert s.gantry.x_mm == (3850.0, 5350.0)
    assert s.lower[0] == 3850.0 and s.upper[0] == 5350.0


def test_hold_and_track_modes_of_the_gantry(model):
    cell = _cell()
    s = RobotSolver(model, cell.robots[0], cell)
    poses = pose_from_xyzwpr(np.array([[2000.0 + 100 * k, 0.0, 0.0, -135.0, 0.0, 0.0] for k in range(3)]))
    station = np.array([1900.0, -1000.0, 1500.0, 90.0])
    held = s.gantry_values(poses, 0.0, station=station)
    np.testing.assert_array_equal(held, np.tile(station, (3, 1)))
    tracked = s.gantry_values(poses, 0.0, heading_deg=90.0)
    np.testing.assert_allclose(tracked[:, 0], [2000.0, 2100.0, 2200.0])  # follows the TCP along x
    np.testing.assert_allclose(tracked[:, 1:], np.tile([-1000.0, 1500.0, 90.0], (3, 1)))
    # the arm alone reaches all three points from the held station: one configuration each
    q, errs = s.solve_chain(poses, s.home(), station=station)
    assert errs == [None] * 3
    np.testing.assert_allclose(q[:, :4], np.tile(station, (3, 1)))
    np.testing.assert_allclose([s.tcp_world(x)[:3, 3] for x in q], poses[:, :3, 3], atol=1e-6)
