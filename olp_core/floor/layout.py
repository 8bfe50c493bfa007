"""Footprints of blocks and the floor's layout rules: no two blocks overlap, every block
lies on the floor and outside its keep-out areas. Lengths in mm (x, y in the floor frame)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

from olp_core.errors import UserInputError

if TYPE_CHECKING:
    from olp_core.domain import Block, BlockMember, Floor, Placement

TOUCH_MM = 1e-6
"""Blocks whose footprints overlap by less than this (mm) only touch: allowed."""


class FloorLayoutError(UserInputError):
    """Blocks that overlap, lie off the floor or on a keep-out area (exit code 2)."""


def convex_hull_xy(points: np.ndarray) -> np.ndarray:
    """The convex hull of ``points`` (n, 2) in mm, counter-clockwise, no repeated first
    vertex (Andrew's monotone chain); fewer than three distinct points are returned as they
    are (sorted)."""
    pts = np.unique(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)
    if len(pts) < 3:
        return pts

    def cross(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.asarray(lower[:-1] + upper[:-1], dtype=float)


def footprint_mm(block: "Block") -> np.ndarray:
    """The block's footprint in its {O}: the convex hull (k, 2), mm, counter-clockwise, of
    its plate meshes projected onto the xy plane, or of its weld points when it has no
    geometry; (0, 2) when it has neither."""
    pts = [v[:2] for m in block.geometry.meshes for v in m.vertices]
    if not pts:
        for w in block.welds():
            for s in w.segments:
                pts += [s.start[:2], s.end[:2]] + ([s.mid[:2]] if s.mid is not None else [])
    if not pts:
        return np.zeros((0, 2))
    return convex_hull_xy(np.asarray(pts, dtype=float))


def placed_polygon(polygon_mm: np.ndarray, placement: "Placement") -> np.ndarray:
    """``polygon_mm`` (k, 2) in a block's {O} moved by ``placement`` (rotation ``rz_deg``
    about z, then translation ``x_mm``, ``y_mm``): the polygon in the floor frame, mm."""
    a = np.radians(placement.rz_deg)
    c, s = np.cos(a), np.sin(a)
    p = np.asarray(polygon_mm, dtype=float).reshape(-1, 2)
    return np.column_stack([c * p[:, 0] - s * p[:, 1] + placement.x_mm, s * p[:, 0] + c * p[:, 1] + placement.y_mm])


def _axes(poly: np.ndarray) -> list[np.ndarray]:
    if len(poly) < 2:
        return []
    edges = np.roll(poly, -1, axis=0) - poly
    out = []
    for e in edges:
        n = np.array([-e[1], e[0]])
        length = float(np.hypot(*n))
        if length > 0:
            out.append(n / length)
    return out


def overlap_depth_mm(a: np.ndarray, b: np.ndarray) -> float:
    """How deep two convex polygons (k, 2, mm) overlap: the smallest overlap of their
    projections over the separating axes (their edge normals), mm; 0 or less when they are
    apart or only touch."""
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    if len(a) == 0 or len(b) == 0:
        return 0.0
    axes = _axes(a) + _axes(b)
    if not axes:
        return 0.0
    depth = np.inf
    for n in axes:
        pa, pb = a @ n, b @ n
        depth = min(depth, min(pa.max(), pb.max()) - max(pa.min(), pb.min()))
        if depth <= 0:
            return float(depth)
    return float(depth)


def _rectangle(x: Sequence[float], y: Sequence[float]) -> np.ndarray:
    return np.array([[x[0], y[0]], [x[1], y[0]], [x[1], y[1]], [x[0], y[1]]], dtype=float)


def floor_layout_problems(members: Sequence["BlockMember"], floor: "Floor | None") -> list[str]:
    """Every breach of the layout rules among ``members`` (footprints in the floor frame),
    one line each: two blocks that overlap (naming both and the depth), a block that
    reaches beyond ``floor`` (by how much), a block on a keep-out area (naming it)."""
    out: list[str] = []
    polys = [np.asarray(m.footprint_mm, dtype=float).reshape(-1, 2) for m in members]
    for i in range(len(members)):
        for j in range(i + 1, len(members)):
            d = overlap_depth_mm(polys[i], polys[j])
            if d > TOUCH_MM:
                out.append(f"blocks {members[i].name!r} and {members[j].name!r} overlap (by {d:.1f} mm)")
    if floor is None:
        return out
    for m, p in zip(members, polys):
        if len(p) == 0:
            continue
        lo, hi = p.min(axis=0), p.max(axis=0)
        beyond = max(floor.x_mm[0] - lo[0], hi[0] - floor.x_mm[1], floor.y_mm[0] - lo[1], hi[1] - floor.y_mm[1])
        if beyond > TOUCH_MM:
            out.append(f"block {m.name!r} reaches {beyond:.1f} mm beyond the floor "
                       f"(x {floor.x_mm[0]:g}..{floor.x_mm[1]:g} mm, y {floor.y_mm[0]:g}..{floor.y_mm[1]:g} mm)")
        for k in floor.keep_out:
            d = overlap_depth_mm(p, _rectangle(k.x_mm, k.y_mm))
            if d > TOUCH_MM:
                out.append(f"block {m.name!r} lies on keep-out area {k.label!r} (by {d:.1f} mm)")
    return out


def check_floor_layout(members: Sequence["BlockMember"], floor: "Floor | None") -> None:
    """Raise :class:`FloorLayoutError` with the first of :func:`floor_layout_problems`
    (and how many more there are)."""
    problems = floor_layout_problems(members, floor)
    if problems:
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        raise FloorLayoutError(problems[0] + more)
