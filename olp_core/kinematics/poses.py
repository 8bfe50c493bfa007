"""Poses as 4×4 homogeneous matrices (translation in mm) and FANUC's x, y, z, w, p, r.

W, P, R are rotations about the **fixed** X, Y and Z axes, applied in that order, so
``R = Rz(r) · Ry(p) · Rx(w)`` (FANUC digest §2.1). The seams' roll, pitch, yaw
(``olp_core.domain.seam``) use the same fixed-axis X-Y-Z convention, so the same
functions serve both. All functions accept a leading batch shape.
"""

from __future__ import annotations

import numpy as np

GIMBAL_EPS = 1e-9
"""|r20| above 1 − this counts as gimbal lock (P = ±90°)."""


def matrix_from_wpr_deg(w, p, r) -> np.ndarray:
    """Rotation ``Rz(r) Ry(p) Rx(w)`` from angles in degrees; shape (..., 3, 3)."""
    w, p, r = (np.radians(np.asarray(a, float)) for a in (w, p, r))
    cw, sw, cp, sp, cr, sr = np.cos(w), np.sin(w), np.cos(p), np.sin(p), np.cos(r), np.sin(r)
    m = np.empty(np.broadcast(w, p, r).shape + (3, 3))
    m[..., 0, 0] = cr * cp
    m[..., 0, 1] = cr * sp * sw - sr * cw
    m[..., 0, 2] = cr * sp * cw + sr * sw
    m[..., 1, 0] = sr * cp
    m[..., 1, 1] = sr * sp * sw + cr * cw
    m[..., 1, 2] = sr * sp * cw - cr * sw
    m[..., 2, 0] = -sp
    m[..., 2, 1] = cp * sw
    m[..., 2, 2] = cp * cw
    return m


def wpr_deg_from_matrix(m) -> np.ndarray:
    """(w, p, r) in degrees of rotation matrices ``m`` (..., 3, 3); shape (..., 3).

    Away from gimbal lock: P = atan2(−r20, hypot(r00, r10)), W = atan2(r21, r22),
    R = atan2(r10, r00). At gimbal lock (|r20| ≈ 1) W is set to 0 and R carries the
    whole rotation about z: P = −90°, R = atan2(−r12, r11) when r20 ≈ 1; P = +90°,
    R = atan2(r12, r11) when r20 ≈ −1 (digest §2.1, RoboDK's rule). Angles lie in
    (−180°, 180°]: −180 is reported as +180.
    """
    m = np.asarray(m, float)
    r20 = m[..., 2, 0]
    p = np.arctan2(-r20, np.hypot(m[..., 0, 0], m[..., 1, 0]))
    w = np.arctan2(m[..., 2, 1], m[..., 2, 2])
    r = np.arctan2(m[..., 1, 0], m[..., 0, 0])
    hi, lo = r20 > 1.0 - GIMBAL_EPS, r20 < -1.0 + GIMBAL_EPS
    if np.any(hi | lo):
        p = np.where(hi, -np.pi / 2, np.where(lo, np.pi / 2, p))
        w = np.where(hi | lo, 0.0, w)
        r = np.where(hi, np.arctan2(-m[..., 1, 2], m[..., 1, 1]),
                     np.where(lo, np.arctan2(m[..., 1, 2], m[..., 1, 1]), r))
    out = np.degrees(np.stack([w, p, r], axis=-1))
    out = np.where(out <= -180.0 + 1e-9, out + 360.0, out)  # report +180, never -180
    return out + 0.0  # normalise -0.0


def pose_from_xyzwpr(xyzwpr) -> np.ndarray:
    """4×4 pose(s) from (..., 6) = x, y, z (mm), w, p, r (deg); translation in mm."""
    a = np.asarray(xyzwpr, float)
    t = np.zeros(a.shape[:-1] + (4, 4))
    t[..., :3, :3] = matrix_from_wpr_deg(a[..., 3], a[..., 4], a[..., 5])
    t[..., :3, 3] = a[..., :3]
    t[..., 3, 3] = 1.0
    return t


def xyzwpr_from_pose(t) -> np.ndarray:
    """(..., 6) = x, y, z (mm), w, p, r (deg) of 4×4 pose(s) with translation in mm."""
    t = np.asarray(t, float)
    return np.concatenate([t[..., :3, 3] + 0.0, wpr_deg_from_matrix(t[..., :3, :3])], axis=-1)


def pose_from_xyz_rz(x_mm: float, y_mm: float, z_mm: float, rz_deg: float) -> np.ndarray:
    """4×4 pose of a frame translated by (x, y, z) mm and turned by ``rz_deg`` about z
    (a robot's ``base`` in the cell, a block placement)."""
    return pose_from_xyzwpr([x_mm, y_mm, z_mm, 0.0, 0.0, rz_deg])


def inverse_pose(t) -> np.ndarray:
    """Inverse of rigid 4×4 pose(s) (..., 4, 4)."""
    t = np.asarray(t, float)
    out = np.zeros_like(t)
    rt = np.swapaxes(t[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, t[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def rotation_angle_deg(r_a, r_b) -> np.ndarray:
    """Angle (deg) of the rotation taking ``r_a`` to ``r_b`` (..., 3, 3)."""
    rel = np.einsum("...ji,...jk->...ik", np.asarray(r_a, float), np.asarray(r_b, float))
    c = (np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))
