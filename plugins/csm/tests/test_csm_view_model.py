"""Eq. (1): hand-computed projections, the sign convention, exact recovery of the view
parameters from an orthographic camera, and the refusal of coplanar samples."""

from __future__ import annotations

import numpy as np
import pytest

from olp_csm.view_model import (CoplanarSamplesError, fit_view_parameters, project, projection_rows,
                                view_parameters_from, with_sign_convention)


def test_eq1_by_hand():
    # C = (1, 0, 0, 0, 10, 20): identity rotation, scale 1: x_c = x + 10, y_c = y + 20
    assert project([1, 0, 0, 0, 10, 20], [[3.0, -4.0, 7.0]]).tolist() == [[13.0, 16.0]]
    # C = (1, 1, 0, 0, 0, 0): r1 = (1+1, 0, 0), r2 = (0, 1-1, 2(0+1·1)) → x_c = 2x, y_c = 2z
    assert projection_rows([1, 1, 0, 0]).tolist() == [[2.0, 0.0, 0.0], [0.0, 0.0, 2.0]]
    assert project([1, 1, 0, 0, 0, 0], [[1.0, 2.0, 3.0]]).tolist() == [[2.0, 6.0]]
    # C = (1, 2, 3, 4, 5, 6) at (1, 1, 1): r1 = (1+4-9-16, 2(6+4), 2(8-3)) = (-20, 20, 10) → 10 + 5 = 15
    #                                      r2 = (2(6-4), 1-4+9-16, 2(12+2)) = (4, -10, 28) → 22 + 6 = 28
    assert project([1, 2, 3, 4, 5, 6], [[1.0, 1.0, 1.0]]).tolist() == [[15.0, 28.0]]


def test_rows_are_orthogonal_with_norm_s_and_the_sign_is_fixed():
    c = np.array([0.3, -0.8, 0.5, 0.2])
    r = projection_rows(c)
    s = float(c @ c)
    assert r[0] @ r[1] == pytest.approx(0.0, abs=1e-12)
    assert np.linalg.norm(r, axis=1) == pytest.approx([s, s])
    neg = np.concatenate([-c, [7.0, 8.0]])
    pts = np.array([[1.0, 2.0, 3.0], [-5.0, 0.5, 9.0]])
    assert np.allclose(project(neg, pts), project(np.concatenate([c, [7.0, 8.0]]), pts))
    assert with_sign_convention(neg)[0] > 0


def test_recovery_from_an_orthographic_camera_is_exact():
    rng = np.random.default_rng(7)
    true = with_sign_convention(np.array([0.62, 0.41, -0.55, 0.38, 312.0, 244.0]))
    pts = rng.uniform(-150.0, 150.0, (40, 3)) + [1000.0, 0.0, -200.0]
    c, rms = fit_view_parameters(pts, project(true, pts))
    assert c == pytest.approx(true, rel=1e-9, abs=1e-7)
    assert rms < 1e-8
    # from a start far away (the previous estimate of another camera) it still converges
    c2, _ = fit_view_parameters(pts, project(true, pts), start=[1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert np.allclose(project(c2, pts), project(true, pts), atol=1e-7)


def test_view_parameters_from_a_rotation_and_scale():
    rows = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # image x = −y, image y = −z
    c = view_parameters_from(rows, 1.5, (320.0, 240.0))
    assert project(c, [[0.0, 10.0, 20.0]])[0] == pytest.approx([320.0 - 15.0, 240.0 - 30.0])


def test_coplanar_samples_are_refused():
    rng = np.random.default_rng(1)
    xy = rng.uniform(-100, 100, (30, 2))
    pts = np.column_stack([xy, np.full(30, -250.0)])
    uv = project([0.9, 0.1, 0.3, 0.2, 300, 200], pts)
    with pytest.raises(CoplanarSamplesError, match="one plane"):
        fit_view_parameters(pts, uv)


def test_analytic_jacobian_matches_finite_differences():
    from scipy.optimize import approx_fprime

    c = np.array([0.6, 0.4, -0.5, 0.3, 100.0, 50.0])
    p = np.array([[900.0, 50.0, -240.0]])
    numeric = np.array([approx_fprime(c, lambda x, k=k: project(x, p)[0, k], 1e-7) for k in (0, 1)])
    # the analytic rows as fit_view_parameters builds them
    c1, c2, c3, c4 = c[:4]
    x, y, z = p[0]
    jx = [2 * (c1 * x + c4 * y - c3 * z), 2 * (c2 * x + c3 * y + c4 * z), 2 * (-c3 * x + c2 * y - c1 * z),
          2 * (-c4 * x + c1 * y + c2 * z), 1, 0]
    jy = [2 * (-c4 * x + c1 * y + c2 * z), 2 * (c3 * x - c2 * y + c1 * z), 2 * (c2 * x + c3 * y + c4 * z),
          2 * (-c1 * x - c4 * y + c3 * z), 0, 1]
    assert np.allclose(numeric, [jx, jy], rtol=1e-5, atol=1e-4)
