"""The floor-packing problem in plain types, and the score of a layout.

Everything here is plain Python (dataclasses, tuples, floats): no olp model, no heavy import
at module level. Lengths in mm, angles in degrees; the world frame {W} is the floor's, the
gantry (and so every robot zone) runs along X.

A block's pose (x_mm, y_mm, rz_deg) places its own frame {O} in {W}: a point p of the block
lands at R(rz)·p + (x, y). The packers work on the axis-aligned bounding box of the rotated
footprint, grown by the margin and snapped to the grid (:func:`shapes_of`); a placed box is
given by its lower-left corner (``rx_mm``, ``ry_mm``) and the rotation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

Rotation = Literal["steps90", "free"]


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle in {W}, mm (the floor, or a keep-out with its label)."""

    x_min_mm: float
    y_min_mm: float
    x_max_mm: float
    y_max_mm: float
    label: str = ""

    @property
    def area_mm2(self) -> float:
        return (self.x_max_mm - self.x_min_mm) * (self.y_max_mm - self.y_min_mm)


@dataclass(frozen=True)
class RobotZone:
    """A robot's working zone along the gantry's X axis, mm in {W}."""

    robot: str
    x_min_mm: float
    x_max_mm: float


@dataclass(frozen=True)
class WeldPiece:
    """A piece of weld of a block: its midpoint in the block's own frame {O} (mm) and its
    length (mm). Its work goes to the robot whose zone holds the midpoint's world X."""

    x_mm: float
    y_mm: float
    length_mm: float


@dataclass(frozen=True)
class Pose:
    """A block's pose on the floor: {O} in {W}, mm and degrees about Z."""

    x_mm: float
    y_mm: float
    rz_deg: float


@dataclass(frozen=True)
class BlockToPack:
    """A block to arrange: its footprint polygon in {O} (mm, at least three vertices), its weld
    pieces, and ``fixed`` when the job gives its placement (it then keeps that pose)."""

    name: str
    footprint_mm: tuple[tuple[float, float], ...]
    welds: tuple[WeldPiece, ...] = ()
    fixed: Pose | None = None

    @property
    def weld_mm(self) -> float:
        return sum(w.length_mm for w in self.welds)


@dataclass(frozen=True)
class FloorProblem:
    """The whole problem. ``margin_mm`` is the clear gap kept between blocks and between a
    block and a keep-out; it must be a multiple of ``grid_mm`` (the packers place boxes on
    that grid). ``speed_mm_s`` turns weld length into weld time."""

    floor: Rect
    blocks: tuple[BlockToPack, ...]
    zones: tuple[RobotZone, ...]
    keep_outs: tuple[Rect, ...] = ()
    rotation: Rotation = "steps90"
    margin_mm: float = 0.0
    grid_mm: float = 10.0
    speed_mm_s: float = 5.0

    def __post_init__(self) -> None:
        if self.grid_mm <= 0:
            raise ValueError(f"grid_mm {self.grid_mm}: expected a positive length")
        if self.margin_mm < 0 or abs(self.margin_mm / self.grid_mm - round(self.margin_mm / self.grid_mm)) > 1e-9:
            raise ValueError(f"margin_mm {self.margin_mm}: expected a multiple of grid_mm ({self.grid_mm}) ≥ 0")
        if self.speed_mm_s <= 0:
            raise ValueError(f"speed_mm_s {self.speed_mm_s}: expected a positive speed")
        names = [b.name for b in self.blocks]
        if len(set(names)) != len(names):
            raise ValueError(f"block names must be unique: {names}")


@dataclass(frozen=True)
class Shape:
    """One block at one rotation: the grid-snapped box the packers place (``w_mm`` × ``h_mm``,
    margin included) and, relative to the box's lower-left corner, where {O} lands
    (``origin_dx_mm``, ``origin_dy_mm``) and each weld piece's X (``weld_dx_mm``)."""

    rz_deg: float
    w_mm: float
    h_mm: float
    origin_dx_mm: float
    origin_dy_mm: float
    weld_dx_mm: tuple[float, ...]
    polygon_mm: tuple[tuple[float, float], ...]  # the rotated footprint, box-relative


@dataclass(frozen=True)
class Placed:
    """A block placed: its name, rotation and the lower-left corner of its box in {W}, mm."""

    name: str
    rz_deg: float
    rx_mm: float
    ry_mm: float


@dataclass
class Layout:
    """The result: poses of the blocks that fit, the blocks that do not (with the reason) and
    the figures of the cell (utilisation %, weld mm and weld s per robot, the cycle)."""

    poses: dict[str, Pose]
    not_fit: dict[str, str]
    utilisation_pct: float
    weld_mm_by_robot: dict[str, float]
    unreached_mm: float
    cycle_s: float
    compactness_mm: float
    placed: list[Placed] = field(default_factory=list)
    method: str = ""
    solve_s: float = 0.0
    status: str = ""

    def score(self) -> tuple[int, float, float, float]:
        reached = sum(self.weld_mm_by_robot.values())
        return score_tuple(len(self.not_fit), reached, max(self.weld_mm_by_robot.values(), default=0.0),
                           self.compactness_mm)


def score_tuple(n_not_fit: int, reached_mm: float, cycle_mm: float,
                compact_mm: float) -> tuple[int, float, float, float]:
    """The objective, smaller is better, compared in this order: blocks that do not fit; the
    weld length the robots reach (more is better: the day's work, and no weld outside every
    zone); the cycle (the most loaded robot's weld length: one weld speed, so the cycle
    time); compactness (width + height of the occupied floor from its lower-left corner)."""
    return (n_not_fit, -round(reached_mm, 3), round(cycle_mm, 3), round(compact_mm, 3))


def candidate_angles(footprint: tuple[tuple[float, float], ...], rotation: Rotation) -> tuple[float, ...]:
    """The rotations tried for a block, degrees in [0, 360): 0/90/180/270 for ``steps90``; for
    ``free`` also the four that put the footprint's minimum rotated rectangle (shapely) square
    to the axes. The set is closed under +90°, so a packer may turn any box by a quarter."""
    base = [0.0, 90.0, 180.0, 270.0]
    if rotation == "free":
        from shapely.geometry import Polygon

        box = list(Polygon(footprint).minimum_rotated_rectangle.exterior.coords)
        (x0, y0), (x1, y1) = box[0], box[1]
        theta = (-math.degrees(math.atan2(y1 - y0, x1 - x0))) % 90.0
        if 1e-6 < theta < 90.0 - 1e-6:
            base += [round((theta + k * 90.0) % 360.0, 6) for k in range(4)]
    return tuple(sorted(set(base)))


def _snap_up(v: float, g: float) -> float:
    return math.ceil(v / g - 1e-6) * g  # 1e-6 of a grid step: rounding noise of a rotation


def shapes_of(block: BlockToPack, problem: FloorProblem) -> tuple[Shape, ...]:
    """The block's :class:`Shape` at every candidate rotation (see :func:`candidate_angles`)."""
    out = []
    g, m = problem.grid_mm, problem.margin_mm
    for a in candidate_angles(block.footprint_mm, problem.rotation):
        c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
        pts = [(c * x - s * y, s * x + c * y) for x, y in block.footprint_mm]
        min_x, min_y = min(p[0] for p in pts), min(p[1] for p in pts)
        max_x, max_y = max(p[0] for p in pts), max(p[1] for p in pts)
        welds = tuple(c * w.x_mm - s * w.y_mm - min_x for w in block.welds)
        poly = tuple((x - min_x, y - min_y) for x, y in pts)
        w_mm, h_mm = _snap_up(max_x - min_x, g) + m, _snap_up(max_y - min_y, g) + m
        out.append(Shape(a, w_mm, h_mm, -min_x, -min_y, welds, poly))
    return tuple(out)


def pose_of(shape: Shape, rx_mm: float, ry_mm: float) -> Pose:
    """The pose of a block whose box (at ``shape``'s rotation) has its lower-left at (rx, ry)."""
    return Pose(round(rx_mm + shape.origin_dx_mm, 6), round(ry_mm + shape.origin_dy_mm, 6), shape.rz_deg)


def zone_of(x_mm: float, zones: tuple[RobotZone, ...]) -> int | None:
    """The index of the zone that holds world X ``x_mm`` (zones sorted by x; each holds
    [x_min, x_max), the last also its x_max), or None when no robot reaches it."""
    for i, z in enumerate(zones):
        last = i == len(zones) - 1
        if z.x_min_mm <= x_mm < z.x_max_mm or (last and x_mm == z.x_max_mm):
            return i
    return None


def sorted_zones(zones: tuple[RobotZone, ...]) -> tuple[RobotZone, ...]:
    return tuple(sorted(zones, key=lambda z: (z.x_min_mm, z.robot)))


def usable_area_mm2(problem: FloorProblem) -> float:
    """The floor's area less its keep-outs (their union, clipped to the floor), mm²."""
    from shapely.geometry import box
    from shapely.ops import unary_union

    floor = box(problem.floor.x_min_mm, problem.floor.y_min_mm, problem.floor.x_max_mm, problem.floor.y_max_mm)
    kos = [box(k.x_min_mm, k.y_min_mm, k.x_max_mm, k.y_max_mm) for k in problem.keep_outs]
    return float(floor.difference(unary_union(kos)).area) if kos else float(floor.area)


def footprint_area_mm2(block: BlockToPack) -> float:
    from shapely.geometry import Polygon

    return float(Polygon(block.footprint_mm).area)
