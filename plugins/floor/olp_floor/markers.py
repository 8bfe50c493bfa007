"""The nominal marker positions of a block, in one place.

:func:`block_markers_mm` is the core's ``olp_core.floor.markers.design_markers_mm`` (the
markers the vision sensor looks for and the calibration fits). :func:`hull_markers_mm` is the
same rule on a plain outline, for plain-typed callers (tests, benches): the convex hull of the
outline, counter-clockwise from its vertex of smallest (x, y); of its vertices the three
spanning the largest triangle (ties: the first in hull order); each moved ``inset_mm`` toward
the hull's area centroid; labels M1, M2, M3 in hull order. On the core's footprint
(:func:`olp_core.floor.layout.footprint_mm`, the hull of the same points) the two agree to
1e-12 mm.
"""

from __future__ import annotations

MARKER_INSET_MM = 100.0


def hull_markers_mm(points, inset_mm: float = MARKER_INSET_MM) -> list[tuple[float, float]]:
    """Three marker positions (mm, in the points' frame) by the rule above; ValueError when
    the outline has no area or is too small for markers ``inset_mm`` inside it."""
    from shapely.geometry import MultiPoint, Polygon

    hull = MultiPoint([tuple(map(float, p[:2])) for p in points]).convex_hull
    if not isinstance(hull, Polygon) or hull.area <= 0:
        raise ValueError("the outline in xy is a line or a point; three markers need an area")
    ring = list(hull.exterior.coords)[:-1]
    if hull.exterior.is_ccw is False:
        ring.reverse()
    start = min(range(len(ring)), key=lambda i: ring[i])
    ring = ring[start:] + ring[:start]
    cx, cy = hull.centroid.x, hull.centroid.y
    best, ijk = -1.0, (0, 1, 2)
    h = len(ring)
    areas = []
    for i in range(h - 2):
        for j in range(i + 1, h - 1):
            for k in range(j + 1, h):
                (ax, ay), (bx, by), (qx, qy) = ring[i], ring[j], ring[k]
                a = abs((bx - ax) * (qy - ay) - (by - ay) * (qx - ax)) / 2.0
                areas.append(((i, j, k), a))
                best = max(best, a)
    ijk = next(t for t, a in areas if a >= best - 1e-9 * best)
    out = []
    for i in ijk:
        vx, vy = ring[i]
        dx, dy = cx - vx, cy - vy
        dist = (dx * dx + dy * dy) ** 0.5
        if dist <= inset_mm:
            raise ValueError(f"corner ({vx:.1f}, {vy:.1f}) mm is {dist:.1f} mm from the centroid; "
                             f"markers {inset_mm:g} mm inside need more")
        out.append((vx + dx * inset_mm / dist, vy + dy * inset_mm / dist))
    return out


def block_markers_mm(block) -> list[tuple[float, float]]:
    """The nominal markers of an olp ``Block`` in {O}, mm (``design_markers_mm``).

    :raises UserInputError: the block's outline has no area or is too small for markers."""
    from olp_core.floor.markers import design_markers_mm

    return [(float(x), float(y)) for x, y in design_markers_mm(block)]
