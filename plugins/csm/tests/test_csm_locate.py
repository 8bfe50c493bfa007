"""Eq. (2) round trip, one camera refused, the local surface and the ray through it, the polygon."""

from __future__ import annotations

import numpy as np
import pytest

from olp_csm.locate import fit_local_surface, image_ray, intersect_ray, locate_spot
from olp_csm.polygon import inside_polygon, polygon_problem
from olp_csm.view_model import project, view_direction

VIEWS = np.array([[0.9, 0.1, 0.35, 0.2, 320.0, 240.0], [0.5, -0.6, 0.4, 0.3, 300.0, 250.0],
                  [0.7, 0.5, -0.3, 0.4, 310.0, 230.0]])


def test_eq2_round_trip_two_and_three_cameras():
    x = np.array([1012.5, -37.25, -248.0])
    for n in (2, 3):
        uv = np.vstack([project(c, x) for c in VIEWS[:n]])
        got, rms = locate_spot(VIEWS[:n], uv)
        assert got == pytest.approx(x, abs=1e-9)
        assert rms < 1e-9


def test_eq2_needs_two_cameras():
    with pytest.raises(ValueError, match="at least two"):
        locate_spot(VIEWS[:1], project(VIEWS[0], [[0.0, 0.0, 0.0]]))


def test_ray_meets_a_known_quadric_at_the_right_point_and_normal():
    # surface z = -250 + 0.001 (x-1000)^2 (a shallow trough), sampled on a grid
    g = np.linspace(-40, 40, 7)
    gx, gy = np.meshgrid(g, g)
    pts = np.column_stack([1000 + gx.ravel(), gy.ravel(), -250 + 0.001 * gx.ravel() ** 2])
    c = VIEWS[0]
    surf = fit_local_surface(pts, -view_direction(c), "quadric")
    target = np.array([1010.0, 5.0, -250 + 0.001 * 100])
    x0, d = image_ray(c, project(c, target)[0])
    p, n = intersect_ray(surf, x0, d)
    assert p == pytest.approx(target, abs=1e-6)
    want = np.array([-0.002 * 10, 0.0, 1.0])
    want *= np.sign(want @ -d)  # the normal faces the camera
    assert n == pytest.approx(want / np.linalg.norm(want), abs=1e-6)


def test_polygon_inside_outside_concave_and_vertex_rays():
    square = [(0, 0), (10, 0), (10, 10), (0, 10)]
    assert inside_polygon([(5, 5), (11, 5), (-1, 5), (5, 10.5)], square).tolist() == [True, False, False, False]
    ell = [(0, 0), (10, 0), (10, 4), (4, 4), (4, 10), (0, 10)]  # an L: the notch (7, 7) is outside
    assert inside_polygon([(2, 8), (7, 7), (7, 2)], ell).tolist() == [True, False, True]
    # a ray through a vertex (y = 4 passes the L's vertices) counts once
    assert inside_polygon([(2, 4), (12, 4)], ell).tolist() == [True, False]
    assert polygon_problem([(0, 0), (1, 1)]) is not None
    assert polygon_problem([(0, 0), (1, 1), (2, 2)]) is not None  # no area
    assert polygon_problem(square) is None
