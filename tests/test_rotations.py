"""The one rotation convention (olp_core.geometry.rotations): hand-computed matrices, round trips,
the gimbal-lock rule, the ±180 and −0.0 reporting, and 4×4 poses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from olp_core.geometry.rotations import (
    GIMBAL_EPS,
    inverse_pose,
    matrix_from_rpy_deg,
    matrix_from_rxyz,
    pose_from_xyz_rz,
    pose_from_xyzwpr,
    rotation_angle_deg,
    rpy_deg_from_matrices,
    rpy_deg_from_matrix,
    xyzwpr_from_pose,
)

C30, S30 = math.sqrt(3.0) / 2.0, 0.5


def both(m) -> list[tuple[float, ...]]:
    """The angles of ``m`` from the single-matrix and the batched function."""
    return [tuple(rpy_deg_from_matrix(m)), tuple(float(v) for v in rpy_deg_from_matrices(m))]


# --------------------------------------------------------------------------- hand-computed matrices

def test_single_axis_rotations_by_hand():
    assert matrix_from_rpy_deg(30, 0, 0) == pytest.approx(np.array([[1, 0, 0], [0, C30, -S30], [0, S30, C30]]))
    assert matrix_from_rpy_deg(0, 30, 0) == pytest.approx(np.array([[C30, 0, S30], [0, 1, 0], [-S30, 0, C30]]))
    assert matrix_from_rpy_deg(0, 0, 30) == pytest.approx(np.array([[C30, -S30, 0], [S30, C30, 0], [0, 0, 1]]))


def test_order_is_rz_ry_rx_and_a_hand_computed_product():
    m = matrix_from_rpy_deg(10, 20, 30)
    assert m == pytest.approx(matrix_from_rpy_deg(0, 0, 30) @ matrix_from_rpy_deg(0, 20, 0)
                              @ matrix_from_rpy_deg(10, 0, 0), abs=1e-15)
    # roll 90, pitch 0, yaw 90: Rz(90) Rx(90) maps x -> y, y -> z, z -> x
    np.testing.assert_allclose(matrix_from_rpy_deg(90, 0, 90), [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-15)
    # roll 0, pitch 90, yaw 0: Ry(90): x -> -z, z -> x
    np.testing.assert_allclose(matrix_from_rpy_deg(0, 90, 0), [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=1e-15)


def test_degrees_and_radians_entry_points_agree_bit_for_bit():
    for rpy in [(10.0, 20.0, 30.0), (-170.0, -45.0, 135.0), (0.1, 89.9, -179.9)]:
        rad = [math.radians(a) for a in rpy]
        assert np.array_equal(matrix_from_rpy_deg(*rpy), matrix_from_rxyz(*rad))


def test_batched_matrices_equal_one_at_a_time():
    rng = np.random.default_rng(3)
    rpy = rng.uniform(-180, 180, (7, 3))
    batch = matrix_from_rpy_deg(rpy[:, 0], rpy[:, 1], rpy[:, 2])
    assert batch.shape == (7, 3, 3)
    for i in range(7):
        assert np.array_equal(batch[i], matrix_from_rpy_deg(*rpy[i]))


# --------------------------------------------------------------------------- round trips

def test_round_trip_away_from_gimbal_lock_single_and_batched():
    rng = np.random.default_rng(5)
    rpy = np.column_stack([rng.uniform(-179, 179, 500), rng.uniform(-89, 89, 500), rng.uniform(-179, 179, 500)])
    m = matrix_from_rpy_deg(*rpy.T)
    batched = rpy_deg_from_matrices(m)
    assert batched.shape == (500, 3)
    assert batched == pytest.approx(rpy, abs=1e-9)
    single = np.array([rpy_deg_from_matrix(mi) for mi in m])
    assert single == pytest.approx(rpy, abs=1e-9)
    assert np.max(np.abs(single - batched)) < 1e-12  # one rule: only the last bits of atan2/hypot may differ


def test_hand_computed_angles_of_a_matrix():
    # tool z down, x along +Y: columns x = (0,1,0), y = z × x = (1,0,0), z = (0,0,-1)
    m = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    for got in both(m):
        assert got == pytest.approx((180.0, 0.0, 90.0), abs=1e-12)
        assert got[0] == 180.0  # atan2(0, -1) = +180 already


# --------------------------------------------------------------------------- gimbal lock

@pytest.mark.parametrize("roll, yaw", [(10.0, 30.0), (25.0, 40.0), (-120.0, 150.0), (0.0, 0.0)])
def test_gimbal_lock_pitch_plus_90_puts_yaw_minus_roll_in_yaw(roll, yaw):
    m = matrix_from_rpy_deg(roll, 90.0, yaw)
    expect_yaw = (yaw - roll + 180.0) % 360.0 - 180.0
    for got in both(m):
        assert got[0] == 0.0 and got[1] == 90.0
        assert got[2] == pytest.approx(expect_yaw, abs=1e-9)
        np.testing.assert_allclose(matrix_from_rpy_deg(*got), m, atol=1e-12)


@pytest.mark.parametrize("roll, yaw", [(10.0, 30.0), (25.0, 40.0), (120.0, 150.0)])
def test_gimbal_lock_pitch_minus_90_puts_yaw_plus_roll_in_yaw(roll, yaw):
    m = matrix_from_rpy_deg(roll, -90.0, yaw)
    expect_yaw = (yaw + roll + 180.0) % 360.0 - 180.0
    for got in both(m):
        assert got[0] == 0.0 and got[1] == -90.0
        assert got[2] == pytest.approx(expect_yaw, abs=1e-9)
        np.testing.assert_allclose(matrix_from_rpy_deg(*got), m, atol=1e-12)


def test_gimbal_lock_of_a_vertical_torch_frame_by_hand():
    # torch along +X (tool z), travel up (tool x = +Z), y = z × x = (0,-1,0): r20 = 1 -> pitch -90;
    # yaw = atan2(-r12, r11) = atan2(0, -1) = 180 (the FANUC baseline's W 0, P -90, R 180)
    m = np.column_stack([(0.0, 0.0, 1.0), (0.0, -1.0, 0.0), (1.0, 0.0, 0.0)])
    for got in both(m):
        assert got == (0.0, -90.0, 180.0)


def test_gimbal_lock_with_rounding_noise_and_the_threshold():
    # a product of matrices lands near, not exactly at, |r20| = 1: still locked
    m = matrix_from_rpy_deg(0, 0, 40.0) @ matrix_from_rpy_deg(0, 90.0, 0) @ matrix_from_rpy_deg(25.0, 0, 0)
    for got in both(m):
        assert got[0] == 0.0 and got[1] == 90.0 and got[2] == pytest.approx(15.0, abs=1e-9)
    # 0.001° from the lock: |r20| = cos(0.001°) = 1 - 1.5e-10 > 1 - GIMBAL_EPS -> locked, pitch exactly 90
    assert 1.0 - math.cos(math.radians(0.001)) < GIMBAL_EPS
    for got in both(matrix_from_rpy_deg(10.0, 89.999, 30.0)):
        assert got[0] == 0.0 and got[1] == 90.0 and got[2] == pytest.approx(20.0, abs=1e-6)
    # 0.01° from the lock: |r20| = 1 - 1.5e-8 -> not locked, the angles come back
    for got in both(matrix_from_rpy_deg(10.0, 89.99, 30.0)):
        assert got == pytest.approx((10.0, 89.99, 30.0), abs=1e-6)


def test_batched_lock_handles_a_mix_of_locked_and_free_matrices():
    m = matrix_from_rpy_deg(np.array([10.0, 10.0, 10.0]), np.array([90.0, 45.0, -90.0]), np.array([30.0, 30.0, 30.0]))
    got = rpy_deg_from_matrices(m)
    assert got == pytest.approx(np.array([[0.0, 90.0, 20.0], [10.0, 45.0, 30.0], [0.0, -90.0, 40.0]]), abs=1e-9)


# --------------------------------------------------------------------------- ±180 and -0.0

def test_minus_180_is_reported_as_plus_180_and_no_negative_zero():
    for got in both(matrix_from_rpy_deg(180.0, 0.0, 0.0)) + both(matrix_from_rpy_deg(-180.0, 0.0, -180.0)):
        assert got[0] == 180.0
    for got in both(matrix_from_rpy_deg(-180.0, 0.0, -180.0)):
        assert got[2] == 180.0
    # roll a hair above -180 (r21 = -1e-17): reported as (just over) +180, not -180
    m = matrix_from_rpy_deg(180.0, 0.0, 0.0)
    m[2, 1] = -1e-17
    for got in both(m):
        assert got[0] == pytest.approx(180.0, abs=1e-12) and got[0] > 0.0
    for got in both(np.eye(3)):
        assert all(math.copysign(1.0, a) == 1.0 for a in got)  # +0.0, never -0.0


def test_rejects_a_wrong_shape():
    with pytest.raises(ValueError, match=r"shape \(3, 3\)"):
        rpy_deg_from_matrix(np.eye(4))
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3, 3\)"):
        rpy_deg_from_matrices(np.eye(4))


# --------------------------------------------------------------------------- 4×4 poses

def test_pose_helpers():
    t = pose_from_xyzwpr([100.0, -50.0, 20.0, 180.0, 0.0, 90.0])
    assert t[:3, 3] == pytest.approx([100, -50, 20])
    np.testing.assert_allclose(t[:3, :3], [[0, 1, 0], [1, 0, 0], [0, 0, -1]], atol=1e-15)
    assert xyzwpr_from_pose(t) == pytest.approx([100, -50, 20, 180, 0, 90])
    assert inverse_pose(t) @ t == pytest.approx(np.eye(4), abs=1e-12)
    assert rotation_angle_deg(np.eye(3), matrix_from_rpy_deg(0, 0, 37.0)) == pytest.approx(37.0)
    b = pose_from_xyz_rz(1000.0, -1500.0, 0.0, 90.0)
    assert b @ np.array([10.0, 0.0, 0.0, 1.0]) == pytest.approx([1000.0, -1490.0, 0.0, 1.0])
    batch = pose_from_xyzwpr(np.array([[1.0, 2, 3, 0, 90, 0], [0, 0, 0, 10, 20, 30]]))
    assert xyzwpr_from_pose(batch) == pytest.approx(np.array([[1.0, 2, 3, 0, 90, 0], [0, 0, 0, 10, 20, 30]]))
