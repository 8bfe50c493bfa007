"""Seed 2's eq. (1): the orthographic camera model with six view parameters C1..C6.

Seed 2 does not print f_x, f_y (it cites González-Galván & Skaar 1996). We use the form
commonly cited in the CSM literature (UNVERIFIED against that paper):

    x_c = (C1²+C2²−C3²−C4²)·x + 2(C2C3+C1C4)·y + 2(C2C4−C1C3)·z + C5
    y_c = 2(C2C3−C1C4)·x + (C1²−C2²+C3²−C4²)·y + 2(C3C4+C1C2)·z + C6

The two coefficient rows are orthogonal with norm s = C1²+C2²+C3²+C4² (pixels per mm):
a scaled orthographic projection, (C1..C4)/√s a unit quaternion with C1 its scalar part.
(C1..C4) and (−C1..−C4) give the same image: we fix **C1 ≥ 0**. Samples in one plane admit
two exact fits (the mirror ambiguity), so :func:`fit_view_parameters` refuses samples whose
spread across their best plane is below ``min_thickness_mm``.

Positions in mm (the robot's base frame), image coordinates in pixels.
"""

from __future__ import annotations

import numpy as np

MIN_THICKNESS_MM = 5.0
"""Smallest rms spread of the samples across their best-fit plane, mm (non-coplanarity)."""


def projection_rows(c) -> np.ndarray:
    """The 2×3 matrix [r1; r2] of view parameters ``c`` (px/mm)."""
    c1, c2, c3, c4 = (float(v) for v in c[:4])
    return np.array([
        [c1 * c1 + c2 * c2 - c3 * c3 - c4 * c4, 2 * (c2 * c3 + c1 * c4), 2 * (c2 * c4 - c1 * c3)],
        [2 * (c2 * c3 - c1 * c4), c1 * c1 - c2 * c2 + c3 * c3 - c4 * c4, 2 * (c3 * c4 + c1 * c2)],
    ])


def project(c, points_mm) -> np.ndarray:
    """Eq. (1): image points (k, 2) px of 3-D points (k, 3) mm under view parameters ``c``."""
    p = np.asarray(points_mm, float).reshape(-1, 3)
    return p @ projection_rows(c).T + np.asarray(c[4:6], float)


def view_direction(c) -> np.ndarray:
    """Unit vector along the camera's viewing axis (r1 × r2), base frame."""
    r = projection_rows(c)
    d = np.cross(r[0], r[1])
    return d / np.linalg.norm(d)


def with_sign_convention(c) -> np.ndarray:
    """``c`` with C1 ≥ 0 (the quaternion double cover: both signs give the same image)."""
    c = np.asarray(c, float).copy()
    if c[0] < 0 or (c[0] == 0 and next((v for v in c[1:4] if v != 0), 0) < 0):
        c[:4] = -c[:4]
    return c


def view_parameters_from(rotation_rows, scale_px_mm: float, offset_px) -> np.ndarray:
    """C1..C6 of the camera whose image x, y axes are the base-frame unit vectors
    ``rotation_rows`` (2×3, orthonormal), scaled by ``scale_px_mm``, offset by ``offset_px``."""
    from scipy.spatial.transform import Rotation

    a = np.asarray(rotation_rows, float)
    m = np.column_stack([a[0], a[1], np.cross(a[0], a[1])])
    x, y, z, w = Rotation.from_matrix(m).as_quat()
    q = np.array([w, x, y, z]) * np.sqrt(scale_px_mm)
    return with_sign_convention(np.concatenate([q, np.asarray(offset_px, float)]))


def plane_thickness_mm(points_mm) -> float:
    """rms distance of ``points_mm`` (k, 3) from their best-fit plane, mm."""
    p = np.asarray(points_mm, float)
    if len(p) < 4:
        return 0.0
    s = np.linalg.svd(p - p.mean(axis=0), compute_uv=False)
    return float(s[-1] / np.sqrt(len(p)))


def affine_start(points_mm, image_px, w) -> np.ndarray:
    """A start for the fit: the weighted affine camera, made scaled-orthographic."""
    p = np.asarray(points_mm, float)
    a = np.column_stack([p, np.ones(len(p))]) * np.sqrt(w)[:, None]
    sol, *_ = np.linalg.lstsq(a, np.asarray(image_px, float) * np.sqrt(w)[:, None], rcond=None)
    m = sol[:3].T  # 2×3
    u, s, vt = np.linalg.svd(m, full_matrices=False)
    rows = u @ vt  # nearest orthonormal rows
    return view_parameters_from(rows, float(s.mean()), sol[3])


class CoplanarSamplesError(ValueError):
    """The tool-feature samples lie (nearly) in one plane: the fit is ambiguous."""


def fit_view_parameters(points_mm, image_px, weights=None, start=None, *,
                        min_thickness_mm: float = MIN_THICKNESS_MM) -> tuple[np.ndarray, float]:
    """The six view parameters of one camera by weighted nonlinear least squares
    (scipy ``least_squares``, Levenberg–Marquardt) from samples: physical positions
    ``points_mm`` (k, 3, nominal kinematics) and their image points ``image_px`` (k, 2).

    ``weights`` (k,) ≥ 0: W_k of Σ W_k [(x_ck − f_x)² + (y_ck − f_y)²]. ``start``: a previous
    estimate (the update continues from it); default the affine start.
    Returns (C with C1 ≥ 0, weighted rms residual px). Raises :class:`CoplanarSamplesError`.
    """
    from scipy.optimize import least_squares

    p = np.asarray(points_mm, float).reshape(-1, 3)
    uv = np.asarray(image_px, float).reshape(-1, 2)
    w = np.ones(len(p)) if weights is None else np.asarray(weights, float)
    if len(p) < 3 or len(uv) != len(p) or len(w) != len(p):
        raise ValueError(f"need at least 3 samples with matching image points and weights, got {len(p)}")
    thick = plane_thickness_mm(p[w > 0])
    if thick < min_thickness_mm:
        raise CoplanarSamplesError(f"the {int((w > 0).sum())} tool-feature samples lie within {thick:.2f} mm rms "
                                   f"of one plane (at least {min_thickness_mm:g} mm needed): the view parameters "
                                   "would be ambiguous (mirror solution); sample the tool over a 3-D volume")
    sw = np.sqrt(w)[:, None]
    c0 = affine_start(p, uv, w) if start is None else np.asarray(start, float)

    def residuals(c):
        return ((project(c, p) - uv) * sw).ravel()

    def jac(c):
        c1, c2, c3, c4 = c[:4]
        x, y, z = p[:, 0], p[:, 1], p[:, 2]
        jx = np.column_stack([2 * (c1 * x + c4 * y - c3 * z), 2 * (c2 * x + c3 * y + c4 * z),
                              2 * (-c3 * x + c2 * y - c1 * z), 2 * (-c4 * x + c1 * y + c2 * z),
                              np.ones_like(x), np.zeros_like(x)])
        jy = np.column_stack([2 * (-c4 * x + c1 * y + c2 * z), 2 * (c3 * x - c2 * y + c1 * z),
                              2 * (c2 * x + c3 * y + c4 * z), 2 * (-c1 * x - c4 * y + c3 * z),
                              np.zeros_like(x), np.ones_like(x)])
        j = np.empty((2 * len(p), 6))
        j[0::2], j[1::2] = jx * sw, jy * sw
        return j

    res = least_squares(residuals, c0, jac=jac, method="lm", xtol=1e-12, ftol=1e-12)
    c = with_sign_convention(res.x)
    rms = float(np.sqrt((res.fun ** 2).sum() / max(w.sum(), 1e-300)))
    return c, rms
