"""Circular arcs through three points (mm)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Arc:
    """A circular arc from ``start`` through ``mid`` to ``end``.

    ``center`` and ``radius_mm`` in mm, ``normal`` is the unit normal of the arc's plane
    oriented so that the arc runs counter-clockwise about it, ``sweep_rad`` is the
    angle swept from start to end (0 < sweep < 2π).
    """

    start: np.ndarray
    mid: np.ndarray
    end: np.ndarray
    center: np.ndarray
    radius_mm: float
    normal: np.ndarray
    sweep_rad: float

    @property
    def length_mm(self) -> float:
        return float(self.radius_mm * self.sweep_rad)

    def point_at(self, s: float) -> np.ndarray:
        """Point at fraction ``s`` in [0, 1] of the sweep, mm."""
        u = self.start - self.center
        v = np.cross(self.normal, u)
        a = s * self.sweep_rad
        return self.center + np.cos(a) * u + np.sin(a) * v

    def tangent_at(self, s: float) -> np.ndarray:
        """Unit tangent in the direction of travel at fraction ``s``."""
        p = self.point_at(s) - self.center
        t = np.cross(self.normal, p)
        return t / np.linalg.norm(t)


class DegenerateArcError(ValueError):
    """The three points are collinear or coincide: no circle passes through them."""


def arc_through_points(start, mid, end, *, tol_mm: float = 1e-6) -> Arc:
    """The circular arc from ``start`` through ``mid`` to ``end`` (each shape (3,), mm).

    Raises :class:`DegenerateArcError` when the points are collinear within ``tol_mm``.
    """
    a, b, c = (np.asarray(p, dtype=float) for p in (start, mid, end))
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    nn = float(np.dot(n, n))
    if nn <= (tol_mm * max(np.linalg.norm(ab), np.linalg.norm(ac), 1.0)) ** 2:
        raise DegenerateArcError(f"points {a.tolist()}, {b.tolist()}, {c.tolist()} are collinear")
    # circumcentre of triangle abc
    center = a + (np.dot(ac, ac) * np.cross(n, ab) + np.dot(ab, ab) * np.cross(ac, n)) / (2.0 * nn)
    radius = float(np.linalg.norm(a - center))
    normal = n / np.sqrt(nn)  # a -> b -> c is counter-clockwise about n
    u, w = a - center, c - center
    sweep = float(np.arctan2(np.dot(np.cross(u, w), normal), np.dot(u, w)))
    if sweep <= 0.0:
        sweep += 2.0 * np.pi
    return Arc(a, b, c, center, radius, normal, sweep)
