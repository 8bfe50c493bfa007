"""Joint conventions (FANUC ↔ URDF) and the URDF builder (rotations and poses: tests/test_rotations.py)."""

from __future__ import annotations

import numpy as np
import pytest

from olp_core.errors import RobotModelError
from olp_core.kinematics.conventions import controller_from_urdf_deg, urdf_from_controller_deg
from olp_core.kinematics.urdf import Box, Cylinder, JointSpec, LinkSpec, RobotSpec, cylinder_between, urdf_from_spec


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
