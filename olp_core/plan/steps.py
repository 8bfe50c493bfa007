"""The step pattern of the neutral programs: seams in sequence order → one
:class:`~olp_core.domain.NeutralProgram` per robot.

This is the vendor-neutral half of seed 1's automatic program generation (§4.2, Fig. 12):
teaching points for every seam (input data conversion), via points between seams
(*via*-point creation, :mod:`olp_core.plan.vias`), the per-seam step pattern of its simple
geometry, and the points numbered ``T01``, ``T02``, ... in order of first use. A program
writer (DSME, FANUC, ...) turns the steps into its robot language.

Step pattern of one visit (``reversed`` visits run the weld path backwards and swap the
approach and retreat points)::

    move_joint  via (above the previous seam's retreat)     } via points, seam = None
    move_joint  via (above this seam's approach)            }
    move_joint  approach
    [touch sensing: olp_core.plan.touch_pairs]
    move_linear start
    arc_on      (the seam's own conditions, when the CAD file gave them)
    move_linear / move_circular (via the arc's mid point) for each piece of the path
    arc_off
    move_linear retreat

framed by ``home`` at the start and, after a via point above the last retreat, ``home``
at the end. From home the first via point is above the first approach, at the first
seam's safe height. The moves to and between via points are joint moves: a gantry robot
lifts and sinks by its Z axis, but on the traverse between the two via points the arm's
joint interpolation lets the torch sag below the straight line (up to ~360 mm on fr65
between poses of different seams), so ``clearance_mm`` must cover that sag; the check
stage simulates the traverses and reports what still touches.

Seams of seed 1's case 3 (``torch_case == 3``: "the impossible shape of the robot's
welding") get no steps; they are listed in :attr:`PlanResult.skipped`.

Units: mm, mm/s, % of maximum joint speed, degrees. Output coordinates are rounded to
0.1 mm, angles to 0.1°, touch directions to 0.001.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from olp_core.domain import Cell, NeutralProgram, ProgramPoint, Seam, SeamSet, Sequence, Step
from olp_core.domain.plan import SkippedSeam
from olp_core.domain.seam import TeachingPoint
from olp_core.errors import UserInputError
from olp_core.plan.options import PlanOptions
from olp_core.plan.seam_path import entry_tangent, weld_path_of_visit
from olp_core.plan.touch_pairs import touch_steps
from olp_core.plan.vectors import Vec3, rounded
from olp_core.plan.vias import obstacle_top_mm, plate_boxes_from_block, seam_top_mm


class PlanResult(BaseModel):
    """What :func:`plan_programs` returns: the programs and the seams it left out."""

    model_config = ConfigDict(extra="forbid")

    programs: list[NeutralProgram]
    skipped: list[SkippedSeam] = Field(default_factory=list)
    untouched: list[SkippedSeam] = Field(default_factory=list)
    """Seams of a touch-sensed class welded without touch sensing, because no touch pair
    met their plates robustly (see :mod:`olp_core.touch_check`)."""


class ProgramPoints:
    """Names points ``T01``, ``T02``, ... in order of first use; a seam's point that
    recurs (same seam, position and orientation) keeps its first name."""

    def __init__(self) -> None:
        self.points: list[ProgramPoint] = []
        self._index: dict[tuple, str] = {}

    def mark(self) -> tuple[int, dict]:
        """The names given so far, for :meth:`rollback`."""
        return len(self.points), dict(self._index)

    def rollback(self, mark: tuple[int, dict]) -> None:
        """Forget every name given since :meth:`mark` returned ``mark``."""
        n, index = mark
        del self.points[n:]
        self._index = index

    def name(self, position, rpy, role: str, seam: str | None) -> str:
        pos, ang = rounded(position, 1), rounded(rpy, 1)
        key = (seam, pos, ang)
        if seam is not None and key in self._index:
            return self._index[key]
        name = f"T{len(self.points) + 1:02d}"
        self.points.append(ProgramPoint(name=name, position=pos, rpy_deg=ang, role=role, seam=seam))
        self._index[key] = name
        return name


def path_role(i: int, n: int, tp: TeachingPoint) -> str:
    """The program role of the ``i``-th of ``n`` weld path points."""
    if i == 0:
        return "start"
    if i == n - 1:
        return "end"
    return "mid" if tp.role == "mid" else "end"


def plan_visit(seam: Seam, reversed_: bool, prev: tuple[Seam, TeachingPoint] | None, pts: ProgramPoints,
               steps: list[Step], o: PlanOptions, boxes=(), rays=None) -> tuple[TeachingPoint, str | None]:
    """Append the steps of one visit of ``seam`` (the module's step pattern) to ``steps``,
    naming its points in ``pts``; ``prev`` is the previous visit's seam and retreat point.
    Returns this visit's retreat point and why it is not touch-sensed (None: it is, or
    its class is not)."""
    path = weld_path_of_visit(seam, reversed_)
    approach, retreat = (seam.retreat, seam.approach) if reversed_ else (seam.approach, seam.retreat)
    sid = seam.id

    # via points (Fig. 12 "via-point creation")
    tops = [seam_top_mm(seam)] + ([seam_top_mm(prev[0])] if prev else [])
    if boxes:
        a = prev[1].position if prev is not None else approach.position
        tops.append(obstacle_top_mm(boxes, a, approach.position, o.via_corridor_mm))
    z_safe = max(tops) + o.clearance_mm
    vias: list[tuple[Vec3, Vec3]] = []
    if prev is not None:
        r = prev[1]
        vias.append(((r.position[0], r.position[1], z_safe), r.rpy_deg))
    above = ((approach.position[0], approach.position[1], z_safe), approach.rpy_deg)
    if not vias or rounded(vias[-1][0], 1) != rounded(above[0], 1):
        vias.append(above)
    for pos, rpy in vias:
        steps.append(Step(kind="move_joint", point=pts.name(pos, rpy, "via", None), speed_pct=o.travel_speed_pct))

    steps.append(Step(kind="move_joint", point=pts.name(approach.position, approach.rpy_deg, "approach", sid),
                      speed_pct=o.travel_speed_pct, seam=sid))

    along = entry_tangent(path)
    steps_touch, problem = touch_steps(seam, path, approach, along, pts, o, rays)
    steps.extend(steps_touch)

    n = len(path)
    names = [pts.name(tp.position, tp.rpy_deg, path_role(i, n, tp), sid) for i, tp in enumerate(path)]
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


def robot_visits(rs, by_id: dict[str, Seam], robots: set[str], block: str) -> list[tuple[Seam, bool]]:
    """The (seam, reversed) visits of robot sequence ``rs``; :class:`UserInputError` when the
    cell (its robot names ``robots``) lacks the robot or block ``block``'s seams (``by_id``)
    lack a seam."""
    if rs.robot not in robots:
        raise UserInputError(f"sequence names robot {rs.robot!r}, the cell has {', '.join(sorted(robots))}")
    for v in rs.visits:
        if v.seam not in by_id:
            raise UserInputError(f"sequence of robot {rs.robot} names seam {v.seam!r}, "
                                 f"which the seam set of block {block!r} lacks")
    return [(by_id[v.seam], v.reversed) for v in rs.visits]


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
        ``programs`` in the sequence's robot order, ``skipped`` the case-3 seams,
        ``untouched`` the seams welded without touch sensing.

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
        visits = robot_visits(rs, by_id, robots, seams.block)
        pts, steps = ProgramPoints(), [Step(kind="home", speed_pct=o.travel_speed_pct)]
        prev: tuple[Seam, TeachingPoint] | None = None
        for seam, reversed_ in visits:
            if seam.torch_case == 3:
                skipped.append(SkippedSeam(seam=seam.id, robot=rs.robot,
                                           reason="case 3: concave and unavailable part (seed 1 Fig. 11c)"))
                continue
            retreat, problem = plan_visit(seam, reversed_, prev, pts, steps, o, boxes, rays)
            if problem is not None:
                untouched.append(SkippedSeam(seam=seam.id, robot=rs.robot, reason=problem))
            prev = (seam, retreat)
        if prev is None:
            continue
        r = prev[1]
        top = (r.position[0], r.position[1], seam_top_mm(prev[0]) + o.clearance_mm)
        steps.append(Step(kind="move_joint", point=pts.name(top, r.rpy_deg, "via", None), speed_pct=o.travel_speed_pct))
        steps.append(Step(kind="home", speed_pct=o.travel_speed_pct))
        programs.append(NeutralProgram(name=f"{block_name}_{rs.robot}", robot=rs.robot, block=block_name,
                                       points=pts.points, steps=steps))
    return PlanResult(programs=programs, skipped=skipped, untouched=untouched)
