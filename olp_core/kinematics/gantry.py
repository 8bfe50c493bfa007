"""Where the gantry puts a hanging robot for a teaching point (seed 1: {B} "whose position
will be determined by the movement of the gantry").

The rule, per teaching point p (TCP position in {W}, mm) of a seam with torch direction u:

1. **Heading** r (the gantry's rotary axis) = the azimuth of the point's horizontal torch
   component, ``atan2(u_y, u_x)``: the arm's J1 = 0 direction then points where the torch
   points, so the wrist works in front of the arm. When the torch is nearly vertical
   (horizontal component below ``vertical_below`` of its length) the previous heading is
   kept (the home's at the start). Of the headings r + k·360° inside the axis range, the
   one nearest the previous heading is taken, so the head never spins needlessly. On a
   straight seam the torch, hence the heading, is constant; around a hole or scallop the
   rotary axis follows the torch (otherwise the wrist would pass through J5 = 0).
2. **Position**: the mount point goes ``standoff_mm`` behind p along the heading and
   ``height_mm`` above it: ``(x, y) = p_xy − standoff·(cos r, sin r)``, ``z = p_z + height``.
3. **Clamp** x to the robot's zone ∩ the gantry's X span, y and z to the gantry spans and
   r to the rotation range (all from the job's ``cell.gantry``) and the model's own limits.
   When clamped, the arm makes up the difference (or the point is reported unreachable).

**Per seam** (:meth:`GantryRule.seam_station`): a gantry should not move while the arc
burns when the arm can reach the whole seam from one station. The seam's station is the
rule above applied once: heading from the seam's *mean* torch direction (rule 1), the
mount behind and above the middle of the seam's bounding box (rule 2). A seam the arm
cannot follow from it is welded with the gantry *tracking* the TCP at that fixed heading
(rule 2 per point, the heading never jumps along the seam).

**Bridges**: each robot of the DSME model hangs from its own bridge (its own X axis) on
shared rails, so two robots' bridges must never meet. ``zone_margin_mm`` (half the
widest part that rides the rails along X: bridge and carriage) keeps the mount's X that
far inside the robot's zone; neighbouring zones then keep the bridges apart, while the
arms may still reach across a zone border (robot–robot contacts there are real and are
checked).

The defaults (standoff 1000 mm, height 1500 mm) put the DSME arm near the middle of its
workspace for 45° fillet, vertical-seam and down-hand torch poses (all 64 test poses of
``docs/robots.md`` reachable, singularity measure ≥ 0.09).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from olp_core.domain import Cell, RobotMount
    from olp_core.kinematics.chain import Kinematics


@dataclass(frozen=True)
class GantryRule:
    """Gantry axis ranges (mm, mm, mm, deg) and the station rule's parameters."""

    x_mm: tuple[float, float]
    y_mm: tuple[float, float]
    z_mm: tuple[float, float]
    r_deg: tuple[float, float]
    standoff_mm: float = 1000.0
    height_mm: float = 1500.0
    vertical_below: float = 0.25
    zone_margin_mm: float = 0.0

    @classmethod
    def for_robot(cls, kin: "Kinematics", mount: "RobotMount | None" = None, cell: "Cell | None" = None,
                  **params: float) -> "GantryRule":
        """The rule for a gantry robot: the model's limits of its first four joints,
        narrowed to ``cell.gantry``'s spans and the mount's ``zone``."""
        lo, hi = kin.lower[:4].copy(), kin.upper[:4].copy()
        g = cell.gantry if cell is not None else None
        spans = []
        if g is not None:
            spans = [g.span_x_mm, g.span_y_mm, g.span_z_mm, g.rotation_deg]
            for i, (a, b) in enumerate(spans):
                lo[i], hi[i] = max(lo[i], a), min(hi[i], b)
        if mount is not None and mount.zone is not None:
            margin = float(params.get("zone_margin_mm", 0.0))
            lo[0], hi[0] = max(lo[0], mount.zone.x_min_mm + margin), min(hi[0], mount.zone.x_max_mm - margin)
        for i in range(4):
            if lo[i] > hi[i]:
                from olp_core.errors import UserInputError

                raise UserInputError(f"gantry axis {kin.robot.joint_names[i]}: the cell's range and the model's "
                                     f"limits do not overlap ({lo[i]:g} > {hi[i]:g})")
        return cls((lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2]), (lo[3], hi[3]), **params)

    @property
    def lower(self) -> np.ndarray:
        return np.array([self.x_mm[0], self.y_mm[0], self.z_mm[0], self.r_deg[0]])

    @property
    def upper(self) -> np.ndarray:
        return np.array([self.x_mm[1], self.y_mm[1], self.z_mm[1], self.r_deg[1]])

    def heading_deg(self, torch_dir, previous_deg: float = 0.0) -> float:
        """The heading (deg) for a seam whose torch direction is ``torch_dir`` (3,) or the
        mean of (K, 3); see the module's rule 1."""
        u = np.asarray(torch_dir, float).reshape(-1, 3).mean(axis=0)
        norm = float(np.linalg.norm(u))
        lo, hi = self.r_deg
        if norm == 0.0 or math.hypot(u[0], u[1]) < self.vertical_below * norm:
            base = previous_deg
        else:
            base = math.degrees(math.atan2(u[1], u[0]))
        ks = np.arange(-3, 4)
        cands = base + 360.0 * ks
        inside = cands[(cands >= lo) & (cands <= hi)]
        if len(inside) == 0:
            return float(min(max(base, lo), hi))
        return float(inside[np.argmin(np.abs(inside - previous_deg))])

    def headings_for_poses(self, t_mm, previous_deg: float = 0.0) -> np.ndarray:
        """Headings (K,) in deg for TCP poses (K, 4, 4): each pose's own torch (tool z)
        azimuth by rule 1, continued from ``previous_deg`` without jumps of 360°, so the
        rotary axis follows the torch around curved seams (holes, scallops)."""
        t = np.asarray(t_mm, float).reshape(-1, 4, 4)
        u = t[:, :3, 2]
        horiz = np.hypot(u[:, 0], u[:, 1])
        az = np.degrees(np.arctan2(u[:, 1], u[:, 0]))
        valid = horiz >= self.vertical_below * np.linalg.norm(u, axis=1)
        idx = np.maximum.accumulate(np.where(valid, np.arange(len(t)), -1)) if len(t) else np.zeros(0, int)
        filled = np.where(idx >= 0, az[np.maximum(idx, 0)], float(previous_deg))
        lo, hi = self.r_deg
        out = np.unwrap(np.concatenate([[float(previous_deg)], filled]), period=360.0)[1:]
        if len(out) and (out.max() > hi or out.min() < lo):  # shift by whole turns into range when possible
            for k in (-1.0, 1.0, -2.0, 2.0):
                if out.max() + 360.0 * k <= hi and out.min() + 360.0 * k >= lo:
                    out = out + 360.0 * k
                    break
        return np.clip(out, lo, hi)

    def seam_station(self, positions_mm, torches, previous_deg: float = 0.0) -> np.ndarray:
        """The gantry station (4,) = x, y, z mm, r deg for a whole seam.

        Parameters
        ----------
        positions_mm : (K, 3) the seam's TCP positions (weld points), mm, root frame.
        torches : (K, 3) torch directions (tool z axes) at those points.
        previous_deg : the heading so far (kept when the mean torch is near vertical).

        Returns the station rule of the mean torch's heading at the middle of the
        positions' bounding box, clamped to the ranges.
        """
        p = np.asarray(positions_mm, float).reshape(-1, 3)
        mid = 0.5 * (p.min(axis=0) + p.max(axis=0))
        return self.station(mid, self.heading_deg(torches, previous_deg))[0]

    def station(self, p_mm, heading_deg) -> np.ndarray:
        """Gantry joint values (K, 4) = x, y, z mm, r deg for TCP positions ``p_mm`` (K, 3)
        and headings (K,) or a scalar, clamped to the ranges."""
        p = np.asarray(p_mm, float).reshape(-1, 3)
        r = np.broadcast_to(np.asarray(heading_deg, float), (len(p),))
        rad = np.radians(r)
        g = np.stack([p[:, 0] - self.standoff_mm * np.cos(rad), p[:, 1] - self.standoff_mm * np.sin(rad),
                      p[:, 2] + self.height_mm, r], axis=1)
        return np.clip(g, self.lower, self.upper)
