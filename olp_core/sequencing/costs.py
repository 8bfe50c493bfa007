"""Cartesian costs of a seam order (mm)."""

from __future__ import annotations

import math

from olp_core.domain import Seam, SeamVisit


def _dist(a, b) -> float:
    return math.dist(a, b)


def entry_exit(seam: Seam, reversed_: bool) -> tuple[tuple, tuple]:
    """Where the torch enters and leaves ``seam`` (mm in {W})."""
    return (seam.end, seam.start) if reversed_ else (seam.start, seam.end)


def travel_mm(visits: list[SeamVisit], seams: dict[str, Seam]) -> float:
    """Air-travel between consecutive seams: exit of one to entry of the next, mm."""
    total, prev = 0.0, None
    for v in visits:
        a, b = entry_exit(seams[v.seam], v.reversed)
        if prev is not None:
            total += _dist(prev, a)
        prev = b
    return total


def weld_mm(visits: list[SeamVisit], seams: dict[str, Seam]) -> float:
    return float(sum(seams[v.seam].length_mm for v in visits))
