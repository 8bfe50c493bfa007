"""The problem on the packers' integer grid, and the score of a placement on it.

Both packers (the rectpack heuristic, :mod:`olp_floor.packing`, and the CP-SAT model,
:mod:`olp_floor.exact`) place boxes on the same grid of ``grid_mm``: the floor is shrunk to
the grid, keep-outs and fixed blocks grown to it, every box is its rotated footprint's
bounding box rounded up to the grid plus the margin, and the bin is the floor plus the margin
(so a box's margin may overhang the floor's far edges, the block itself never does). Grid
units (``u``) are ints; {W} mm = origin + u · grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from olp_floor.problem import (
    BlockToPack,
    FloorProblem,
    Layout,
    Placed,
    Pose,
    RobotZone,
    Shape,
    footprint_area_mm2,
    pose_of,
    score_tuple,
    shapes_of,
    sorted_zones,
    usable_area_mm2,
)


@dataclass(frozen=True)
class Box:
    """An occupied rectangle in grid units (lower-left x, y; width, height)."""

    x: int
    y: int
    w: int
    h: int

    def overlaps(self, o: "Box") -> bool:
        return self.x < o.x + o.w and o.x < self.x + self.w and self.y < o.y + o.h and o.y < self.y + self.h


@dataclass(frozen=True)
class GridShape:
    """A :class:`Shape` with its box in grid units."""

    shape: Shape
    w: int
    h: int


class Grid:
    """The problem snapped to the grid: bin size, obstacles, the movable blocks' shapes, the
    fixed blocks' weld work, and the scoring of a placement (see :meth:`layout`)."""

    def __init__(self, problem: FloorProblem) -> None:
        import numpy as np

        self.problem = problem
        g = self.g = problem.grid_mm
        self.m = round(problem.margin_mm / g)
        f = problem.floor
        self.x0_mm, self.y0_mm = math.ceil(f.x_min_mm / g - 1e-9) * g, math.ceil(f.y_min_mm / g - 1e-9) * g
        x1, y1 = math.floor(f.x_max_mm / g + 1e-9) * g, math.floor(f.y_max_mm / g + 1e-9) * g
        self.W = max(0, round((x1 - self.x0_mm) / g)) + self.m
        self.H = max(0, round((y1 - self.y0_mm) / g)) + self.m
        self.zones: tuple[RobotZone, ...] = sorted_zones(problem.zones)
        self._lo = np.array([z.x_min_mm for z in self.zones], dtype=float)
        self._hi = np.array([z.x_max_mm for z in self.zones], dtype=float)
        self.blocks = {b.name: b for b in problem.blocks}
        self.movable = [b for b in problem.blocks if b.fixed is None]
        self.fixed = [b for b in problem.blocks if b.fixed is not None]
        self.shapes: dict[str, tuple[GridShape, ...]] = {
            b.name: tuple(GridShape(s, round(s.w_mm / g), round(s.h_mm / g)) for s in shapes_of(b, problem))
            for b in self.movable
        }
        self.lengths = {b.name: np.array([w.length_mm for w in b.welds], dtype=float) for b in problem.blocks}
        self.obstacles: list[Box] = [self._outer_box(k.x_min_mm, k.y_min_mm, k.x_max_mm, k.y_max_mm)
                                     for k in problem.keep_outs]
        self._work_cache: dict = {}
        self.fixed_work = np.zeros(len(self.zones))
        self.fixed_unreached = 0.0
        self.fixed_extent = (0.0, 0.0)
        for b in self.fixed:
            pts = _world_points(b.footprint_mm, b.fixed)
            xs = [p[0] for p in pts]
            ys = [p[1] for p in pts]
            self.obstacles.append(self._outer_box(min(xs), min(ys), max(xs), max(ys)))
            wx = np.array([p[0] for p in _world_points([(w.x_mm, w.y_mm) for w in b.welds], b.fixed)], dtype=float)
            work, un = self.zone_work(wx, self.lengths[b.name])
            self.fixed_work += work
            self.fixed_unreached += un
            fx, fy = self.fixed_extent
            self.fixed_extent = (max(fx, max(xs) - self.x0_mm), max(fy, max(ys) - self.y0_mm))
        self.obstacles = [o for o in self.obstacles if o.w > 0 and o.h > 0]

    def _outer_box(self, x0: float, y0: float, x1: float, y1: float) -> Box:
        """A rectangle of {W} (mm) grown to the grid and by the margin, clipped to the bin."""
        g = self.g
        a = max(0, math.floor((x0 - self.x0_mm) / g + 1e-9))
        b = max(0, math.floor((y0 - self.y0_mm) / g + 1e-9))
        c = min(self.W, math.ceil((x1 - self.x0_mm) / g - 1e-9) + self.m)
        d = min(self.H, math.ceil((y1 - self.y0_mm) / g - 1e-9) + self.m)
        return Box(a, b, max(0, c - a), max(0, d - b))

    def zone_work(self, xs, lengths):
        """Weld length per zone (array, zones sorted by x) and the length no zone holds, for
        weld pieces at world X ``xs`` (mm, any shape) of ``lengths`` (mm, same shape)."""
        import numpy as np

        xs = np.asarray(xs, dtype=float)
        lengths = np.asarray(lengths, dtype=float)
        nz = len(self.zones)
        out = np.zeros(xs.shape[:-1] + (nz,))
        if nz == 0 or xs.shape[-1] == 0:
            return out, lengths.sum(axis=-1) if xs.shape[-1] else np.zeros(xs.shape[:-1])
        # the first zone whose [x_min, x_max) holds x (the last zone also its x_max)
        inside = (xs[..., None] >= self._lo) & ((xs[..., None] < self._hi) | self._last_closed(xs))
        first = inside & (np.cumsum(inside, axis=-1) == 1)
        out = np.einsum("...p,...pz->...z", lengths, first)
        unreached = (lengths * ~inside.any(axis=-1)).sum(axis=-1)
        return out, unreached

    def _last_closed(self, xs):
        import numpy as np

        flag = np.zeros(len(self.zones), dtype=bool)
        flag[-1] = True
        return (xs[..., None] == self._hi) & flag

    def work_table(self, name: str, gs: GridShape):
        """Block ``name``'s zone work at shape ``gs`` for every grid X its box can take on
        the bin, array (X, zones) (cached: the work depends on X only). Each weld piece is in
        zone z for one interval of X (zones [x_min, x_max), the last also its x_max): its
        length is added over that interval through a difference array."""
        import numpy as np

        key = (name, gs.shape.rz_deg)
        hit = self._work_cache.get(key)
        if hit is None:
            n = max(1, self.W - gs.w + 1)
            base = self.x0_mm + np.asarray(gs.shape.weld_dx_mm, dtype=float)  # world X at grid X 0
            lens = self.lengths[name]
            hit = np.zeros((n, len(self.zones)))
            for z in range(len(self.zones)):
                a = np.ceil((self._lo[z] - base) / self.g - 1e-9)
                if z == len(self.zones) - 1:
                    b = np.floor((self._hi[z] - base) / self.g + 1e-9) + 1
                else:
                    b = np.ceil((self._hi[z] - base) / self.g - 1e-9)
                a, b = np.clip(a, 0, n).astype(int), np.clip(b, 0, n).astype(int)
                diff = np.zeros(n + 1)
                np.add.at(diff, a, lens)
                np.add.at(diff, b, -lens)
                hit[:, z] = np.cumsum(diff[:-1])
            self._work_cache[key] = hit
        return hit

    def piece_work(self, name: str, gs: GridShape, x: int):
        """The zone work (array) of block ``name`` at shape ``gs`` and grid X ``x``."""
        return self.work_table(name, gs)[x]

    def weld_x(self, gs: GridShape, x: int):
        import numpy as np

        return self.x0_mm + x * self.g + np.asarray(gs.shape.weld_dx_mm, dtype=float)

    def score(self, placement: dict[str, tuple[GridShape, int, int]], n_not_fit: int) -> tuple:
        """The objective (:func:`score_tuple`) of a placement {name: (shape, x, y)}."""
        work = self.fixed_work.copy()
        ex, ey = self.fixed_extent
        for name, (gs, x, y) in placement.items():
            work += self.piece_work(name, gs, x)
            ex = max(ex, (x + gs.w - self.m) * self.g)
            ey = max(ey, (y + gs.h - self.m) * self.g)
        return score_tuple(n_not_fit, float(work.sum()), float(work.max()) if len(work) else 0.0, ex + ey)

    def layout(self, placement: dict[str, tuple[GridShape, int, int]], not_fit: dict[str, str], method: str) -> Layout:
        """The :class:`Layout` of a placement: poses (fixed blocks keep theirs), utilisation of
        the usable floor by the footprints of the blocks on it, weld mm per robot, cycle s."""
        work = self.fixed_work.copy()
        un = self.fixed_unreached
        poses: dict[str, Pose] = {b.name: b.fixed for b in self.fixed}  # type: ignore[misc]
        placed = []
        for name in sorted(placement):
            gs, x, y = placement[name]
            rx, ry = self.x0_mm + x * self.g, self.y0_mm + y * self.g
            poses[name] = pose_of(gs.shape, rx, ry)
            placed.append(Placed(name, gs.shape.rz_deg, rx, ry))
            w = self.piece_work(name, gs, x)
            work += w
            un += float(self.lengths[name].sum() - w.sum())
        area = sum(footprint_area_mm2(self.blocks[n]) for n in poses)
        usable = usable_area_mm2(self.problem)
        by_robot = {z.robot: round(float(work[i]), 3) for i, z in enumerate(self.zones)}
        cycle = max(by_robot.values(), default=0.0)
        s = self.score(placement, len(not_fit))
        return Layout(poses={n: poses[n] for n in sorted(poses)}, not_fit=dict(sorted(not_fit.items())),
                      utilisation_pct=round(100.0 * area / usable, 3) if usable > 0 else 0.0,
                      weld_mm_by_robot=by_robot, unreached_mm=round(float(un), 3),
                      cycle_s=round(cycle / self.problem.speed_mm_s, 3), compactness_mm=s[3],
                      placed=placed, method=method)


def _world_points(points, pose: Pose) -> list[tuple[float, float]]:
    c, s = math.cos(math.radians(pose.rz_deg)), math.sin(math.radians(pose.rz_deg))
    return [(c * x - s * y + pose.x_mm, s * x + c * y + pose.y_mm) for x, y in points]


def world_polygon(block: BlockToPack, pose: Pose) -> list[tuple[float, float]]:
    """The block's footprint in {W} at ``pose``, mm."""
    return _world_points(block.footprint_mm, pose)


def overlaps_found(problem: FloorProblem, layout: Layout, tol_mm: float = 1e-6) -> list[str]:
    """What is wrong with a layout, checked on the true polygons with shapely: a footprint
    outside the floor, on a keep-out, or closer than the margin to another block."""
    from shapely.geometry import Polygon, box

    floor = box(problem.floor.x_min_mm, problem.floor.y_min_mm, problem.floor.x_max_mm, problem.floor.y_max_mm)
    by_name = {b.name: b for b in problem.blocks}
    polys = {n: Polygon(world_polygon(by_name[n], p)) for n, p in layout.poses.items()}
    out = []
    for n, poly in polys.items():
        if poly.difference(floor).area > tol_mm:
            out.append(f"{n} leaves the floor")
        for k in problem.keep_outs:
            if poly.intersection(box(k.x_min_mm, k.y_min_mm, k.x_max_mm, k.y_max_mm)).area > tol_mm:
                out.append(f"{n} lies on keep-out {k.label or '?'}")
    names = sorted(polys)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if polys[a].distance(polys[b]) < problem.margin_mm - 1e-6 or polys[a].intersection(polys[b]).area > tol_mm:
                out.append(f"{a} and {b} closer than {problem.margin_mm:g} mm")
    return out
