"""Seed 1 eqs. 1-10 and the rotations they use, on hand-computed numbers."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from olp_core.geometry.rotations import (
    matrix_from_rpy_deg,
    matrix_from_rxyz,
    matrix_from_torch,
    rpy_deg_from_matrix,
    travel_parallel_to_torch,
)
from olp_core.geometry.torch_pose import (
    sign_of_cross,
    torch_case_from_lengths,
    torch_pose_from_points,
    world_torch_vectors,
)

H = math.sqrt(0.5)  # 0.70710678...


# --------------------------------------------------------------------------- R_XYZ

def test_rxyz_matches_printed_entries_for_30_45_60_degrees():
    # gamma = 30, beta = 45, alpha = 60 degrees; entries from the printed matrix by hand
    R = matrix_from_rxyz(math.radians(30), math.radians(45), math.radians(60))
    expected = np.array([
        [0.3535533906, -0.5732233047, 0.7391989197],
        [0.6123724357, 0.7391989197, 0.2803300859],
        [-0.7071067812, 0.3535533906, 0.6123724357],
    ])
    np.testing.assert_allclose(R, expected, atol=1e-9)


def test_rxyz_is_fixed_axis_xyz_rz_ry_rx():
    g, b, a = 0.3, -0.7, 2.1
    ref = Rotation.from_euler("xyz", [g, b, a]).as_matrix()  # lowercase = extrinsic (fixed axes)
    np.testing.assert_allclose(matrix_from_rxyz(g, b, a), ref, atol=1e-12)
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rx = np.array([[1, 0, 0], [0, math.cos(g), -math.sin(g)], [0, math.sin(g), math.cos(g)]])
    np.testing.assert_allclose(matrix_from_rxyz(g, b, a), rz @ ry @ rx, atol=1e-12)


def test_eq8_rotation_r_xyz_pi4_0_pi():
    R = matrix_from_rxyz(math.pi / 4, 0.0, math.pi)
    np.testing.assert_allclose(R, [[-1, 0, 0], [0, -H, H], [0, H, H]], atol=1e-12)


@pytest.mark.parametrize("rpy", [(10.0, 20.0, 30.0), (-170.0, -45.0, 135.0), (180.0, 0.0, 90.0), (0.0, 89.0, -179.0)])
def test_rpy_round_trip(rpy):
    back = rpy_deg_from_matrix(matrix_from_rpy_deg(*rpy))
    np.testing.assert_allclose(back, rpy, atol=1e-9)


def test_rpy_gimbal_lock_puts_rotation_in_yaw():
    # pitch +90: only yaw - roll is defined -> (0, 90, yaw - roll) (the one rule, tests/test_rotations.py)
    back = rpy_deg_from_matrix(matrix_from_rpy_deg(10.0, 90.0, 30.0))
    assert back == pytest.approx((0.0, 90.0, 20.0), abs=1e-9)
    assert back[0] == 0.0 and back[1] == 90.0
    np.testing.assert_allclose(matrix_from_rpy_deg(*back), matrix_from_rpy_deg(10.0, 90.0, 30.0), atol=1e-12)
    # pitch -90: only yaw + roll is defined -> (0, -90, yaw + roll)
    back = rpy_deg_from_matrix(matrix_from_rpy_deg(10.0, -90.0, 30.0))
    assert back == pytest.approx((0.0, -90.0, 40.0), abs=1e-9)
    np.testing.assert_allclose(matrix_from_rpy_deg(*back), matrix_from_rpy_deg(10.0, -90.0, 30.0), atol=1e-12)


def test_rpy_of_a_downward_torch_travelling_along_x_is_180_0_0():
    R = matrix_from_torch((0, 0, -1), (1, 0, 0))
    np.testing.assert_allclose(R, [[1, 0, 0], [0, -1, 0], [0, 0, -1]], atol=1e-12)
    assert rpy_deg_from_matrix(R) == pytest.approx((180.0, 0.0, 0.0), abs=1e-12)
    assert rpy_deg_from_matrix(R)[0] == 180.0  # not -180


def test_matrix_from_torch_orthogonalises_travel_and_falls_back():
    R = matrix_from_torch((0, 0, -2), (1, 0, 1))  # travel not orthogonal to the torch
    np.testing.assert_allclose(R[:, 0], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(R[:, 2], [0, 0, -1], atol=1e-12)
    # travel parallel to the torch: x from +X
    assert travel_parallel_to_torch((0, 0, -1), (0, 0, 5))
    np.testing.assert_allclose(matrix_from_torch((0, 0, -1), (0, 0, 5))[:, 0], [1, 0, 0], atol=1e-12)
    # torch along X and travel parallel: x from +Y, y = z x x = +Z
    R = matrix_from_torch((1, 0, 0), (2, 0, 0))
    np.testing.assert_allclose(R, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-12)
    with pytest.raises(ValueError):
        matrix_from_torch((0, 0, 0), (1, 0, 0))


# --------------------------------------------------------------------------- eqs. 1-9

def test_case1_eqs_1_to_8_by_hand():
    # a 15 mm plate end followed by a 300 mm edge
    p = torch_pose_from_points((0, 0, 0), (0, 15, 0), (300, 15, 0))
    np.testing.assert_allclose(p.p_c, [150, 15, 0])  # eq. 1
    np.testing.assert_allclose(p.p_o, [150, 7.5, 0])  # eq. 2
    assert (p.l12, p.l23) == (15.0, 300.0)  # eq. 3
    np.testing.assert_allclose(p.u_o, [0, 1, 0])  # eq. 4: (0, 7.5, 0) / 7.5
    np.testing.assert_allclose(p.u_1, [1, 0, 0])  # eq. 5: (150, 0, 0) / 150
    np.testing.assert_allclose(p.u_2, [-1, 0, 0])  # eq. 6
    np.testing.assert_allclose(p.u_T1B, [1, 1, 0])  # eq. 7
    np.testing.assert_allclose(p.u_T2B, [-1, 1, 0])
    assert p.case == 1
    np.testing.assert_allclose(p.u_T1, [-1, -H, H], atol=1e-12)  # eq. 8
    np.testing.assert_allclose(p.u_T2, [1, -H, H], atol=1e-12)
    assert np.linalg.norm(p.u_T1) == pytest.approx(math.sqrt(2))  # not normalised, as printed
    np.testing.assert_allclose(p.direction_1, [-H, -0.5, 0.5], atol=1e-12)
    assert (p.sign_1, p.sign_2) == (1, -1)


def test_case1_other_order_long_then_thin():
    p = torch_pose_from_points((0, 0, 0), (300, 0, 0), (300, 15, 0))
    assert (p.l12, p.l23, p.case) == (300.0, 15.0, 1)
    np.testing.assert_allclose(p.u_o, [1, 0, 0])
    np.testing.assert_allclose(p.u_1, [0, 1, 0])
    # u_T1B = (1, 1, 0) -> Rz(pi) Rx(pi/4) -> (-1, -H, H)
    np.testing.assert_allclose(p.u_T1, [-1, -H, H], atol=1e-12)
    # u_T2B = (1, -1, 0) -> Rx(pi/4): (1, -H, -H) -> Rz(pi): (-1, H, -H)
    np.testing.assert_allclose(p.u_T2, [-1, H, -H], atol=1e-12)


def test_case2_eq9_with_sign_of_cross_z():
    # concave corner of two long edges: 300 mm then 400 mm
    p = torch_pose_from_points((0, 0, 0), (0, 300, 0), (400, 300, 0))
    np.testing.assert_allclose(p.p_c, [200, 300, 0])
    np.testing.assert_allclose(p.p_o, [200, 150, 0])
    assert p.case == 2
    # u_1 x u_o = (1,0,0) x (0,1,0) = +z -> +pi/2 ; u_2 x u_o = (-1,0,0) x (0,1,0) = -z -> -pi/2
    assert (p.sign_1, p.sign_2) == (1, -1)
    # Rz(+90) Rx(45) (1,1,0) = Rz(+90) (1, H, H) = (-H, 1, H)
    np.testing.assert_allclose(p.u_T1, [-H, 1, H], atol=1e-12)
    # Rz(-90) Rx(45) (-1,1,0) = Rz(-90) (-1, H, H) = (H, 1, H)
    np.testing.assert_allclose(p.u_T2, [H, 1, H], atol=1e-12)


def test_case3_has_no_pose_and_case4_keeps_u_tb():
    p3 = torch_pose_from_points((0, 0, 0), (10, 0, 0), (10, 12, 0))
    assert p3.case == 3 and p3.u_T1 is None and p3.u_T2 is None and not p3.weldable
    assert p3.direction_1 is None
    p4 = torch_pose_from_points((0, 0, 0), (100, 0, 0), (100, 50, 0))
    assert p4.case == 4
    np.testing.assert_allclose(p4.u_T1, [1, 1, 0])  # u_o + u_1 = (1,0,0) + (0,1,0)
    np.testing.assert_allclose(p4.u_T2, [1, -1, 0])  # u_o + u_2 = (1,0,0) + (0,-1,0)


def test_eqs_4_to_6_on_a_non_axis_triple():
    p = torch_pose_from_points((0, 0, 0), (3, 4, 0), (3, 4, 12))
    np.testing.assert_allclose(p.p_c, [3, 4, 6])
    np.testing.assert_allclose(p.p_o, [1.5, 2, 6])
    assert (p.l12, p.l23) == (5.0, 12.0)
    np.testing.assert_allclose(p.u_o, [0.6, 0.8, 0])  # (1.5, 2, 0) / 2.5
    np.testing.assert_allclose(p.u_1, [0, 0, 1])
    np.testing.assert_allclose(p.u_2, [0, 0, -1])
    # u_1 x u_o = (-0.8, 0.6, 0): no z component -> sign of the dominant component (-0.8)
    assert p.sign_1 == -1 and p.sign_2 == 1
    assert p.case == 3


def test_sign_of_cross_rules():
    assert sign_of_cross((1, 0, 0), (0, 1, 0)) == 1
    assert sign_of_cross((0, 1, 0), (1, 0, 0)) == -1
    assert sign_of_cross((1, 0, 0), (1, 0, 0)) == 0  # collinear: sign(0) = 0
    assert sign_of_cross((0, 0, 1), (1, 0, 0)) == 1  # (0, 1, 0): dominant +y
    # (1,1,0) x (0,0,1) = (1,-1,0): |x| = |y| tie -> lowest axis (x, +1)
    assert sign_of_cross((1, 1, 0), (0, 0, 1)) == 1


# Every region of the total rule (t = 20, L = 200); rows of the table in docs/classification.md
@pytest.mark.parametrize(
    "l12, l23, case",
    [
        (19.9, 19.9, 3), (20.0, 20.0, 3), (20.0, 19.0, 3), (5.0, 20.0, 3),  # both <= t
        (15.0, 100.0, 4), (100.0, 15.0, 4), (20.0, 100.0, 4), (100.0, 20.0, 4),  # thin + medium (gap)
        (20.0001, 199.999, 4), (50.0, 50.0, 4),  # medium + medium (paper case 4)
        (250.0, 199.9, 4), (199.9, 250.0, 4), (20.0001, 200.0, 4),  # medium + long (gap)
        (20.0, 200.0, 1), (15.0, 300.0, 1), (300.0, 15.0, 1), (200.0, 20.0, 1),  # thin + long
        (200.0, 200.0, 2), (250.0, 400.0, 2),  # long + long
    ],
)
def test_every_region_of_the_case_rule(l12, l23, case):
    assert torch_case_from_lengths(l12, l23) == case
    # the same through the points: p1 -> p2 along +y, p2 -> p3 along +x
    p = torch_pose_from_points((0, -l12, 0), (0, 0, 0), (l23, 0, 0))
    assert p.l12 == pytest.approx(l12) and p.l23 == pytest.approx(l23)
    assert p.case == case


def test_case_thresholds_are_parameters():
    assert torch_case_from_lengths(15.0, 150.0, thin_mm=16.0, long_mm=150.0) == 1
    assert torch_case_from_lengths(15.0, 150.0) == 4
    with pytest.raises(ValueError):
        torch_case_from_lengths(1.0, 1.0, thin_mm=200.0, long_mm=20.0)


def test_coincident_points_are_rejected():
    with pytest.raises(ValueError, match="distinct"):
        torch_pose_from_points((0, 0, 0), (0, 0, 0), (100, 0, 0))


def test_eq10_rotates_tool_vectors_into_world():
    p = torch_pose_from_points((0, 0, 0), (0, 15, 0), (300, 15, 0))
    # ^W T_O: 90 deg about Z, translated (translation must not act on directions)
    T = np.array([[0, -1, 0, 1000], [1, 0, 0, 500], [0, 0, 1, 20], [0, 0, 0, 1]], dtype=float)
    r1, r2 = world_torch_vectors(p, T)
    np.testing.assert_allclose(r1, [H, -1, H], atol=1e-12)  # Rz(90) (-1, -H, H)
    np.testing.assert_allclose(r2, [H, 1, H], atol=1e-12)  # Rz(90) (1, -H, H)
    r1, r2 = world_torch_vectors(torch_pose_from_points((0, 0, 0), (10, 0, 0), (10, 12, 0)), T)
    assert r1 is None and r2 is None
