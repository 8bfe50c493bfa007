"""Via points between seams (seed 1 Fig. 12 "via-point creation"): the safe height over
both seams and over the plates between them.

Via-point rule: between two seams the torch climbs to the *safe height*
``z_safe = max z of every teaching point (path, approach, retreat) of both seams + clearance_mm``
and, when the block is given, also above the top of every plate whose footprint (its
bounding box in {W}, seen from above) comes within ``via_corridor_mm`` of the straight
line between the two via points (a floor or web between two bays is crossed
``clearance_mm`` above its top edge).
"""

from __future__ import annotations

import math

from olp_core.domain import Cell, Seam


def seam_top_mm(seam: Seam) -> float:
    """Highest z (mm) of the seam's teaching points (path, approach, retreat)."""
    return max(p.position[2] for p in (*seam.points, seam.approach, seam.retreat))


def plate_boxes_from_block(block, cell: Cell) -> list[tuple[float, float, float, float, float]]:
    """Footprints of the block's plates in {W}: (x_min, x_max, y_min, y_max, z_max) mm per
    mesh (the block placement of ``cell`` applied)."""
    if block is None or not block.geometry.meshes:
        return []
    import numpy as np

    from olp_core.geometry.placement import matrix_from_placement

    t = np.asarray(matrix_from_placement(cell.placement), float)
    out = []
    for mesh in block.geometry.meshes:
        if not mesh.vertices:
            continue
        v = np.asarray(mesh.vertices, float) @ t[:3, :3].T + t[:3, 3]
        lo, hi = v.min(axis=0), v.max(axis=0)
        out.append((float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]), float(hi[2])))
    return out


def _segment_box_distance_2d(a, b, box) -> float:
    """Distance (mm) in the XY plane between segment a–b and the rectangle of ``box``."""
    x0, x1, y0, y1 = box[:4]

    def inside(p) -> bool:
        return x0 <= p[0] <= x1 and y0 <= p[1] <= y1

    def pt_seg(p, u, v) -> float:
        dx, dy = v[0] - u[0], v[1] - u[1]
        den = dx * dx + dy * dy
        s = 0.0 if den < 1e-12 else max(0.0, min(1.0, ((p[0] - u[0]) * dx + (p[1] - u[1]) * dy) / den))
        return math.hypot(p[0] - u[0] - s * dx, p[1] - u[1] - s * dy)

    if inside(a) or inside(b):
        return 0.0
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    edges = list(zip(corners, corners[1:] + corners[:1]))

    def cross(o, p, q) -> float:
        return (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])

    for u, v in edges:  # proper intersection of the segment with an edge
        d1, d2, d3, d4 = cross(a, b, u), cross(a, b, v), cross(u, v, a), cross(u, v, b)
        if d1 * d2 <= 0 and d3 * d4 <= 0 and (d1, d2) != (0.0, 0.0):
            return 0.0
    return min([pt_seg(c, a, b) for c in corners] + [pt_seg(a, u, v) for u, v in edges]
               + [pt_seg(b, u, v) for u, v in edges])


def obstacle_top_mm(boxes, a, b, corridor_mm: float) -> float:
    """Highest top (mm) of the plate footprints ``boxes`` within ``corridor_mm`` of the XY
    segment from ``a`` to ``b`` (points in {W}, mm); ``-inf`` when none is."""
    tops = [box[4] for box in boxes if _segment_box_distance_2d(a, b, box) <= corridor_mm]
    return max(tops) if tops else float("-inf")
