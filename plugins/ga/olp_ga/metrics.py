"""Travel-cost matrices between task endpoints (the sequencing metrics).

Units: Cartesian positions in mm give costs in mm; joint configurations in degrees
give costs in degrees; ``time`` gives seconds.

- ``euclidean``: straight-line travel between points (seed 1 §5.2, seed 2 eq. 4), mm.
- ``l1``: seed 2 eq. 5, the sum over joints of ``|Δθ_j|``, degrees.
- ``l2``: the Euclidean joint distance ``sqrt(Σ Δθ_j²)``, degrees.
- ``max``: the largest single joint move ``max_j |Δθ_j|``, degrees (Chebyshev).
- ``time``: the time of a synchronised joint-interpolated move, where each joint
  follows a trapezoidal (or, for short moves, triangular) speed profile with its
  maximum speed ``v_j`` (deg/s) and acceleration ``a_j`` (deg/s²), and the move lasts
  as long as its slowest joint, seconds.
- region term of seed 2 eq. 6: ``λ (μ_a − μ_b)²`` added to any metric.
"""

from __future__ import annotations

import numpy as np

METRICS = ("euclidean", "l1", "l2", "max", "time")
JOINT_METRICS = ("l1", "l2", "max", "time")
UNITS = {"euclidean": "mm", "l1": "deg", "l2": "deg", "max": "deg", "time": "s"}


def euclidean_matrix(points_mm) -> np.ndarray:
    """Pairwise straight-line distances.

    Parameters
    ----------
    points_mm : array_like, shape (n, d)
        Positions in mm (d = 2 or 3).

    Returns
    -------
    numpy.ndarray, shape (n, n)
        Distances in mm.
    """
    p = np.asarray(points_mm, dtype=float)
    diff = p[:, None, :] - p[None, :, :]
    return np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))


def joint_l1_matrix(joints_deg) -> np.ndarray:
    """Seed 2 eq. 5 between every pair of configurations: ``Σ_j |θ_aj − θ_bj|``.

    Parameters
    ----------
    joints_deg : array_like, shape (n, m)
        Joint configurations in degrees.

    Returns
    -------
    numpy.ndarray, shape (n, n)
        Joint displacement in degrees.
    """
    q = np.asarray(joints_deg, dtype=float)
    return np.abs(q[:, None, :] - q[None, :, :]).sum(axis=2)


def joint_l2_matrix(joints_deg) -> np.ndarray:
    """Euclidean joint distance ``sqrt(Σ_j Δθ_j²)``, degrees; shape (n, n)."""
    return euclidean_matrix(joints_deg)


def joint_max_matrix(joints_deg) -> np.ndarray:
    """Largest joint move ``max_j |Δθ_j|``, degrees; shape (n, n)."""
    q = np.asarray(joints_deg, dtype=float)
    return np.abs(q[:, None, :] - q[None, :, :]).max(axis=2)


def joint_move_time_s(delta_deg, max_speed_deg_s, max_accel_deg_s2) -> np.ndarray:
    """Time of one joint's point-to-point move from rest to rest.

    Trapezoidal profile when the move is long enough to reach ``v`` (``|Δ| ≥ v²/a``):
    ``t = |Δ|/v + v/a``; otherwise triangular: ``t = 2 sqrt(|Δ|/a)``.

    Parameters
    ----------
    delta_deg : array_like, shape (..., m)
        Joint moves in degrees.
    max_speed_deg_s, max_accel_deg_s2 : array_like, shape (m,)
        Per-joint maximum speed (deg/s) and acceleration (deg/s²), all > 0.

    Returns
    -------
    numpy.ndarray, shape (..., m)
        Seconds per joint.
    """
    d = np.abs(np.asarray(delta_deg, dtype=float))
    v = np.asarray(max_speed_deg_s, dtype=float)
    a = np.asarray(max_accel_deg_s2, dtype=float)
    trapezoid = d / v + v / a
    triangle = 2.0 * np.sqrt(d / a)
    return np.where(d >= v * v / a, trapezoid, triangle)


def joint_time_matrix(joints_deg, max_speed_deg_s, max_accel_deg_s2) -> np.ndarray:
    """Synchronised joint-interpolated move time between configurations.

    The move lasts as long as its slowest joint (each joint from
    :func:`joint_move_time_s`).

    Returns
    -------
    numpy.ndarray, shape (n, n)
        Seconds; zero on the diagonal.
    """
    q = np.asarray(joints_deg, dtype=float)
    t = joint_move_time_s(q[:, None, :] - q[None, :, :], max_speed_deg_s, max_accel_deg_s2).max(axis=2)
    np.fill_diagonal(t, 0.0)
    return t


def region_term_matrix(region_mu, weight_lambda: float) -> np.ndarray:
    """Seed 2 eq. 6's region term ``λ (μ_a − μ_b)²`` for every pair; shape (n, n)."""
    mu = np.asarray(region_mu, dtype=float)
    return float(weight_lambda) * (mu[:, None] - mu[None, :]) ** 2


def cost_matrix(metric: str, coords, *, max_speed_deg_s=None, max_accel_deg_s2=None,
                region_mu=None, weight_lambda: float = 0.0) -> np.ndarray:
    """The cost matrix of ``metric`` between rows of ``coords`` (mm or degrees).

    Parameters
    ----------
    metric : {"euclidean", "l1", "l2", "max", "time"}
    coords : array_like, shape (n, d)
        Positions (mm) for ``euclidean``, joint configurations (degrees) otherwise.
    max_speed_deg_s, max_accel_deg_s2 : array_like, shape (d,), optional
        Needed by ``time``.
    region_mu : array_like, shape (n,), optional
        Region value μ per row (eq. 6); with ``weight_lambda`` λ.

    Returns
    -------
    numpy.ndarray, shape (n, n)
        Symmetric, zero diagonal, in the metric's unit (:data:`UNITS`).
    """
    if metric == "euclidean":
        c = euclidean_matrix(coords)
    elif metric == "l1":
        c = joint_l1_matrix(coords)
    elif metric == "l2":
        c = joint_l2_matrix(coords)
    elif metric == "max":
        c = joint_max_matrix(coords)
    elif metric == "time":
        if max_speed_deg_s is None or max_accel_deg_s2 is None:
            raise ValueError("metric time needs the joints' maximum speeds and accelerations")
        c = joint_time_matrix(coords, max_speed_deg_s, max_accel_deg_s2)
    else:
        raise ValueError(f"unknown metric {metric!r}; expected one of {', '.join(METRICS)}")
    if region_mu is not None and weight_lambda:
        c = c + region_term_matrix(region_mu, weight_lambda)
    return c
