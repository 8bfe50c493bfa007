"""The neutral program planner: seams in sequence order → one :class:`NeutralProgram` per robot.

This is the vendor-neutral half of seed 1's automatic program generation (§4.2, Fig. 12):
teaching points for every seam (input data conversion), via points between seams
(*via*-point creation), the per-seam step pattern of its simple geometry, and the points
numbered ``T01``, ``T02``, ... in order of first use. A program writer (DSME, FANUC, ...)
turns the steps into its robot language.

Step pattern of one visit (``reversed`` visits run the weld path backwards and swap the
approach and retreat points)::

    move_joint  via (above the previous seam's retreat)     } via points, seam = None
    move_joint  via (above this seam's approach)            }
    move_joint  approach
    [touch sensing, see below]
    move_linear start
    arc_on      (the seam's own conditions, when the CAD file gave them)
    move_linear / move_circular (via the arc's mid point) for each piece of the path
    arc_off
    move_linear retreat

framed by ``home`` at the start and, after a via point above the last retreat, ``home``
at the end.

Via-point rule: between two seams the torch climbs to the *safe height*
``z_safe = max z of every teaching point (path, approach, retreat) of both seams + clearance_mm``
and, when the block is given (``plan_programs(..., block=)``), also above the top of every
plate whose footprint (its bounding box in {W}, seen from above) comes within
``via_corridor_mm`` of the straight line between the two via points (a floor or web
between two bays is crossed ``clearance_mm`` above its top edge):
first straight above the previous retreat point, then across to straight above the next
approach point (the two via points collapse into one when they coincide). From home the
first via point is above the first approach, at the first seam's safe height. The moves
to and between via points are joint moves: a gantry robot lifts and sinks by its Z axis,
but on the traverse between the two via points the arm's joint interpolation lets the
torch sag below the straight line (up to ~360 mm on fr65 between poses of different
seams), so ``clearance_mm`` must cover that sag; the kinematic checker simulates the
traverses and reports what still touches.

Touch sensing (seed 1 §2: "a touch sensor to compensate for the difference between CAD
data and the actual shape"), for horizontal lines, horizontal curves and vertical lines:
the torch vector ``t`` at the entry point (its orientation's tool z axis, made normal to
the seam direction ``d``; a seam wrapped round a plate's end is entered from the other
face when reversed) bisects the two plates of the fillet, so the plate normals are ``t``
rotated by ±45° about ``d``. The search directions are these two unit vectors, the more
horizontal one (the web) first, the more downward one (the base plate) second. With the
block given, each is turned onto the normal of the plate it meets (the torch's wall and
push angles tilt ``t`` off the bisector), and the pair is checked against the block
shifted by ``±touch_tolerance_mm`` along X, Y and Z (:mod:`olp_core.touch_check`): both
searches must meet the seam's own plates for every shift. Each direction is snapped to a
principal axis when within ``touch_axis_snap_deg``. Steps: ``move_linear`` to the touch
start (on the torch axis, ``√2 * touch_standoff_mm`` before the seam point
``touch_inset_mm`` inside the entry point, i.e. ``touch_standoff_mm`` off each plate; the
inset keeps the search off the plates' ends, which a block lying a few mm off the drawing
would move out of the search ray), ``touch`` the web, ``shift`` back ``touch_backoff_mm``
from it, ``touch`` the plate. When the check fails, the pair is tried at the entry point
and at two and three times the inset; when every place fails the seam is welded at its
CAD position, listed in :attr:`PlanResult.untouched` with the reasons.
Holes, scallops and spots are not touched: their edges are cut-outs, not plates a wire can
find reliably; the program welds them at their CAD position.

Seams that seed 1's case 3 rules out (``torch_case == 3`` or a note starting ``case 3``:
"the impossible shape of the robot's welding") get no steps; they are listed in
:attr:`PlanResult.skipped`.

Units: mm, mm/s, % of maximum joint speed, degrees. Output coordinates are rounded to
0.1 mm, angles to 0.1°, touch directions to 0.001.
"""

from __future__ import annotations

import math
from typing import Iterable

from pydantic import BaseModel, ConfigDict, Field, model_validator

from olp_core.domain import Cell, NeutralProgram, ProgramPoint, Seam, SeamSet, Sequence, Step
from olp_core.domain.seam import GeometryClass, TeachingPoint
from olp_core.errors import UserInputError

Vec3 = tuple[float, float, float]

TOUCH_CLASSES = frozenset({GeometryClass.HORIZONTAL_LINE, GeometryClass.HORIZONTAL_CURVE, GeometryClass.VERTICAL_LINE})
"""Simple geometries whose two plates are searched by touch sensing."""


class PlanOptions(BaseModel):
    """Options of the planner (mm, mm/s, % of maximum joint speed, degrees)."""

    model_config = ConfigDict(extra="forbid")

    clearance_mm: float = Field(100.0, gt=0, description="height of the via points above the highest point of the "
                                "two seams, mm")
    travel_speed_pct: float = Field(30.0, gt=0, le=100, description="joint moves (home, via, approach), % of maximum")
    approach_speed_mm_s: float = Field(80.0, gt=0, description="linear moves to the touch start, weld start and "
                                       "retreat, mm/s")
    touch: bool = Field(True, description="touch-sense the plates before welding where the geometry allows")
    touch_speed_mm_s: float = Field(35.0, gt=0, description="search speed of a touch, mm/s")
    touch_distance_mm: float = Field(100.0, gt=0, description="longest search of a touch, mm")
    touch_standoff_mm: float = Field(30.0, gt=0, description="distance of the touch start from each plate, mm")
    touch_backoff_mm: float = Field(10.0, gt=0, description="back-off from the web after touching it, mm")
    touch_inset_mm: float = Field(0.0, ge=0, description="touch the plates this far inside the seam from its "
                                  "entry point (at most half the first path segment), so a search at a plate's "
                                  "end still meets the plate when the block lies a few mm off the drawing, mm")
    touch_tolerance_mm: float = Field(5.0, ge=0, description="how far the real block may lie off the drawing "
                                      "along X, Y and Z; with the block given, a touch pair is planned only where "
                                      "both searches meet the seam's plates for every such offset (other insets "
                                      "are tried, else the seam is welded untouched, with a warning), mm")
    shift_speed_mm_s: float = Field(30.0, gt=0, description="speed of the back-off move, mm/s")
    touch_axis_snap_deg: float = Field(5.0, ge=0, lt=45, description="snap a search direction to an axis within "
                                       "this angle, deg")
    weld_speed_mm_s: float = Field(6.0, gt=0, description="weld travel speed when a seam has no conditions, mm/s")
    via_corridor_mm: float = Field(300.0, ge=0, description="half width of the corridor between via points whose "
                                   "plates the via height clears (needs the block), mm")

    @model_validator(mode="after")
    def _reachable(self) -> "PlanOptions":
        if self.touch_standoff_mm >= self.touch_distance_mm:
            raise ValueError(f"touch_standoff_mm ({self.touch_standoff_mm}) must be below touch_distance_mm "
                             f"({self.touch_distance_mm}) or the search cannot reach the plate")
        if self.touch_backoff_mm >= self.touch_standoff_mm:
            raise ValueError(f"touch_backoff_mm ({self.touch_backoff_mm}) must be below touch_standoff_mm "
                             f"({self.touch_standoff_mm})")
        return self


class SkippedSeam(BaseModel):
    """A seam in the sequence that got no steps, and why."""

    model_config = ConfigDict(extra="forbid")

    seam: str
    robot: str
    reason: str


class PlanResult(BaseModel):
    """What :func:`plan_programs` returns: the programs and the seams it left out."""

    model_config = ConfigDict(extra="forbid")

    programs: list[NeutralProgram]
    skipped: list[SkippedSeam] = Field(default_factory=list)
    untouched: list[SkippedSeam] = Field(default_factory=list)
    """Seams of a touch-sensed class welded without touch sensing, because no touch pair
    met their plates robustly (see :mod:`olp_core.touch_check`)."""


# --------------------------------------------------------------------------------------
# small vector helpers (3-vectors as tuples; numbers are few, numpy is not needed)
# --------------------------------------------------------------------------------------


def _sub(a, b) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _add(a, b) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _scale(a, s: float) -> Vec3:
    return (a[0] * s, a[1] * s, a[2] * s)


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _unit(a) -> Vec3 | None:
    n = math.sqrt(_dot(a, a))
    return None if n < 1e-9 else _scale(a, 1.0 / n)


def _round(v: Iterable[float], digits: int) -> Vec3:
    out = tuple(round(float(x), digits) for x in v)
    return tuple(0.0 if x == 0 else x for x in out)  # type: ignore[return-value]


# --------------------------------------------------------------------------------------
# seam geometry
# --------------------------------------------------------------------------------------


def is_case_3(seam: Seam) -> bool:
    """True when seed 1's case 3 ("impossible shape of the robot's welding") applies."""
    return seam.torch_case == 3 or any(n.strip().lower().startswith("case 3") for n in seam.notes)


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
            return _unit(tuple(float(x) for x in t))
        except DegenerateArcError:
            pass
    return _unit(_sub(path[1].position, path[0].position))


def _snap(u: Vec3, snap_deg: float) -> Vec3:
    i = max(range(3), key=lambda k: abs(u[k]))
    if abs(u[i]) >= math.cos(math.radians(snap_deg)):
        return tuple(math.copysign(1.0, u[i]) if k == i else 0.0 for k in range(3))  # type: ignore[return-value]
    return _round(u, 3)


def touch_directions(torch: Vec3, along: Vec3, snap_deg: float = 5.0) -> tuple[Vec3, Vec3] | None:
    """The two search directions of a fillet: (web, plate), unit vectors.

    Parameters
    ----------
    torch : (3,) torch direction, pointing from the torch into the joint (unitless).
    along : (3,) travel direction of the seam at the touch point (unitless).
    snap_deg : a direction within this angle of a principal axis becomes that axis, deg.

    The torch vector, made normal to ``along``, is rotated by ±45° about ``along``; the
    result with the higher z component (the web) comes first. ``None`` when the torch is
    parallel to the seam.
    """
    d = _unit(along)
    if d is None:
        return None
    t = _unit(_sub(torch, _scale(d, _dot(torch, d))))
    if t is None:
        return None
    w = _cross(d, t)
    plus = _scale(_add(t, w), 1 / math.sqrt(2.0))
    minus = _scale(_sub(t, w), 1 / math.sqrt(2.0))
    first, second = (plus, minus) if plus[2] >= minus[2] - 1e-9 else (minus, plus)
    return _snap(first, snap_deg), _snap(second, snap_deg)


def _torch_into_joint(seam: Seam, entry: TeachingPoint, approach: TeachingPoint) -> Vec3:
    """The torch direction at the entry point: the tool z axis of its orientation (which
    carries the classifier's push and wall angles, and points into the joint from the
    side this visit welds from: a seam wrapped round a plate's end is entered from the
    other face when reversed). The seam's torch vector, turned to point from the approach
    point into the joint, when the orientation is missing."""
    if entry.rpy_deg is not None:
        from olp_core.geometry.rotations import matrix_from_rpy_deg

        z = matrix_from_rpy_deg(*entry.rpy_deg)[:, 2]
        return (float(z[0]), float(z[1]), float(z[2]))
    t = seam.torch
    if _dot(t, _sub(entry.position, approach.position)) < 0:
        t = _scale(t, -1.0)
    return t


def _z_top(seam: Seam) -> float:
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


# --------------------------------------------------------------------------------------
# planner
# --------------------------------------------------------------------------------------


class _Points:
    """Names points ``T01``, ``T02``, ... in order of first use; a seam's point that
    recurs (same seam, position and orientation) keeps its first name."""

    def __init__(self) -> None:
        self.points: list[ProgramPoint] = []
        self._index: dict[tuple, str] = {}

    def name(self, position, rpy, role: str, seam: str | None) -> str:
        pos, ang = _round(position, 1), _round(rpy, 1)
        key = (seam, pos, ang)
        if seam is not None and key in self._index:
            return self._index[key]
        name = f"T{len(self.points) + 1:02d}"
        self.points.append(ProgramPoint(name=name, position=pos, rpy_deg=ang, role=role, seam=seam))
        self._index[key] = name
        return name


def _path_role(i: int, n: int, tp: TeachingPoint) -> str:
    if i == 0:
        return "start"
    if i == n - 1:
        return "end"
    return "mid" if tp.role == "mid" else "end"


def _touch_insets(o: PlanOptions, first_segment_mm: float) -> list[float]:
    """Insets tried for a touch pair, mm: the option's, then at the entry point, then two
    and three times as far in; none beyond half the first path segment."""
    step = o.touch_inset_mm if o.touch_inset_mm > 0 else 20.0
    out: list[float] = []
    for x in (o.touch_inset_mm, 0.0, 2 * step, 3 * step):
        x = min(x, 0.5 * first_segment_mm)
        if x not in out:
            out.append(x)
    return out


def _plan_visit(seam: Seam, reversed_: bool, prev: tuple[Seam, TeachingPoint] | None, pts: _Points,
                steps: list[Step], o: PlanOptions, boxes=(), rays=None) -> tuple[TeachingPoint, str | None]:
    path = weld_path_of_visit(seam, reversed_)
    approach, retreat = (seam.retreat, seam.approach) if reversed_ else (seam.approach, seam.retreat)
    sid = seam.id

    # via points (Fig. 12 "via-point creation")
    tops = [_z_top(seam)] + ([_z_top(prev[0])] if prev else [])
    if boxes:
        a = prev[1].position if prev is not None else approach.position
        tops.append(obstacle_top_mm(boxes, a, approach.position, o.via_corridor_mm))
    z_safe = max(tops) + o.clearance_mm
    vias: list[tuple[Vec3, Vec3]] = []
    if prev is not None:
        r = prev[1]
        vias.append(((r.position[0], r.position[1], z_safe), r.rpy_deg))
    above = ((approach.position[0], approach.position[1], z_safe), approach.rpy_deg)
    if not vias or _round(vias[-1][0], 1) != _round(above[0], 1):
        vias.append(above)
    for pos, rpy in vias:
        steps.append(Step(kind="move_joint", point=pts.name(pos, rpy, "via", None), speed_pct=o.travel_speed_pct))

    steps.append(Step(kind="move_joint", point=pts.name(approach.position, approach.rpy_deg, "approach", sid),
                      speed_pct=o.travel_speed_pct, seam=sid))

    entry = path[0]
    along = entry_tangent(path)
    problem: str | None = None
    if o.touch and seam.geometry_class in TOUCH_CLASSES and along is not None:
        torch = _torch_into_joint(seam, entry, approach)
        dirs = touch_directions(torch, along, o.touch_axis_snap_deg)
        t_perp = _unit(_sub(torch, _scale(along, _dot(torch, along))))
        if dirs is not None and t_perp is not None:
            web, plate = dirs
            touch_start, reasons = None, []
            for inset in _touch_insets(o, math.dist(path[0].position, path[1].position)):
                touch_at = _sub(entry.position, _scale(along, -inset))  # on the seam, inside the plates' ends
                start = _sub(touch_at, _scale(t_perp, math.sqrt(2.0) * o.touch_standoff_mm))
                why = None
                if rays is not None:
                    from olp_core.touch_check import search_directions_along_plate_normals, touch_pair_problem

                    web, plate = (_snap(d, o.touch_axis_snap_deg) for d in search_directions_along_plate_normals(
                        rays, _round(start, 1), *dirs, distance_mm=o.touch_distance_mm))
                    why = touch_pair_problem(rays, touch_at, _round(start, 1), web, plate,
                                             backoff_mm=o.touch_backoff_mm, distance_mm=o.touch_distance_mm,
                                             tolerance_mm=o.touch_tolerance_mm)
                if why is None:
                    touch_start = start
                    break
                reasons.append(f"inset {inset:g} mm: {why}")
            if touch_start is None:
                problem = "no sound touch pair (" + "; ".join(reasons) + ")"
            else:
                steps.append(Step(kind="move_linear", point=pts.name(touch_start, entry.rpy_deg, "approach", sid),
                                  speed_mm_s=o.approach_speed_mm_s, seam=sid))
                steps.append(Step(kind="touch", direction=web, distance_mm=o.touch_distance_mm,
                                  speed_mm_s=o.touch_speed_mm_s, seam=sid))
                steps.append(Step(kind="shift", offset_mm=_round(_scale(web, -o.touch_backoff_mm), 1),
                                  speed_mm_s=o.shift_speed_mm_s, seam=sid))
                steps.append(Step(kind="touch", direction=plate, distance_mm=o.touch_distance_mm,
                                  speed_mm_s=o.touch_speed_mm_s, seam=sid))

    n = len(path)
    names = [pts.name(tp.position, tp.rpy_deg, _path_role(i, n, tp), sid) for i, tp in enumerate(path)]
    steps.append(Step(kind="move_linear", point=names[0], speed_mm_s=o.approach_speed_mm_s, seam=sid))
    steps.append(Step(kind="arc_on", conditions=seam.conditions, seam=sid))
    weld_speed = seam.conditions.speed_mm_s if seam.conditions is not None else o.weld_speed_mm_s
    via: str | None = None
    for i in range(1, n):
        if path[i].role == "mid" and i < n - 1:
            via = names[i]
            continue
        if via is not None:
            steps.append(Step(kind="move_circular", point=names[i], via=via, speed_mm_s=weld_speed, seam=sid))
            via = None
        else:
            steps.append(Step(kind="move_linear", point=names[i], speed_mm_s=weld_speed, seam=sid))
    steps.append(Step(kind="arc_off", seam=sid))
    steps.append(Step(kind="move_linear", point=pts.name(retreat.position, retreat.rpy_deg, "retreat", sid),
                      speed_mm_s=o.approach_speed_mm_s, seam=sid))
    return retreat, problem


def plan_programs(seams: SeamSet, sequence: Sequence, cell: Cell, block_name: str,
                  options: PlanOptions | None = None, *, block=None) -> PlanResult:
    """Plan one neutral program per robot that has seams to weld.

    Parameters
    ----------
    seams : the classified seams (teaching points in {W}, mm, deg).
    sequence : per robot, the seams in order and their direction.
    cell : the cell; every robot of the sequence must be one of its robots.
    block_name : the block's name; programs are named ``<block_name>_<robot>``.
    options : :class:`PlanOptions`.
    block : Block, optional
        The block; when given, via points also clear the plates between two seams
        (see the module's via-point rule).

    Returns
    -------
    PlanResult
        ``programs`` in the sequence's robot order, ``skipped`` the case-3 seams.

    Raises :class:`UserInputError` when the sequence names a robot the cell lacks or a
    seam the seam set lacks.
    """
    o = options or PlanOptions()
    by_id = seams.by_id()
    robots = {r.name for r in cell.robots}
    programs: list[NeutralProgram] = []
    skipped: list[SkippedSeam] = []
    untouched: list[SkippedSeam] = []
    boxes = plate_boxes_from_block(block, cell)
    rays = None
    if block is not None and block.geometry.meshes and o.touch:
        from olp_core.geometry.raycast import BlockRays

        rays = BlockRays.from_block(block, cell.placement)
    for rs in sequence.robots:
        if rs.robot not in robots:
            raise UserInputError(f"sequence names robot {rs.robot!r}, the cell has {', '.join(sorted(robots))}")
        pts, steps = _Points(), [Step(kind="home", speed_pct=o.travel_speed_pct)]
        prev: tuple[Seam, TeachingPoint] | None = None
        for visit in rs.visits:
            if visit.seam not in by_id:
                raise UserInputError(f"sequence of robot {rs.robot} names seam {visit.seam!r}, "
                                     f"which the seam set of block {seams.block!r} lacks")
            seam = by_id[visit.seam]
            if is_case_3(seam):
                skipped.append(SkippedSeam(seam=seam.id, robot=rs.robot,
                                           reason="case 3: concave and unavailable part (seed 1 Fig. 11c)"))
                continue
            retreat, problem = _plan_visit(seam, visit.reversed, prev, pts, steps, o, boxes, rays)
            if problem is not None:
                untouched.append(SkippedSeam(seam=seam.id, robot=rs.robot, reason=problem))
            prev = (seam, retreat)
        if prev is None:
            continue
        r = prev[1]
        top = (r.position[0], r.position[1], _z_top(prev[0]) + o.clearance_mm)
        steps.append(Step(kind="move_joint", point=pts.name(top, r.rpy_deg, "via", None), speed_pct=o.travel_speed_pct))
        steps.append(Step(kind="home", speed_pct=o.travel_speed_pct))
        programs.append(NeutralProgram(name=f"{block_name}_{rs.robot}", robot=rs.robot, block=block_name,
                                       points=pts.points, steps=steps))
    return PlanResult(programs=programs, skipped=skipped, untouched=untouched)


def neutral_programs_from_sequence(seams: SeamSet, sequence: Sequence, cell: Cell, block_name: str,
                                   options: PlanOptions | None = None, *, block=None) -> list[NeutralProgram]:
    """The programs of :func:`plan_programs` (use that to learn which seams were skipped)."""
    return plan_programs(seams, sequence, cell, block_name, options, block=block).programs
