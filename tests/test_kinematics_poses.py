"""W, P, R conversions (fixed-axis X-Y-Z), poses, conventions, the URDF builder."""

from __future__ import annotations

import numpy as np
import pytest

from olp_core.errors import RobotModelError
from olp_core.kinematics.conventions import controller_from_urdf_deg, urdf_from_controller_deg
from olp_core.kinematics.poses import (inverse_pose, matrix_from_wpr_deg, pose_from_xyzwpr, rotation_angle_deg,
                                       wpr_deg_from_matrix, xyzwpr_from_pose)
from olp_core.kinematics.urdf import Box, Cylinder, JointSpec, LinkSpec, RobotSpec, cylinder_between, urdf_from_spec


def test_single_axis_rotations():
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    assert matrix_from_wpr_deg(30, 0, 0) == pytest.approx(np.array([[1, 0, 0], [0, c, -s], [0, s, c]]))
    assert matrix_from_wpr_deg(0, 30, 0) == pytest.approx(np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]))
    assert matrix_from_wpr_deg(0, 0, 30) == pytest.approx(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]))


def test_order_is_rz_ry_rx():
    m = matrix_from_wpr_deg(10, 20, 30)
    expect = matrix_from_wpr_deg(0, 0, 30) @ matrix_from_wpr_deg(0, 20, 0) @ matrix_from_wpr_deg(10, 0, 0)
    assert m == pytest.approx(expect, abs=1e-15)


def test_round_trip_and_gimbal_lock():
    rng = np.random.default_rng(5)
    wpr = np.column_stack([rng.uniform(-179, 179, 500), rng.uniform(-89, 89, 500), rng.uniform(-179, 179, 500)])
    assert wpr_deg_from_matrix(matrix_from_wpr_deg(*wpr.T)) == pytest.approx(wpr, abs=1e-9)
    # P = -90: W is set to 0 and R carries the rotation about z; the matrix is kept
    m = matrix_from_wpr_deg(25.0, -90.0, 40.0)
    got = wpr_deg_from_matrix(m)
    assert got[0] == 0.0 and got[1] == pytest.approx(-90.0)
    assert matrix_from_wpr_deg(*got) == pytest.approx(m, abs=1e-9)
    assert wpr_deg_from_matrix(matrix_from_wpr_deg(180.0, 0.0, 0.0))[0] == 180.0  # never -180


def test_pose_helpers():
    t = pose_from_xyzwpr([100.0, -50.0, 20.0, 180.0, 0.0, 90.0])
    assert t[:3, 3] == pytest.approx([100, -50, 20])
    assert xyzwpr_from_pose(t) == pytest.approx([100, -50, 20, 180, 0, 90])
    assert inverse_pose(t) @ t == pytest.approx(np.eye(4), abs=1e-12)
    assert rotation_angle_deg(np.eye(3), matrix_from_wpr_deg(0, 0, 37.0)) == pytest.approx(37.0)


def test_fanuc_convention_both_ways_with_an_arm_offset():
    q = np.array([[0.0, 0.0, 2000.0, 45.0, 5.0, 30.0, 20.0, 1.0, 2.0, 3.0]])
    u = urdf_from_controller_deg(q, "fanuc", arm_offset=4)
    assert u[0, 6] == pytest.approx(50.0) and u[0, :6] == pytest.approx(q[0, :6])
    assert controller_from_urdf_deg(u, "fanuc", arm_offset=4) == pytest.approx(q)
    assert urdf_from_controller_deg(q, "urdf") == pytest.approx(q)
    with pytest.raises(RobotModelError, match="unknown joint convention"):
        urdf_from_controller_deg(q, "abb")


def test_urdf_builder_inertia_and_exact_numbers():
    spec = RobotSpec("t", [LinkSpec("a", 2.0, (Box((0.1, 0.2, 0.3)),)), LinkSpec("b", 3.0, (Cylinder(0.1, 0.4),))],
                     [JointSpec("j", "revolute", "a", "b", (0.0, 0.0, 0.5), (np.pi, 0.0, 0.0), (0, 0, 1), -1.0, 1.0)])
    text = urdf_from_spec(spec)
    assert text == urdf_from_spec(spec)
    # box 0.1 x 0.2 x 0.3 of 2 kg: Ixx = m (b² + c²) / 12
    assert 'ixx="0.021666666666666667"' in text
    # cylinder r 0.1, h 0.4 of 3 kg: Izz = m r² / 2, Ixx = m (3 r² + h²) / 12
    assert 'izz="0.015000000000000003"' in text and 'ixx="0.04750000000000001"' in text
    assert 'rpy="3.141592653589793 0 0"' in text
    c = cylinder_between((0, 0, 0), (0.3, 0.0, 0.4), 0.05)
    assert c.length == pytest.approx(0.5) and c.xyz == pytest.approx((0.15, 0.0, 0.2))
    assert c.rpy[1] == pytest.approx(np.arctan2(0.3, 0.4))
