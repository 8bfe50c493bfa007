"""The rig's work surface: a flat or curved (cylindrical) panel on a floor, and seed 2's
dot sheet (Fig. 6: 10 × 13 dots of 2 mm diameter) laid on it.

Panel coordinates (s, t) mm: s across the panel (the direction a curved panel bends in),
t along it; the panel's centre ``centre_mm`` is at s = t = 0, its axes are the rig's x (s)
and y (t), its outward normal there the rig's +z. A curved panel is a convex cylinder of
radius ``radius_mm`` about an axis along t: the point (s, t) lies at arc length s.
Beyond the panel's edges a ray meets the floor (z = ``floor_z_mm``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Panel:
    kind: str  # "plane" or "curved"
    centre_mm: tuple[float, float, float]
    half_s_mm: float
    half_t_mm: float
    radius_mm: float = 600.0
    floor_z_mm: float = -450.0

    def point(self, s, t) -> np.ndarray:
        """Rig points (k, 3) mm of panel coordinates s, t (mm)."""
        s, t = np.atleast_1d(np.asarray(s, float)), np.atleast_1d(np.asarray(t, float))
        c = np.asarray(self.centre_mm)
        if self.kind == "plane":
            return c + np.column_stack([s, t, np.zeros_like(s)])
        r = self.radius_mm
        return c + np.column_stack([r * np.sin(s / r), t, r * np.cos(s / r) - r])

    def normal(self, s, t) -> np.ndarray:
        """Outward unit normals (k, 3) at panel coordinates s, t."""
        s = np.atleast_1d(np.asarray(s, float))
        if self.kind == "plane":
            return np.tile([0.0, 0.0, 1.0], (len(s), 1))
        a = s / self.radius_mm
        return np.column_stack([np.sin(a), np.zeros_like(a), np.cos(a)])

    def outline(self, inset_mm: float = 0.0, per_edge: int = 12) -> np.ndarray:
        """The panel's boundary, ``inset_mm`` inside its edges, as a closed polyline (k, 3)."""
        hs, ht = self.half_s_mm - inset_mm, self.half_t_mm - inset_mm
        u = np.linspace(-1.0, 1.0, per_edge, endpoint=False)
        s = np.concatenate([hs * u, np.full(per_edge, hs), -hs * u, np.full(per_edge, -hs)])
        t = np.concatenate([np.full(per_edge, -ht), ht * u, np.full(per_edge, ht), -ht * u])
        return self.point(s, t)

    def hit(self, origin_mm, direction) -> tuple[np.ndarray, np.ndarray]:
        """Where rays (origin (3,), directions (k, 3)) first meet the panel, else the floor:
        points (k, 3) mm and whether each is on the panel."""
        o = np.asarray(origin_mm, float)
        d = np.asarray(direction, float).reshape(-1, 3)
        d = d / np.linalg.norm(d, axis=1, keepdims=True)
        c = np.asarray(self.centre_mm)
        rel = o - c
        if self.kind == "plane":
            lam = -rel[2] / np.where(np.abs(d[:, 2]) > 1e-12, d[:, 2], np.nan)
        else:  # cylinder about the axis (s = 0 direction t) through c − R·z, in the x–z plane
            r = self.radius_mm
            ox, oz = rel[0], rel[2] + r
            a = d[:, 0] ** 2 + d[:, 2] ** 2
            b = 2 * (ox * d[:, 0] + oz * d[:, 2])
            cc = ox * ox + oz * oz - r * r
            disc = b * b - 4 * a * cc
            lam = np.where(disc >= 0, (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a), np.nan)
        p = o + lam[:, None] * d
        s, t = self.coordinates(p)
        on = np.isfinite(lam) & (lam > 0) & (np.abs(s) <= self.half_s_mm) & (np.abs(t) <= self.half_t_mm)
        lam_f = (self.floor_z_mm - o[2]) / np.where(np.abs(d[:, 2]) > 1e-12, d[:, 2], np.nan)
        floor = o + lam_f[:, None] * d
        return np.where(on[:, None], p, floor), on

    def coordinates(self, points_mm) -> tuple[np.ndarray, np.ndarray]:
        """Panel coordinates (s, t) of rig points on the panel's surface."""
        rel = np.asarray(points_mm, float).reshape(-1, 3) - np.asarray(self.centre_mm)
        if self.kind == "plane":
            return rel[:, 0], rel[:, 1]
        r = self.radius_mm
        return r * np.arctan2(rel[:, 0], rel[:, 2] + r), rel[:, 1]


@dataclass(frozen=True)
class DotSheet:
    """Seed 2's Fig. 6 sheet: ``rows`` × ``columns`` dots, ``pitch_mm`` apart, centred on
    the panel, numbered 1… row by row (the figure's own numbering is not legible in the
    text we have; this order is the "user order" of the report)."""

    rows: int = 10
    columns: int = 13
    pitch_mm: float = 20.0
    diameter_mm: float = 2.0

    def panel_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """(s, t) mm of dots 1..n, in their numbering order."""
        j, i = np.meshgrid(np.arange(self.columns), np.arange(self.rows))
        s = (j.ravel() - (self.columns - 1) / 2) * self.pitch_mm
        t = (i.ravel() - (self.rows - 1) / 2) * self.pitch_mm
        return s.astype(float), t.astype(float)
