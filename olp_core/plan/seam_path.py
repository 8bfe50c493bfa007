"""A seam visit's weld path: its teaching points in travel order and its entry direction."""

from __future__ import annotations

from olp_core.domain.seam import Seam, TeachingPoint
from olp_core.plan.vectors import Vec3, sub, unit


def weld_path_of_visit(seam: Seam, reversed_: bool) -> list[TeachingPoint]:
    """The weld path's teaching points in travel order (start, [mid ...], end)."""
    return list(reversed(seam.points)) if reversed_ else list(seam.points)


def entry_tangent(path: list[TeachingPoint]) -> Vec3 | None:
    """Unit travel direction at the first point: the chord to the next point for a line,
    the arc tangent when the next point is an arc's mid point; ``None`` for one point."""
    if len(path) < 2:
        return None
    if path[1].role == "mid" and len(path) >= 3:
        from olp_core.geometry.arcs import DegenerateArcError, arc_through_points

        try:
            t = arc_through_points(path[0].position, path[1].position, path[2].position).tangent_at(0.0)
            return unit(tuple(float(x) for x in t))
        except DegenerateArcError:
            pass
    return unit(sub(path[1].position, path[0].position))
