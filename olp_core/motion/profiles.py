"""Trapezoidal velocity profiles and move times (pure numpy, vectorised).

A move of distance D with top speed v and acceleration a accelerates for v/a, cruises,
and brakes for v/a: ``T = D/v + v/a`` when ``D ≥ v²/a`` (trapezoid), otherwise it never
reaches v and ``T = 2·sqrt(D/a)`` (triangle, peak speed sqrt(D·a)).

A synchronised joint move runs every joint along the straight joint-space line
``q(t) = q0 + (q1 − q0)·s(t)`` with one normalised profile s: 0 → 1. Its rate and
acceleration bounds are ``V = min_j vmax_j/|Δq_j|`` and ``A = min_j amax_j/|Δq_j|``, so
every joint stays inside its limits and all finish together; the slowest joint
dictates the time (``T ≥ max_j T_j``, equal when one joint limits both V and A).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def trapezoid_time_s(distance, vmax, amax) -> np.ndarray:
    """Time (s) of the fastest rest-to-rest trapezoid over ``distance`` (any unit) with
    top speed ``vmax`` (unit/s) and acceleration ``amax`` (unit/s²); broadcasts."""
    d = np.abs(np.asarray(distance, float))
    v = np.asarray(vmax, float)
    a = np.asarray(amax, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        full = d >= v * v / a
        t = np.where(full, d / v + v / a, 2.0 * np.sqrt(d / a))
    return np.where(d == 0.0, 0.0, t)


@dataclass(frozen=True)
class Trapezoid:
    """Normalised profile s(t): 0 → 1 with peak rate ``v`` (1/s) and acceleration ``a``
    (1/s²); ``t_acc`` is the acceleration (= braking) time, ``duration`` the total, s."""

    v: float
    a: float
    t_acc: float
    duration: float

    @classmethod
    def fastest(cls, v_max: float, a_max: float) -> "Trapezoid":
        """The fastest 0 → 1 profile with rate ≤ ``v_max`` and acceleration ≤ ``a_max``."""
        if not np.isfinite(v_max) and not np.isfinite(a_max):
            return cls(0.0, 0.0, 0.0, 0.0)  # zero-length move
        if not (v_max > 0 and a_max > 0):
            raise ValueError(f"profile bounds must be positive (v={v_max}, a={a_max})")
        v_max, a_max = min(v_max, 1e12), min(a_max, 1e12)
        if 1.0 >= v_max * v_max / a_max:
            t_acc = v_max / a_max
            return cls(v_max, a_max, t_acc, 1.0 / v_max + t_acc)
        v = float(np.sqrt(a_max))
        t_acc = v / a_max
        return cls(v, a_max, t_acc, 2.0 * t_acc)

    def s(self, t) -> np.ndarray:
        """Path parameter at times ``t`` (s), clipped to [0, 1]."""
        t = np.clip(np.asarray(t, float), 0.0, self.duration)
        if self.duration == 0.0:
            return np.ones_like(t)
        a, v, ta, T = self.a, self.v, self.t_acc, self.duration
        s_acc = 0.5 * a * ta * ta
        out = np.where(t < ta, 0.5 * a * t * t,
                       np.where(t <= T - ta, s_acc + v * (t - ta), 1.0 - 0.5 * a * (T - t) ** 2))
        return np.clip(out, 0.0, 1.0)

    def ds(self, t) -> np.ndarray:
        """Rate ds/dt (1/s) at times ``t``."""
        t = np.clip(np.asarray(t, float), 0.0, self.duration)
        a, v, ta, T = self.a, self.v, self.t_acc, self.duration
        return np.where(t < ta, a * t, np.where(t <= T - ta, v, a * (T - t)))


def sync_bounds(dq, vmax, amax) -> tuple[np.ndarray, np.ndarray]:
    """Rate and acceleration bounds (1/s, 1/s²) of the normalised profile of joint moves
    ``dq`` (..., n); infinite for a zero move."""
    d = np.abs(np.asarray(dq, float))
    with np.errstate(divide="ignore"):
        v = np.min(np.where(d > 0, np.asarray(vmax, float) / d, np.inf), axis=-1)
        a = np.min(np.where(d > 0, np.asarray(amax, float) / d, np.inf), axis=-1)
    return v, a


def sync_profile(dq, vmax, amax) -> Trapezoid:
    """The normalised profile of a synchronised joint move ``dq`` (n,)."""
    v, a = sync_bounds(dq, vmax, amax)
    return Trapezoid.fastest(float(v), float(a))


def move_time_s(q0, q1, model, speed_pct: float = 100.0) -> np.ndarray:
    """Time (s) of synchronised joint moves from ``q0`` to ``q1`` (..., n), broadcast.

    ``model`` is a :class:`~olp_core.robots.RobotModel` (its ``max_speed_deg_s`` and
    ``max_accel_deg_s2``) or anything with ``vmax``/``amax`` arrays (a
    :class:`~olp_core.kinematics.chain.Kinematics`). Joint values in the model's
    controller convention (deg, mm). ``speed_pct`` scales the speeds (FANUC ``J … 50%``),
    not the accelerations. Pure numpy: ~1 µs per pair for large batches.
    """
    vmax = np.asarray(getattr(model, "vmax", None) if hasattr(model, "vmax") else model.max_speed_deg_s, float)
    amax = np.asarray(getattr(model, "amax", None) if hasattr(model, "amax") else model.max_accel_deg_s2, float)
    vmax = vmax * (speed_pct / 100.0)
    d = np.abs(np.asarray(q1, float) - np.asarray(q0, float))
    v, a = sync_bounds(d, vmax, amax)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(1.0 >= v * v / a, 1.0 / v + v / a, 2.0 / np.sqrt(a))
    return np.where(np.isfinite(v), t, 0.0)
