"""Rotation matrices of seed 1 (Kim, Hong, Han 2005) and the tool frame of a torch.

Conventions
-----------
``R_XYZ(γ, β, α)`` is the fixed-axis X-Y-Z rotation printed under seed 1's eq. 9::

    R_XYZ(γ, β, α) = Rz(α) · Ry(β) · Rx(γ)

      | cα cβ   cα sβ sγ − sα cγ   cα sβ cγ + sα sγ |
    = | sα cβ   sα sβ sγ + cα cγ   sα sβ cγ − cα sγ |
      | −sβ     cβ sγ              cβ cγ            |

The same matrix with angles in degrees is the (roll, pitch, yaw) of a teaching point:
roll = γ (about X), pitch = β (about Y), yaw = α (about Z), all about the fixed axes
of the reference frame.

Gimbal lock (pitch = ±90°, i.e. ``|r31| = 1``): roll and yaw then rotate about the same
axis and only ``roll − yaw`` (pitch = +90°) or ``roll + yaw`` (pitch = −90°) is defined.
:func:`rpy_deg_from_matrix` then returns yaw = 0 and puts the whole rotation in roll,
so the result is unique and :func:`matrix_from_rpy_deg` reproduces the matrix.
"""

from __future__ import annotations

import math

import numpy as np

GIMBAL_TOL = 1e-9
"""``cos(pitch)`` below which :func:`rpy_deg_from_matrix` treats the matrix as gimbal-locked."""

_PARALLEL_TOL = 1e-9


def matrix_from_rxyz(gamma: float, beta: float, alpha: float) -> np.ndarray:
    """Seed 1's ``R_XYZ(γ, β, α)`` = Rz(α)·Ry(β)·Rx(γ), entry by entry as printed.

    Parameters
    ----------
    gamma, beta, alpha : float
        Rotations about the fixed X, Y and Z axes, radians.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The rotation matrix.
    """
    cg, sg = math.cos(gamma), math.sin(gamma)
    cb, sb = math.cos(beta), math.sin(beta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
            [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
            [-sb, cb * sg, cb * cg],
        ],
        dtype=float,
    )


def matrix_from_rpy_deg(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """The rotation of a teaching point: ``R_XYZ(roll, pitch, yaw)`` with angles in degrees.

    Parameters
    ----------
    roll, pitch, yaw : float
        Fixed-axis rotations about X, Y, Z, degrees.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    return matrix_from_rxyz(math.radians(roll), math.radians(pitch), math.radians(yaw))


def _clean_deg(a: float) -> float:
    """Angle in (−180, 180] degrees without negative zero."""
    if a <= -180.0:
        a += 360.0
    elif a > 180.0:
        a -= 360.0
    return a + 0.0


def rpy_deg_from_matrix(R) -> tuple[float, float, float]:
    """(roll, pitch, yaw) in degrees of a rotation matrix, ``R = R_XYZ(roll, pitch, yaw)``.

    Parameters
    ----------
    R : array_like, shape (3, 3)
        A rotation matrix (orthonormal, det = +1).

    Returns
    -------
    tuple of float
        roll and yaw in (−180, 180], pitch in [−90, 90], degrees. At gimbal lock
        (``cos(pitch) < GIMBAL_TOL``) pitch is exactly ±90, yaw is 0 and roll carries
        the remaining rotation.
    """
    m = np.asarray(R, dtype=float)
    if m.shape != (3, 3):
        raise ValueError(f"a rotation matrix has shape (3, 3), got {m.shape}")
    cb = math.hypot(m[0, 0], m[1, 0])
    if cb >= GIMBAL_TOL:
        pitch = math.atan2(-m[2, 0], cb)
        yaw = math.atan2(m[1, 0], m[0, 0])
        roll = math.atan2(m[2, 1], m[2, 2])
        return (_clean_deg(math.degrees(roll)), math.degrees(pitch) + 0.0, _clean_deg(math.degrees(yaw)))
    if m[2, 0] < 0.0:  # sin(pitch) = +1: r12 = sin(roll - yaw), r22 = cos(roll - yaw)
        return (_clean_deg(math.degrees(math.atan2(m[0, 1], m[1, 1]))), 90.0, 0.0)
    # sin(pitch) = -1: r12 = -sin(roll + yaw), r22 = cos(roll + yaw)
    return (_clean_deg(math.degrees(math.atan2(-m[0, 1], m[1, 1]))), -90.0, 0.0)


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
