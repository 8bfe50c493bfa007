"""The operator's polygon in camera space: which image points lie inside it.

No shapely in this environment, so this is the crossing-number test that seed 2 cites
(Sedgewick, *Algorithms*: a ray from the point, an odd number of edge crossings = inside),
with the usual half-open rule (an edge counts when it goes from one side of the ray to the
other) so a ray through a vertex counts once. The polygon is closed implicitly. For a
self-intersecting polygon this is the even–odd fill rule. Points exactly on an edge may
fall either way, as with every crossing-number test.
"""

from __future__ import annotations

import numpy as np


def polygon_problem(polygon_px) -> str | None:
    """Why ``polygon_px`` (k, 2) cannot be used, or None: fewer than 3 vertices, or no area."""
    p = np.asarray(polygon_px, float).reshape(-1, 2)
    if len(p) < 3:
        return f"a polygon needs at least 3 vertices, got {len(p)}"
    x, y = p[:, 0], p[:, 1]
    area = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
    if area < 1.0:
        return f"the polygon encloses {area:.2f} px², no area"
    return None


def inside_polygon(points_px, polygon_px) -> np.ndarray:
    """Whether each image point (k, 2) lies inside the closed polygon (m, 2): (k,) bool."""
    pts = np.asarray(points_px, float).reshape(-1, 2)
    poly = np.asarray(polygon_px, float).reshape(-1, 2)
    x, y = pts[:, 0][:, None], pts[:, 1][:, None]
    x1, y1 = poly[:, 0][None, :], poly[:, 1][None, :]
    x2, y2 = np.roll(poly[:, 0], -1)[None, :], np.roll(poly[:, 1], -1)[None, :]
    crosses = (y1 > y) != (y2 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
    return (np.count_nonzero(crosses & (x < x_at), axis=1) % 2) == 1
