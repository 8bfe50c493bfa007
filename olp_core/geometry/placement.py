"""Block placement: vision markers to ``^W T_O`` (seed 1 §5.1, eqs. 11–13).

Frames: {W} the yard/world frame, {B} the robot base frame (the vision sensor sits
beside it), {O} the block's object frame. Lengths in mm, angles in degrees at the
surface (:class:`olp_core.domain.Placement`).

- eq. 11: a marker seen by the vision sensor at ``(x_vision, y_vision)`` is at
  ``x_B = x_vision + 300``, ``y_B = y_vision`` in {B} (300 mm = sensor offset);
- eq. 12: ``M_W = ^W_B T · [x_B, y_B]``, the marker in {W};
- the rotation θ "from three different M_W" is found here by a least-squares rigid
  2-D fit (see :func:`marker_fit`);
- eq. 13: ``^W T_O`` = rotation θ about Z and translation ``(d_x, d_y, d_z)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from olp_core.errors import UserInputError

VISION_OFFSET_MM = 300.0
"""Seed 1 eq. 11: offset of the vision sensor from the base frame {B} along x, mm."""


def base_from_vision(x_vision_mm, y_vision_mm, *, offset_mm: float = VISION_OFFSET_MM):
    """Eq. 11: a marker's position in {B} from the vision sensor's reading.

    Parameters
    ----------
    x_vision_mm, y_vision_mm : float or array_like, shape (n,)
        The marker as the vision sensor reports it, mm.
    offset_mm : float
        Offset of the sensor from {B} along x, mm (seed 1: 300).

    Returns
    -------
    tuple
        ``(x_B, y_B)`` in mm, floats or arrays of shape (n,).
    """
    x = np.asarray(x_vision_mm, dtype=float) + offset_mm
    y = np.asarray(y_vision_mm, dtype=float) + 0.0
    if x.ndim == 0:
        return float(x), float(y)
    return x, y


def marker_world_from_base(T_wb, x_b_mm, y_b_mm) -> np.ndarray:
    """Eq. 12: ``M_W = ^W_B T · [x_B, y_B]``, the marker in {W} (the xy plane).

    Parameters
    ----------
    T_wb : array_like, shape (4, 4)
        ``^W_B T``, the robot base frame in {W} (mm).
    x_b_mm, y_b_mm : float or array_like, shape (n,)
        The marker in {B}, mm (on the plane z_B = 0).

    Returns
    -------
    numpy.ndarray, shape (2,) or (n, 2)
        ``(d_x, d_y)`` of the marker in {W}, mm.
    """
    x = np.atleast_1d(np.asarray(x_b_mm, dtype=float))
    y = np.atleast_1d(np.asarray(y_b_mm, dtype=float))
    pts = np.column_stack([x, y, np.zeros_like(x)])
    out = transform_point(T_wb, pts)[:, :2]
    return out[0] if np.ndim(x_b_mm) == 0 else out


@dataclass(frozen=True)
class MarkerFit:
    """A rigid 2-D fit of design marker positions in {O} to measured ones in {W}.

    Attributes
    ----------
    theta_deg : float
        Rotation of {O} about Z in {W}, degrees in (−180, 180].
    dx_mm, dy_mm : float
        Origin of {O} in {W}, mm.
    residuals_mm : tuple of float
        Distance between each measured marker and its fitted design position, mm.
    """

    theta_deg: float
    dx_mm: float
    dy_mm: float
    residuals_mm: tuple[float, ...]

    @property
    def rms_mm(self) -> float:
        """Root-mean-square residual, mm."""
        return float(math.sqrt(sum(r * r for r in self.residuals_mm) / len(self.residuals_mm)))

    @property
    def max_residual_mm(self) -> float:
        return float(max(self.residuals_mm))


def _xy(points, what: str) -> np.ndarray:
    a = np.asarray(points, dtype=float)
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise UserInputError(f"{what}: expected a list of (x, y) or (x, y, z) points in mm, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise UserInputError(f"{what}: marker coordinates must be finite numbers")
    return a[:, :2]


def marker_fit(design_o, measured_w) -> MarkerFit:
    """Least-squares rigid 2-D transform taking design markers ({O}) onto measured ones ({W}).

    Method (Kabsch/Umeyama without scale): centre both point sets on their centroids
    ``c_O`` and ``c_W``, form the 2×2 cross-covariance ``H = Σ (o_i − c_O)(w_i − c_W)ᵀ``,
    take its SVD ``H = U S Vᵀ``; the rotation is ``R = V diag(1, det(V Uᵀ)) Uᵀ`` (the
    diagonal guards against a reflection), ``θ = atan2(R21, R11)`` and the
    translation is ``d = c_W − R c_O``. This minimises ``Σ |R o_i + d − w_i|²``; with
    exact measurements it recovers θ and d exactly.

    Parameters
    ----------
    design_o : array_like, shape (n, 2) or (n, 3)
        Marker positions in {O} as the designer placed them, mm (z ignored).
    measured_w : array_like, shape (n, 2) or (n, 3)
        The same markers, same order, measured in {W} (eq. 12), mm (z ignored).

    Raises
    ------
    UserInputError
        Fewer than two markers, different counts, or design markers that coincide
        (no rotation can be determined).
    """
    o = _xy(design_o, "design markers")
    w = _xy(measured_w, "measured markers")
    if o.shape[0] != w.shape[0]:
        raise UserInputError(f"markers: {o.shape[0]} design positions but {w.shape[0]} measured positions")
    if o.shape[0] < 2:
        raise UserInputError("markers: at least 2 markers are needed to find the rotation (seed 1 uses 3), "
                             f"got {o.shape[0]}")
    co, cw = o.mean(axis=0), w.mean(axis=0)
    oc, wc = o - co, w - cw
    if float(np.max(np.linalg.norm(oc, axis=1))) < 1e-6:
        raise UserInputError("markers: the design marker positions coincide; the rotation is undefined")
    H = oc.T @ wc
    U, _, Vt = np.linalg.svd(H)
    d = 1.0 if np.linalg.det(Vt.T @ U.T) >= 0.0 else -1.0
    R = Vt.T @ np.diag([1.0, d]) @ U.T
    theta = math.degrees(math.atan2(R[1, 0], R[0, 0]))
    if theta <= -180.0:
        theta += 360.0
    t = cw - R @ co
    fitted = o @ R.T + t
    res = tuple(float(r) for r in np.linalg.norm(fitted - w, axis=1))
    return MarkerFit(theta + 0.0, float(t[0]) + 0.0, float(t[1]) + 0.0, res)


def placement_from_markers(design_o, measured_w, dz_mm: float = 0.0):
    """The block placement from its markers: :func:`marker_fit` plus the base height.

    Parameters
    ----------
    design_o, measured_w : array_like, shape (n, 2) or (n, 3)
        See :func:`marker_fit`, mm.
    dz_mm : float
        Height of the block's base plate in {W} (seed 1: usually 0, else measured), mm.

    Returns
    -------
    olp_core.domain.Placement
    """
    from olp_core.domain.cell import Placement

    fit = marker_fit(design_o, measured_w)
    return Placement(x_mm=fit.dx_mm, y_mm=fit.dy_mm, z_mm=float(dz_mm), rz_deg=fit.theta_deg)


def matrix_from_placement(placement) -> np.ndarray:
    """Eq. 13: ``^W T_O`` of a placement.

    Parameters
    ----------
    placement : olp_core.domain.Placement
        ``x_mm, y_mm, z_mm`` (= d_x, d_y, d_z) and ``rz_deg`` (= θ).

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        Homogeneous transform, translation in mm.
    """
    th = math.radians(placement.rz_deg)
    c, s = math.cos(th), math.sin(th)
    return np.array(
        [
            [c, -s, 0.0, float(placement.x_mm)],
            [s, c, 0.0, float(placement.y_mm)],
            [0.0, 0.0, 1.0, float(placement.z_mm)],
            [0.0, 0.0, 0.0, 1.0],
        ],
        dtype=float,
    )


def placement_from_matrix(T):
    """Inverse of :func:`matrix_from_placement` for a transform that rotates about Z only.

    Parameters
    ----------
    T : array_like, shape (4, 4)

    Raises
    ------
    ValueError
        When the rotation part is not a rotation about Z (within 1e-9).
    """
    from olp_core.domain.cell import Placement

    m = np.asarray(T, dtype=float)
    R = m[:3, :3]
    th = math.atan2(R[1, 0], R[0, 0])
    if not np.allclose(R, matrix_from_placement(Placement(rz_deg=math.degrees(th)))[:3, :3], atol=1e-9):
        raise ValueError("transform is not a rotation about Z plus a translation")
    deg = math.degrees(th)
    if deg <= -180.0:
        deg += 360.0
    return Placement(x_mm=float(m[0, 3]), y_mm=float(m[1, 3]), z_mm=float(m[2, 3]), rz_deg=deg + 0.0)


def transform_point(T, p) -> np.ndarray:
    """Apply a homogeneous transform to points.

    Parameters
    ----------
    T : array_like, shape (4, 4)
    p : array_like, shape (3,) or (n, 3)
        Points, mm.

    Returns
    -------
    numpy.ndarray, same shape as ``p``
        ``R p + t``, mm.
    """
    m = np.asarray(T, dtype=float)
    a = np.asarray(p, dtype=float)
    return a @ m[:3, :3].T + m[:3, 3]


def transform_direction(T, v) -> np.ndarray:
    """Apply only the rotation part of a homogeneous transform (directions, eq. 10).

    Parameters
    ----------
    T : array_like, shape (4, 4)
    v : array_like, shape (3,) or (n, 3)

    Returns
    -------
    numpy.ndarray, same shape as ``v``
    """
    m = np.asarray(T, dtype=float)
    return np.asarray(v, dtype=float) @ m[:3, :3].T
