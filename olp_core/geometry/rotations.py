"""The one rotation convention of olp: fixed-axis X-Y-Z angles, 4×4 poses, the tool frame of a torch.

Convention
----------
Seed 1 (Kim, Hong, Han 2005) prints under eq. 9 the fixed-axis X-Y-Z rotation::

    R_XYZ(γ, β, α) = Rz(α) · Ry(β) · Rx(γ)

      | cα cβ   cα sβ sγ − sα cγ   cα sβ cγ + sα sγ |
    = | sα cβ   sα sβ sγ + cα cγ   sα sβ cγ − cα sγ |
      | −sβ     cβ sγ              cβ cγ            |

With angles in degrees the same matrix is the (roll, pitch, yaw) of a teaching point
(``olp_core.domain.seam``): roll = γ about X, pitch = β about Y, yaw = α about Z, all about
the fixed axes of the reference frame, applied X then Y then Z. FANUC's W, P, R are the same
three angles in the same order (FANUC digest §2.1: ``R = Rz(R) · Ry(P) · Rx(W)``), so
``(w, p, r) = (roll, pitch, yaw)`` everywhere in olp.

Gimbal-lock rule (the only one)
-------------------------------
At pitch = ±90° (``|r20| = 1``) roll and yaw turn about the same axis and only
``yaw − roll`` (pitch = +90°) or ``yaw + roll`` (pitch = −90°) is defined. When
``|r20| > 1 − GIMBAL_EPS`` (pitch within about 0.0026° of ±90°) the matrix counts as
gimbal-locked and the angles are reported as

- pitch exactly +90 (``r20 < 0``) or −90 (``r20 > 0``),
- roll = 0,
- yaw = ``atan2(r12, r11)`` at +90, ``atan2(−r12, r11)`` at −90: the whole rotation about z,

which is RoboDK's rule for FANUC W, P, R (digest §2.1, W = 0). :func:`matrix_from_rpy_deg`
of the reported angles gives back the matrix. Every angle is reported in (−180°, 180°];
one within 1e-9° of −180° is reported as +180° (so 180, never −180, for a turned-over
torch) and −0.0 as 0.0.

:func:`rpy_deg_from_matrix` (one matrix, plain floats, fast enough for a 16 ms sampler)
and :func:`rpy_deg_from_matrices` (any batch of matrices, numpy) apply this rule with the
same formulas; they can differ only in the last bit, where ``math`` and numpy round
``atan2``/``hypot`` differently.

Poses are 4×4 homogeneous matrices with translations in mm; ``xyzwpr`` is
(x, y, z mm, w, p, r deg).
"""

from __future__ import annotations

import math

import numpy as np

GIMBAL_EPS = 1e-9
"""``|r20|`` above ``1 − GIMBAL_EPS`` counts as gimbal lock (pitch = ±90°)."""

_MINUS_180_TOL = 1e-9
"""Angles at or below ``−180 + this`` (deg) are reported as ``+ 360``: 180, never −180."""

_PARALLEL_TOL = 1e-9


# --------------------------------------------------------------------------- angles → matrix

def matrix_from_rxyz(gamma, beta, alpha) -> np.ndarray:
    """Seed 1's ``R_XYZ(γ, β, α)`` = Rz(α)·Ry(β)·Rx(γ), entry by entry as printed.

    Parameters
    ----------
    gamma, beta, alpha : float or array_like
        Rotations about the fixed X, Y and Z axes, radians (broadcast together).

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        The rotation matrices; (3, 3) for scalar angles.
    """
    g, b, a = (np.asarray(v, dtype=float) for v in (gamma, beta, alpha))
    cg, sg, cb, sb, ca, sa = np.cos(g), np.sin(g), np.cos(b), np.sin(b), np.cos(a), np.sin(a)
    m = np.empty(np.broadcast(g, b, a).shape + (3, 3))
    m[..., 0, 0] = ca * cb
    m[..., 0, 1] = ca * sb * sg - sa * cg
    m[..., 0, 2] = ca * sb * cg + sa * sg
    m[..., 1, 0] = sa * cb
    m[..., 1, 1] = sa * sb * sg + ca * cg
    m[..., 1, 2] = sa * sb * cg - ca * sg
    m[..., 2, 0] = -sb
    m[..., 2, 1] = cb * sg
    m[..., 2, 2] = cb * cg
    return m


def matrix_from_rpy_deg(roll, pitch, yaw) -> np.ndarray:
    """``R_XYZ(roll, pitch, yaw)`` = Rz(yaw)·Ry(pitch)·Rx(roll) from angles in degrees.

    Parameters
    ----------
    roll, pitch, yaw : float or array_like
        Fixed-axis rotations about X, Y, Z (FANUC W, P, R), degrees (broadcast together).

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        The rotation matrices; (3, 3) for scalar angles.
    """
    return matrix_from_rxyz(np.radians(np.asarray(roll, dtype=float)), np.radians(np.asarray(pitch, dtype=float)),
                            np.radians(np.asarray(yaw, dtype=float)))


# --------------------------------------------------------------------------- matrix → angles

def _report_deg(a: float) -> float:
    """An angle from ``atan2`` in degrees as reported: +180 for −180 (within 1e-9), no −0.0."""
    if a <= -180.0 + _MINUS_180_TOL:
        a += 360.0
    return a + 0.0


def rpy_deg_from_matrix(m) -> tuple[float, float, float]:
    """(roll, pitch, yaw) in degrees of one rotation matrix, ``m = R_XYZ(roll, pitch, yaw)``.

    Parameters
    ----------
    m : array_like, shape (3, 3)
        A rotation matrix (orthonormal, det = +1).

    Returns
    -------
    tuple of float
        roll, pitch, yaw in degrees: roll and yaw in (−180, 180], pitch in [−90, 90]. Away
        from gimbal lock pitch = atan2(−r20, hypot(r00, r10)), roll = atan2(r21, r22),
        yaw = atan2(r10, r00); at gimbal lock the module's rule (roll = 0, yaw carries
        the rotation, pitch exactly ±90).
    """
    m = np.asarray(m, dtype=float)
    if m.shape != (3, 3):
        raise ValueError(f"a rotation matrix has shape (3, 3), got {m.shape}")
    r20 = float(m[2, 0])
    if r20 > 1.0 - GIMBAL_EPS:  # pitch -90: r12 = -sin(yaw + roll), r11 = cos(yaw + roll)
        return 0.0, -90.0, _report_deg(math.degrees(math.atan2(-m[1, 2], m[1, 1])))
    if r20 < -1.0 + GIMBAL_EPS:  # pitch +90: r12 = sin(yaw - roll), r11 = cos(yaw - roll)
        return 0.0, 90.0, _report_deg(math.degrees(math.atan2(m[1, 2], m[1, 1])))
    pitch = math.atan2(-r20, math.hypot(m[0, 0], m[1, 0]))
    roll = math.atan2(m[2, 1], m[2, 2])
    yaw = math.atan2(m[1, 0], m[0, 0])
    return _report_deg(math.degrees(roll)), _report_deg(math.degrees(pitch)), _report_deg(math.degrees(yaw))


def rpy_deg_from_matrices(m) -> np.ndarray:
    """(roll, pitch, yaw) in degrees of rotation matrices, batched; the rule of :func:`rpy_deg_from_matrix`.

    Parameters
    ----------
    m : array_like, shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        roll (W), pitch (P), yaw (R) in degrees per matrix.
    """
    m = np.asarray(m, dtype=float)
    if m.shape[-2:] != (3, 3):
        raise ValueError(f"rotation matrices have shape (..., 3, 3), got {m.shape}")
    r20 = m[..., 2, 0]
    pitch = np.arctan2(-r20, np.hypot(m[..., 0, 0], m[..., 1, 0]))
    roll = np.arctan2(m[..., 2, 1], m[..., 2, 2])
    yaw = np.arctan2(m[..., 1, 0], m[..., 0, 0])
    down, up = r20 > 1.0 - GIMBAL_EPS, r20 < -1.0 + GIMBAL_EPS  # pitch -90, pitch +90
    if np.any(down | up):
        pitch = np.where(down, -np.pi / 2, np.where(up, np.pi / 2, pitch))
        roll = np.where(down | up, 0.0, roll)
        yaw = np.where(down, np.arctan2(-m[..., 1, 2], m[..., 1, 1]),
                       np.where(up, np.arctan2(m[..., 1, 2], m[..., 1, 1]), yaw))
    out = np.degrees(np.stack([roll, pitch, yaw], axis=-1))
    out = np.where(out <= -180.0 + _MINUS_180_TOL, out + 360.0, out)
    return out + 0.0


# --------------------------------------------------------------------------- 4×4 poses

def pose_from_xyzwpr(xyzwpr) -> np.ndarray:
    """4×4 pose(s) from (..., 6) = x, y, z (mm), w, p, r (deg).

    Returns
    -------
    numpy.ndarray, shape (..., 4, 4)
        Rotation :func:`matrix_from_rpy_deg` (w, p, r), translation (x, y, z) mm.
    """
    a = np.asarray(xyzwpr, float)
    t = np.zeros(a.shape[:-1] + (4, 4))
    t[..., :3, :3] = matrix_from_rpy_deg(a[..., 3], a[..., 4], a[..., 5])
    t[..., :3, 3] = a[..., :3]
    t[..., 3, 3] = 1.0
    return t


def xyzwpr_from_pose(t) -> np.ndarray:
    """(..., 6) = x, y, z (mm), w, p, r (deg) of 4×4 pose(s) (..., 4, 4) with translation in mm;
    the angles by :func:`rpy_deg_from_matrices` (the module's gimbal-lock rule)."""
    t = np.asarray(t, float)
    return np.concatenate([t[..., :3, 3] + 0.0, rpy_deg_from_matrices(t[..., :3, :3])], axis=-1)


def pose_from_xyz_rz(x_mm: float, y_mm: float, z_mm: float, rz_deg: float) -> np.ndarray:
    """4×4 pose of a frame translated by (x, y, z) mm and turned by ``rz_deg`` about z
    (a robot's ``base`` in the cell, a block placement)."""
    return pose_from_xyzwpr([x_mm, y_mm, z_mm, 0.0, 0.0, rz_deg])


def inverse_pose(t) -> np.ndarray:
    """Inverse of rigid 4×4 pose(s) (..., 4, 4): rotation transposed, translation −Rᵀ·p (mm)."""
    t = np.asarray(t, float)
    out = np.zeros_like(t)
    rt = np.swapaxes(t[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, t[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def rotation_angle_deg(r_a, r_b) -> np.ndarray:
    """Angle (deg, in [0, 180]) of the rotation taking ``r_a`` to ``r_b`` (..., 3, 3)."""
    rel = np.einsum("...ji,...jk->...ik", np.asarray(r_a, float), np.asarray(r_b, float))
    c = (np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


# --------------------------------------------------------------------------- the tool frame of a torch

def _unit(v, what: str) -> np.ndarray:
    a = np.asarray(v, dtype=float).reshape(3)
    n = float(np.linalg.norm(a))
    if not n > 0.0 or not math.isfinite(n):
        raise ValueError(f"{what} must be a non-zero finite vector, got {a.tolist()}")
    return a / n


def matrix_from_torch(direction, travel) -> np.ndarray:
    """The tool frame of a torch: z along the torch, x along the travel.

    Parameters
    ----------
    direction : array_like, shape (3,)
        Torch direction: the vector from the torch toward the seam (any length > 0).
    travel : array_like, shape (3,)
        Travel direction of the weld at that point (any length > 0).

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        Columns are the tool's x, y, z axes in the frame of the inputs: ``z`` is the
        unit torch direction, ``x`` the unit component of ``travel`` orthogonal to
        ``z``, ``y = z × x``. When ``travel`` is parallel to ``z`` (its orthogonal part
        shorter than 1e-9 of its length) ``x`` is taken from the frame's +X axis
        instead, or from +Y when the torch itself lies along X: deterministic, and the
        seam gets a note from the classifier.
    """
    z = _unit(direction, "torch direction")
    x = _orthogonal_part(travel, z)
    if x is None:
        x = _orthogonal_part((1.0, 0.0, 0.0), z)
        if x is None:
            x = _orthogonal_part((0.0, 1.0, 0.0), z)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


def _orthogonal_part(v, z: np.ndarray) -> np.ndarray | None:
    """Unit part of ``v`` orthogonal to unit ``z``, or None when ``v`` is (nearly) parallel."""
    t = _unit(v, "travel direction")
    x = t - float(np.dot(t, z)) * z
    n = float(np.linalg.norm(x))
    if n < _PARALLEL_TOL:
        return None
    return x / n


def travel_parallel_to_torch(direction, travel) -> bool:
    """True when ``travel`` has no usable component orthogonal to ``direction``.

    Parameters
    ----------
    direction, travel : array_like, shape (3,)
    """
    return _orthogonal_part(travel, _unit(direction, "torch direction")) is None
