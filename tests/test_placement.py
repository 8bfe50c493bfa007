"""Seed 1 eqs. 11-13: vision markers to the block placement ^W T_O."""

import math

import numpy as np
import pytest

from olp_core.domain import Placement
from olp_core.errors import UserInputError
from olp_core.geometry.placement import (
    base_from_vision,
    marker_fit,
    marker_world_from_base,
    matrix_from_placement,
    placement_from_markers,
    placement_from_matrix,
    transform_direction,
    transform_point,
)

S3 = math.sqrt(3.0)


def test_eq11_vision_offset():
    assert base_from_vision(120.0, -40.0) == (420.0, -40.0)
    assert base_from_vision(120.0, -40.0, offset_mm=250.0) == (370.0, -40.0)
    x, y = base_from_vision([0.0, 10.0], [1.0, 2.0])
    np.testing.assert_allclose(x, [300.0, 310.0])
    np.testing.assert_allclose(y, [1.0, 2.0])


def test_eq12_marker_in_world():
    # {B} in {W}: rotated 90 deg about Z, origin at (5000, 2000)
    T_wb = matrix_from_placement(Placement(x_mm=5000, y_mm=2000, rz_deg=90))
    xb, yb = base_from_vision(120.0, -40.0)
    # Rz(90) (420, -40) = (40, 420)
    np.testing.assert_allclose(marker_world_from_base(T_wb, xb, yb), [5040.0, 2420.0], atol=1e-9)
    out = marker_world_from_base(T_wb, [420.0, 0.0], [-40.0, 100.0])
    np.testing.assert_allclose(out, [[5040.0, 2420.0], [4900.0, 2000.0]], atol=1e-9)


def test_three_markers_rotated_30_and_shifted_recover_the_placement():
    design = [(0.0, 0.0), (2000.0, 0.0), (0.0, 1000.0)]
    # R(30) o + (1000, 500), by hand
    measured = [(1000.0, 500.0), (1000.0 + 1000.0 * S3, 1500.0), (500.0, 500.0 + 500.0 * S3)]
    pl = placement_from_markers(design, measured)
    assert pl.rz_deg == pytest.approx(30.0, abs=1e-9)
    assert (pl.x_mm, pl.y_mm, pl.z_mm) == pytest.approx((1000.0, 500.0, 0.0), abs=1e-9)
    fit = marker_fit(design, measured)
    assert fit.max_residual_mm < 1e-9
    # with the base plate height
    assert placement_from_markers(design, measured, dz_mm=120.0).z_mm == 120.0


def test_marker_fit_accepts_3d_points_and_reports_residuals():
    # stretched pair: best rigid fit is identity, each marker 0.1 mm off
    fit = marker_fit([(-1.0, 0.0, 7.0), (1.0, 0.0, 7.0)], [(-1.1, 0.0, 0.0), (1.1, 0.0, 0.0)])
    assert fit.theta_deg == pytest.approx(0.0, abs=1e-12)
    assert (fit.dx_mm, fit.dy_mm) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert fit.residuals_mm == pytest.approx((0.1, 0.1))
    assert fit.rms_mm == pytest.approx(0.1)


def test_marker_fit_never_returns_a_reflection():
    # mirrored markers: the best *rotation* maximises tr(R H) = s * 6/9 -> theta = 90 deg,
    # d = c_W - R c_O = (1/3, -1/3) - (-1/3, 1/3) = (2/3, -2/3)
    fit = marker_fit([(0, 0), (1, 0), (0, 1)], [(0, 0), (1, 0), (0, -1)])
    assert fit.theta_deg == pytest.approx(90.0, abs=1e-9)
    assert (fit.dx_mm, fit.dy_mm) == pytest.approx((2 / 3, -2 / 3), abs=1e-9)


def test_marker_fit_rejects_bad_input():
    with pytest.raises(UserInputError, match="at least 2"):
        marker_fit([(0, 0)], [(1, 1)])
    with pytest.raises(UserInputError, match="3 design positions but 2"):
        marker_fit([(0, 0), (1, 0), (0, 1)], [(0, 0), (1, 0)])
    with pytest.raises(UserInputError, match="coincide"):
        marker_fit([(5, 5), (5, 5)], [(0, 0), (1, 0)])
    with pytest.raises(UserInputError, match="finite"):
        marker_fit([(0, 0), (1, float("nan"))], [(0, 0), (1, 0)])


def test_eq13_matrix_and_points_with_rz_90():
    T = matrix_from_placement(Placement(x_mm=1000, y_mm=500, z_mm=20, rz_deg=90))
    np.testing.assert_allclose(T, [[0, -1, 0, 1000], [1, 0, 0, 500], [0, 0, 1, 20], [0, 0, 0, 1]], atol=1e-12)
    np.testing.assert_allclose(transform_point(T, (100, 0, 0)), [1000, 600, 20], atol=1e-9)
    np.testing.assert_allclose(transform_point(T, [(100, 0, 0), (0, 100, 5)]), [[1000, 600, 20], [900, 500, 25]],
                               atol=1e-9)
    np.testing.assert_allclose(transform_direction(T, (1, 0, 0)), [0, 1, 0], atol=1e-12)


def test_placement_matrix_round_trip():
    pl = Placement(x_mm=-12.5, y_mm=3000, z_mm=7, rz_deg=-135)
    back = placement_from_matrix(matrix_from_placement(pl))
    assert (back.x_mm, back.y_mm, back.z_mm, back.rz_deg) == pytest.approx((-12.5, 3000, 7, -135), abs=1e-9)
    assert placement_from_matrix(matrix_from_placement(Placement(rz_deg=180))).rz_deg == pytest.approx(180.0)
    tilted = np.eye(4)
    tilted[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    with pytest.raises(ValueError):
        placement_from_matrix(tilted)
