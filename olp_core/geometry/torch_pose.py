"""Torch pose from three adjacent edge points: seed 1 (Kim, Hong, Han 2005) eqs. 1–10.

Three adjacent vertices ``p1, p2, p3`` of the workpiece's edges (in the order the CAD
interface lists them) give, for the edge ``p2 → p3``, the torch direction at its start
``p2`` (``u_T1``) and at its end ``p3`` (``u_T2``):

=====  ==========================================================================
eq. 1  ``p_c = (p2 + p3) / 2``
eq. 2  ``p_o = (p1 + p3) / 2``
eq. 3  ``l(pA, pB) = |pA − pB|``
eq. 4  ``u_o = (p_c − p_o) / l(p_o, p_c)``      (= unit(p2 − p1))
eq. 5  ``u_1 = (p_c − p2) / l(p2, p_c)``        (= unit(p3 − p2))
eq. 6  ``u_2 = (p_c − p3) / l(p3, p_c)``        (= unit(p2 − p3))
eq. 7  ``u_T1B = u_1 + u_o``, ``u_T2B = u_2 + u_o``  (tool direction projected on the plate)
eq. 8  case 1: ``u_Ti = R_XYZ(π/4, 0, π) · u_TiB``
eq. 9  case 2: ``u_Ti = R_XYZ(π/4, 0, sign(u_i × u_o)·π/2) · u_TiB``
eq. 10 ``R_Ti = ^W T_O · u_Ti``
=====  ==========================================================================

As in the paper, ``u_TiB`` and ``u_Ti`` are sums of unit vectors and are *not*
normalised (their length is between 0 and 2); :attr:`TorchPose.direction_1` /
:attr:`TorchPose.direction_2` give the unit vectors.

Cases (``t`` = ``thin_mm`` = 20 mm, the plate-thickness limit; ``L`` = ``long_mm`` =
200 mm, the minimum weldable length). The paper's four conditions leave gaps; this
module closes them with one total rule (also tabulated in ``docs/classification.md``):

=================  ===========  ===============  ===========
``l12`` \\ ``l23``   ``≤ t``      ``t < · < L``    ``≥ L``
=================  ===========  ===============  ===========
``≤ t``            3            4                1
``t < · < L``      4            4                4
``≥ L``            1            4                2
=================  ===========  ===============  ===========

- cases 1 and 2 exactly as printed (their bounds are inclusive);
- case 3 (indeterminate, "cannot be welded by the robot") when both legs are at most
  ``t``: the paper's strict ``< 20`` is widened to ``≤ 20`` so that the points where
  exactly 20 mm meets a thin leg (not case 1, not case 4) are flagged, not welded;
- case 4 (normal seam, ``u_T = u_TB``) everywhere else: the special rotations of
  eqs. 8–9 are used only where the paper's conditions hold in full.

``sign(u_i × u_o)`` of eq. 9 is a vector's sign: it is taken as the sign of the
cross product's **z component in {O}**. The points lie on the base plate (the xy
plane of {O}; ``u_TB`` is "projected on a plate"), so the cross product of two edge
directions is parallel to z, and eq. 9's angle is a rotation about z: the sign of
the z component is exactly the turning sense (counter-clockwise seen from +z is +1).
When the z component vanishes (the three points lie in a vertical plane) the sign
of the cross product's largest-magnitude component is used (lowest axis on ties);
when the cross product itself vanishes (collinear points) the sign is 0, as
``sign(0) = 0``, and eq. 9 rotates by 0 about z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from olp_core.geometry.rotations import matrix_from_rxyz

THIN_MM = 20.0
"""Seed 1's plate-thickness limit, mm."""
LONG_MM = 200.0
"""Seed 1's minimum weldable length, mm."""

_COINCIDENT_MM = 1e-9
_SIGN_TOL = 1e-12

CASE_NAMES = {
    1: "convex and available (eq. 8)",
    2: "concave and available (eq. 9)",
    3: "indeterminate, not weldable by the robot",
    4: "normal seam (u_T = u_TB)",
}


@dataclass(frozen=True)
class TorchPose:
    """The result of eqs. 1–9 for one triple ``(p1, p2, p3)``, all in {O}.

    Attributes
    ----------
    p1, p2, p3 : numpy.ndarray, shape (3,)
        The input points, mm.
    p_c, p_o : numpy.ndarray, shape (3,)
        Eqs. 1 and 2, mm.
    l12, l23 : float
        ``l(p1, p2)`` and ``l(p2, p3)`` (eq. 3), mm.
    u_o, u_1, u_2 : numpy.ndarray, shape (3,)
        Unit vectors of eqs. 4–6.
    u_T1B, u_T2B : numpy.ndarray, shape (3,)
        Eq. 7 (not normalised).
    case : int
        1–4 by the total rule of this module (always set).
    u_T1, u_T2 : numpy.ndarray of shape (3,), or None
        The tool direction vectors at ``p2`` and ``p3``: eq. 8 (case 1), eq. 9
        (case 2), ``u_TB`` (case 4), ``None`` for case 3. Not normalised.
    sign_1, sign_2 : int
        ``sign(u_1 × u_o)`` and ``sign(u_2 × u_o)`` as defined above (−1, 0, +1);
        used by eq. 9 only.
    """

    p1: np.ndarray
    p2: np.ndarray
    p3: np.ndarray
    p_c: np.ndarray
    p_o: np.ndarray
    l12: float
    l23: float
    u_o: np.ndarray
    u_1: np.ndarray
    u_2: np.ndarray
    u_T1B: np.ndarray
    u_T2B: np.ndarray
    case: int
    u_T1: np.ndarray | None
    u_T2: np.ndarray | None
    sign_1: int
    sign_2: int

    @property
    def weldable(self) -> bool:
        """False for case 3."""
        return self.case != 3

    @property
    def direction_1(self) -> np.ndarray | None:
        """``u_T1`` normalised (shape (3,)), or None for case 3 or a zero vector."""
        return _unit_or_none(self.u_T1)

    @property
    def direction_2(self) -> np.ndarray | None:
        """``u_T2`` normalised (shape (3,)), or None for case 3 or a zero vector."""
        return _unit_or_none(self.u_T2)


def _unit_or_none(v: np.ndarray | None) -> np.ndarray | None:
    if v is None:
        return None
    n = float(np.linalg.norm(v))
    return None if n < 1e-12 else v / n


def distance_mm(p_a, p_b) -> float:
    """Eq. 3: Euclidean distance between two points (shape (3,), mm), mm."""
    a, b = np.asarray(p_a, dtype=float), np.asarray(p_b, dtype=float)
    return float(math.sqrt(float(np.sum((a - b) ** 2))))


def torch_case_from_lengths(l12: float, l23: float, *, thin_mm: float = THIN_MM,
                            long_mm: float = LONG_MM) -> int:
    """The case (1–4) of a triple from its leg lengths, by the module's total rule.

    Parameters
    ----------
    l12, l23 : float
        ``l(p1, p2)`` and ``l(p2, p3)``, mm.
    thin_mm, long_mm : float
        Plate-thickness limit and minimum weldable length, mm (``thin_mm < long_mm``).
    """
    if not thin_mm < long_mm:
        raise ValueError(f"thin_mm ({thin_mm}) must be smaller than long_mm ({long_mm})")
    thin12, thin23 = l12 <= thin_mm, l23 <= thin_mm
    long12, long23 = l12 >= long_mm, l23 >= long_mm
    if (thin12 and long23) or (long12 and thin23):
        return 1
    if long12 and long23:
        return 2
    if thin12 and thin23:
        return 3
    return 4


def sign_of_cross(a, b) -> int:
    """``sign(a × b)`` as eq. 9 uses it: the sign of the z component of the cross product.

    Falls back to the sign of the largest-magnitude component when the z component is
    zero (within 1e-12), and returns 0 when the cross product vanishes.

    Parameters
    ----------
    a, b : array_like, shape (3,)
        Unit vectors (u_i and u_o).
    """
    c = np.cross(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    if abs(c[2]) > _SIGN_TOL:
        return 1 if c[2] > 0 else -1
    k = int(np.argmax(np.abs(c)))  # argmax returns the lowest index on ties
    if abs(c[k]) <= _SIGN_TOL:
        return 0
    return 1 if c[k] > 0 else -1


def torch_pose_from_points(p1, p2, p3, *, thin_mm: float = THIN_MM, long_mm: float = LONG_MM) -> TorchPose:
    """Eqs. 1–9 for the edge ``p2 → p3`` preceded by the edge ``p1 → p2``.

    Parameters
    ----------
    p1, p2, p3 : array_like, shape (3,)
        Three adjacent vertices in {O}, mm.
    thin_mm : float
        Plate-thickness limit, mm (seed 1: 20).
    long_mm : float
        Minimum weldable length, mm (seed 1: 200).

    Returns
    -------
    TorchPose

    Raises
    ------
    ValueError
        When ``p1 = p2`` or ``p2 = p3`` (within 1e-9 mm): the unit vectors of
        eqs. 4–6 are undefined.
    """
    a, b, c = (np.asarray(p, dtype=float).reshape(3) for p in (p1, p2, p3))
    p_c = (b + c) / 2.0  # eq. 1
    p_o = (a + c) / 2.0  # eq. 2
    l12 = distance_mm(a, b)  # eq. 3
    l23 = distance_mm(b, c)
    if l12 < _COINCIDENT_MM or l23 < _COINCIDENT_MM:
        raise ValueError(
            f"torch pose needs three distinct adjacent points, got {a.tolist()}, {b.tolist()}, {c.tolist()}"
        )
    u_o = (p_c - p_o) / distance_mm(p_o, p_c)  # eq. 4
    u_1 = (p_c - b) / distance_mm(b, p_c)  # eq. 5
    u_2 = (p_c - c) / distance_mm(c, p_c)  # eq. 6
    u_T1B = u_1 + u_o  # eq. 7
    u_T2B = u_2 + u_o
    case = torch_case_from_lengths(l12, l23, thin_mm=thin_mm, long_mm=long_mm)
    s1, s2 = sign_of_cross(u_1, u_o), sign_of_cross(u_2, u_o)
    if case == 1:  # eq. 8
        r = matrix_from_rxyz(math.pi / 4.0, 0.0, math.pi)
        u_T1, u_T2 = r @ u_T1B, r @ u_T2B
    elif case == 2:  # eq. 9
        u_T1 = matrix_from_rxyz(math.pi / 4.0, 0.0, s1 * math.pi / 2.0) @ u_T1B
        u_T2 = matrix_from_rxyz(math.pi / 4.0, 0.0, s2 * math.pi / 2.0) @ u_T2B
    elif case == 4:
        u_T1, u_T2 = u_T1B.copy(), u_T2B.copy()
    else:  # case 3: indeterminate
        u_T1 = u_T2 = None
    return TorchPose(a, b, c, p_c, p_o, l12, l23, u_o, u_1, u_2, u_T1B, u_T2B, case, u_T1, u_T2, s1, s2)


def world_torch_vectors(pose: TorchPose, T_wo) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Eq. 10: ``R_Ti = ^W T_O · u_Ti``, the tool direction vectors in {W}.

    ``u_Ti`` are directions, so only the rotation part of ``^W T_O`` acts on them
    (homogeneous coordinate 0). Lengths are kept (not normalised), as in eqs. 8–9.

    Parameters
    ----------
    pose : TorchPose
    T_wo : array_like, shape (4, 4)
        ``^W T_O`` of eq. 13 (mm).

    Returns
    -------
    tuple
        ``(R_T1, R_T2)``, each shape (3,) or None (case 3).
    """
    R = np.asarray(T_wo, dtype=float)[:3, :3]
    return (None if pose.u_T1 is None else R @ pose.u_T1, None if pose.u_T2 is None else R @ pose.u_T2)
