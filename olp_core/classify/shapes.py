"""Simple-geometry class of a weld (seed 1 §4.2): hole, scallop, horizontal curve,
vertical line, horizontal line. Rules are in ``docs/classification.md``.

Everything here works in {O}: the block placement rotates about Z only (eq. 13), so
"vertical" and "horizontal" are the same in {O} and {W}.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from olp_core.domain.seam import GeometryClass
from olp_core.geometry.arcs import Arc


@dataclass(frozen=True)
class PathPiece:
    """One segment of a weld path in {O}: its end points (mm), its arc (or None) and length (mm)."""

    start: np.ndarray
    end: np.ndarray
    arc: Arc | None
    length_mm: float

    @property
    def kind(self) -> str:
        return "line" if self.arc is None else "arc"

    @property
    def direction(self) -> np.ndarray:
        """Unit direction of a line piece (start → end)."""
        d = self.end - self.start
        return d / np.linalg.norm(d)

    def tangent_at(self, s: float) -> np.ndarray:
        """Unit travel direction at fraction ``s`` in [0, 1]."""
        return self.direction if self.arc is None else self.arc.tangent_at(s)


@dataclass(frozen=True)
class ShapeRules:
    """Thresholds of the rules (degrees, mm); see the classifier's Options."""

    vertical_deg: float = 30.0
    horizontal_deg: float = 30.0
    scallop_max_radius_mm: float = 60.0
    scallop_max_wrap_mm: float = 50.0
    join_tol_mm: float = 1.0
    vertical_codes: tuple[str, ...] = ()
    horizontal_codes: tuple[str, ...] = ()


def angle_from_vertical_deg(direction) -> float:
    """Angle between a direction (shape (3,)) and the Z axis, ignoring its sense, degrees in [0, 90]."""
    d = np.asarray(direction, dtype=float)
    c = min(1.0, abs(float(d[2])) / float(np.linalg.norm(d)))
    return math.degrees(math.acos(c))


def line_band(direction, rules: ShapeRules) -> str:
    """``"vertical"``, ``"horizontal"`` or ``"inclined"`` for a straight piece's direction."""
    phi = angle_from_vertical_deg(direction)
    if phi <= rules.vertical_deg:
        return "vertical"
    if 90.0 - phi <= rules.horizontal_deg:
        return "horizontal"
    return "inclined"


def is_closed(pieces: list[PathPiece], rules: ShapeRules) -> bool:
    """True when the path has two or more pieces and ends where it starts (within join_tol_mm)."""
    return len(pieces) >= 2 and float(np.linalg.norm(pieces[-1].end - pieces[0].start)) <= rules.join_tol_mm


def code_side(position: str, rules: ShapeRules) -> str | None:
    """``"vertical"``, ``"horizontal"`` or None (unknown) for a position code."""
    code = position.strip().upper()
    if code in rules.vertical_codes:
        return "vertical"
    if code in rules.horizontal_codes:
        return "horizontal"
    return None


def geometry_class_from_path(pieces: list[PathPiece], position: str,
                             rules: ShapeRules) -> tuple[GeometryClass, list[str]]:
    """The simple-geometry class of a weld path and the notes explaining doubtful cases.

    Parameters
    ----------
    pieces : list of PathPiece
        The weld's segments in {O}, in order, joined.
    position : str
        The weld's position code from the CAD file.
    rules : ShapeRules

    Returns
    -------
    (GeometryClass, list of str)
    """
    notes: list[str] = []
    code = position.strip().upper()
    side = code_side(position, rules)
    arcs = [p for p in pieces if p.arc is not None]
    lines = [p for p in pieces if p.arc is None]
    if side is None:
        notes.append(f"position code {code!r} is not a known code; the geometry decides")

    if arcs:
        if is_closed(pieces, rules):
            return GeometryClass.HOLE, notes
        small = all(a.arc.radius_mm <= rules.scallop_max_radius_mm for a in arcs)
        short = all(p.length_mm <= rules.scallop_max_wrap_mm for p in lines)
        if small and short:
            return GeometryClass.SCALLOP, notes
        tilt = max(angle_from_vertical_deg(a.arc.normal) for a in arcs)
        if tilt > rules.vertical_deg:
            notes.append(f"curve is not in a horizontal plane (arc plane tilted {tilt:.1f} deg from horizontal)")
        if side == "vertical":
            notes.append(f"position code {code} disagrees with the geometry (horizontal curve); geometry wins")
        return GeometryClass.HORIZONTAL_CURVE, notes

    # all straight
    bands = [line_band(p.direction, rules) for p in pieces]
    longest = max(range(len(pieces)), key=lambda i: (pieces[i].length_mm, -i))
    band = bands[longest]
    phi = angle_from_vertical_deg(pieces[longest].direction)
    if len(set(bands)) > 1:
        notes.append(f"straight pieces run in different directions; the longest (segment {longest + 1}) decides")
    if is_closed(pieces, rules):
        notes.append("closed straight path")
    if band == "inclined":
        if side is None:
            band = "vertical" if phi < 45.0 else "horizontal"
            notes.append(f"inclined line ({phi:.1f} deg from vertical) classified as the nearer direction")
        else:
            band = side
            notes.append(f"inclined line ({phi:.1f} deg from vertical) classified by position code {code}")
    elif side is not None and side != band:
        notes.append(
            f"position code {code} disagrees with the geometry ({band} line, {phi:.1f} deg from vertical); "
            "geometry wins"
        )
    return (GeometryClass.VERTICAL_LINE if band == "vertical" else GeometryClass.HORIZONTAL_LINE), notes
