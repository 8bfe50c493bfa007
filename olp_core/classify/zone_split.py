"""Seams that cross a border between two robots' zones, split there into two passes.

Robots on one gantry weld in their own zones along X (seed 1 §5.1): the gantry's X stays
inside the robot's zone, so a long seam that runs from one zone into the next (a
longitudinal through several frames) can be reached whole by neither robot. Such a seam
is split where it crosses the border: each part goes to the robot of its zone and the two
passes meet at the border (the weld's length is the sum of its parts; the manual list and
the robot-welded share count each part).

Only straight paths (every segment a line) are split; a part reaching less than
``min_part_mm`` along X beyond the border is not made (a seam that only grazes the border,
e.g. a transverse seam beside a frame at the border, stays whole and goes to the zone of
its middle).
A part's id is the seam's id and ``/1``, ``/2``… in path order; its joint, position,
conditions and the attitude of every kept point are the seam's; the split point gets the
attitude interpolated between its neighbours (the one the robot would have there), and
the approach/retreat at the split keep the seam's stand-off along its torch axis.

Units: mm, {W}.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from olp_core.geometry.rotations import matrix_from_rpy_deg, rpy_deg_from_matrix

if TYPE_CHECKING:
    from olp_core.domain import Cell, Seam
    from olp_core.domain.seam import TeachingPoint


def zone_borders_mm(cell: "Cell") -> list[float]:
    """The X of every border between two neighbouring zones of ``cell`` (mm, ascending)."""
    zones = sorted((r.zone.x_min_mm, r.zone.x_max_mm) for r in cell.robots if r.zone is not None)
    return [hi for (_, hi), (lo, _) in zip(zones, zones[1:]) if abs(hi - lo) < 1e-6]


def _between(a: "TeachingPoint", b: "TeachingPoint", s: float) -> "TeachingPoint":
    from olp_core.motion.moves import rotation_between

    r = rotation_between(matrix_from_rpy_deg(*a.rpy_deg), matrix_from_rpy_deg(*b.rpy_deg), s)
    p = (1.0 - s) * np.asarray(a.position, float) + s * np.asarray(b.position, float)
    return a.model_copy(update={"role": "end", "position": tuple(round(float(x), 3) + 0.0 for x in p),
                                "rpy_deg": tuple(round(float(x), 3) + 0.0 for x in rpy_deg_from_matrix(r))})


def _stand_off(edge: "TeachingPoint", weld: "TeachingPoint", mm: float, role: str) -> "TeachingPoint":
    z = matrix_from_rpy_deg(*weld.rpy_deg)[:, 2]
    p = np.asarray(weld.position, float) - mm * z
    return edge.model_copy(update={"role": role, "position": tuple(round(float(x), 3) + 0.0 for x in p),
                                   "rpy_deg": weld.rpy_deg})


def _cut(points: list["TeachingPoint"], border: float) -> tuple[list, list] | None:
    """The polyline cut where it crosses X = ``border`` (the first crossing), or None."""
    for i in range(len(points) - 1):
        xa, xb = points[i].position[0], points[i + 1].position[0]
        if (xa - border) * (xb - border) < 0.0:
            s = (border - xa) / (xb - xa)
            mid = _between(points[i], points[i + 1], s)
            first = [*points[: i + 1], mid]
            second = [mid.model_copy(update={"role": "start"}), *points[i + 1:]]
            return first, second
    return None


def _length(points: list["TeachingPoint"]) -> float:
    return sum(math.dist(a.position, b.position) for a, b in zip(points, points[1:]))


def _x_extent(points: list["TeachingPoint"]) -> float:
    xs = [p.position[0] for p in points]
    return max(xs) - min(xs)


def _roles(points: list["TeachingPoint"]) -> list["TeachingPoint"]:
    n = len(points)
    return [p.model_copy(update={"role": "start" if i == 0 else "end" if i == n - 1 else "mid"})
            for i, p in enumerate(points)]


def split_at_zone_borders(seams: list["Seam"], cell: "Cell", min_part_mm: float = 100.0) -> list["Seam"]:
    """``seams`` with every straight seam that crosses a zone border of ``cell`` split
    there (the parts in place of the seam, in path order)."""
    borders = zone_borders_mm(cell)
    if not borders:
        return list(seams)
    out: list["Seam"] = []
    for seam in seams:
        if seam.segment_kinds and any(k != "line" for k in seam.segment_kinds):
            out.append(seam)
            continue
        parts = [list(seam.points)]
        for b in borders:
            nxt = []
            for pts in parts:
                cut = _cut(pts, b)
                if cut is not None and min(_x_extent(cut[0]), _x_extent(cut[1])) >= min_part_mm:
                    nxt += list(cut)
                else:
                    nxt.append(pts)
            parts = nxt
        if len(parts) == 1:
            out.append(seam)
            continue
        total = _length(list(seam.points)) or 1.0
        approach_mm = math.dist(seam.approach.position, seam.points[0].position)
        retreat_mm = math.dist(seam.retreat.position, seam.points[-1].position)
        for k, pts in enumerate(parts, start=1):
            pts = _roles(pts)
            approach = seam.approach if k == 1 else _stand_off(seam.approach, pts[0], approach_mm, "approach")
            retreat = seam.retreat if k == len(parts) else _stand_off(seam.retreat, pts[-1], retreat_mm, "retreat")
            at = pts[0].position[0] if k > 1 else pts[-1].position[0]
            out.append(seam.model_copy(update={
                "id": f"{seam.id}/{k}", "points": pts, "approach": approach, "retreat": retreat,
                "length_mm": round(seam.length_mm * _length(pts) / total, 3),
                "segment_kinds": ["line"] * (len(pts) - 1) if seam.segment_kinds else [],
                "notes": [*seam.notes, f"part {k} of {len(parts)}: split at the zone border (x = {at:.1f} mm), "
                          "welded by that zone's robot"]}))
    return out
