"""The ``fanuc`` program writer: neutral programs → FANUC ASCII programs (.LS).

One ``<NAME>.LS`` per neutral program (one per robot) in ``<folder>/`` of the output
folder (default ``fanuc/``), CRLF line endings. ``NAME`` is the neutral program's name
made a FANUC program name (upper case, ``[A-Z0-9_]``, starting with a letter, at most
``max_name_length`` characters). The writer parses and checks every file it writes
(:mod:`olp_fanuc.checks`), so a program that the controller would refuse is an error here.

Mapping of the neutral steps (``UFRAME_NUM=0``: positions in the robot's world frame,
``UTOOL_NUM=utool``: the tool frame holding the robot model's TCP):

- ``home`` → ``J P[n] s% FINE`` to a joint-form position (the mount's or model's home);
- ``move_joint`` → ``J P[n] s% CNTc`` for via points (``via_cnt``), ``FINE`` otherwise;
- ``move_linear`` → ``L P[n] v mm/sec FINE``; between arc on and off the speed is the
  weld schedule's ``WELD_SPEED`` (``weld_speed: schedule``) or the seam's own mm/s;
- ``move_circular`` → ``C P[via]`` + continuation ``P[end] <speed> FINE``;
- ``touch`` → ``Search Start[s] PR[r]`` once, then the search motion ``L P[k] … FINE
  Search[±X|Y|Z]`` from the touch start point (the direction snapped to the nearest axis
  of the world frame; a warning when it is more than 5° off), ``Search End`` after the
  last touch, ``Touch Offset PR[r]`` … ``Touch Offset End`` around the weld;
  ``shift`` (the back-off) writes no line: FANUC's touch schedule returns to the
  search start after each touch;
- ``arc_on`` / ``arc_off`` → the motion options ``Arc Start[i]`` / ``Arc End[i]`` on the
  moves to the weld start and end (ArcTool), plus ``Weave Sine[w]`` … ``Weave End`` for
  seams with a weaving amplitude; for point tasks (SpotTool) ``SPOT[…]`` on the move to
  the spot, nothing for arc off.

Gantry robots (``fanuc_m6ib_gantry``): the controller drives the gantry as motion group 2,
``DEFAULT_GROUP = 1,1,*,*,*``; every position has GP1 (the arm: Cartesian in the arm's own
world frame, which moves with the gantry head, or joint form) and GP2 (the gantry axes in
joint form: x, y, z mm, r deg). Touch directions are snapped to the axes of group 1's
frame at the search point.

**Which configuration each position carries.** When the plan has seam choices for the
robot (every plan of the ``standard`` planner), the writer simulates the plan exactly as the
``check`` stage does (:func:`planned_configurations`: :func:`olp_core.simulate.robot_simulator`
with the plan's motion settings, :func:`olp_core.simulate.point_configurations` with its
seam choices) and writes, per point, that simulation's configuration: GP2 its gantry values
(to the 3 written decimals), GP1 the point's pose in group 1's frame at those written
gantry values with the CONFIG (F/N, U/D, T/B and the turns of J1, J4, J6) of its arm
joints; ``HOME`` is the simulator's home. The .LS is then the motion the check verified:
station held (``hold``) or tracked at the plan's heading (``track``), the plan's IK branch
and wrist turns, vias above the seam points as the check places them. Only where that
simulation gives no configuration — a plan without seam choices (e.g. a test's program),
or a point of a seam no configuration reaches / a via without one (a warning lists them) —
the writer places the point itself: gantry robots by :mod:`olp_fanuc.gantry_positions`
(its own station rule, ``gantry_standoff_mm`` / ``gantry_height_mm``), floor arms by the
IK branch nearest the previous configuration.

Positions: Cartesian (X Y Z mm, W P R deg in the robot's world frame) with the CONFIG
of that configuration (:mod:`olp_fanuc.config`); a pose out of reach is written with the
default CONFIG ``'N U T, 0, 0, 0'`` and a warning (``unreachable: error`` makes it an
error). A point the program reaches twice (a hole's start and end) is one position, with
the configuration of its first arrival. Spot points
that carry a robot configuration (``joints-csv`` + ``point-task``) are **joint-form**
positions, so the controller reproduces the configurations exactly; with
``spot_path: joint`` the spots are visited one after the other by direct joint moves (the
motion the joint metric of seed 2 eq. 5 measures), the planner's approach before the
first spot and retreat after the last kept; ``spot_path: planned`` keeps every planned
via, approach and retreat.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any, Literal

from pydantic import Field

from olp_core.stages import Options, ProgramWriter

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.stages import WriteInputs
    from olp_core.domain import NeutralProgram, ProgramSet, Step
    from olp_fanuc.ls_format import LsProgram

AXIS_SNAP_WARN_DEG = 5.0


def fanuc_program_name(name: str, max_length: int = 36) -> str:
    """A FANUC program name from any name: upper case, ``[A-Z0-9_]``, a letter first
    (``P`` is prefixed to a leading digit or underscore), at most ``max_length`` characters;
    a long name is cut before its robot suffix, which survives.

    >>> fanuc_program_name("FR65-74sl_R1")
    'FR65_74SL_R1'
    >>> fanuc_program_name("FR65-74sl-double-bottom-aft-section_R2")
    'FR65_74SL_DOUBLE_BOTTOM_AFT_SECTI_R2'
    """
    from olp_core.naming import truncate_keeping_suffix

    s = re.sub(r"[^A-Z0-9_]+", "_", name.upper())
    s = re.sub(r"_{2,}", "_", s).strip("_")
    if not s or not s[0].isalpha():
        s = "P" + s
    return truncate_keeping_suffix(s, max_length).rstrip("_") or "P"


def ls_text_from_name(name: str) -> str:
    """``name`` (from a CAD file) as text an .LS comment or remark can hold: ASCII only
    (accents dropped: ``Blök`` → ``Blok``), without ``"`` and ``;``, which end them.

    >>> ls_text_from_name('Blök "7"; Æ')
    'Blok 7 '
    """
    import unicodedata

    s = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode("ascii")
    return re.sub(r'["; \x00-\x1f\x7f]+', lambda m: " " if " " in m.group(0) else "", s)


class FanucLsWriter(ProgramWriter):
    """FANUC ASCII programs (.LS): ArcTool for seams, SpotTool for point tasks."""

    class Options(Options):
        folder: str = Field("fanuc", description="sub-folder of the output folder for the .LS files")
        process: Literal["auto", "arc", "spot"] = Field(
            "auto", description="ArcTool or SpotTool instructions; auto: spot when every seam is a SPOT point task")
        arc_start: int = Field(1, ge=1, le=99, description="weld schedule of Arc Start[i]")
        arc_end: int = Field(1, ge=1, le=99, description="end (crater) schedule of Arc End[i]")
        weld_speed: Literal["schedule", "programmed"] = Field(
            "schedule", description="weld moves at WELD_SPEED (the schedule's) or at the seam's own mm/s")
        weave: int | None = Field(1, ge=1, le=99,
                                  description="Weave Sine[w] schedule for seams with weaving; null: never")
        touch: bool = Field(True, description="write the planner's touch sensing as Search/Touch Offset")
        search_schedule: int = Field(1, ge=1, le=99, description="touch schedule of Search Start[s]")
        touch_register: int = Field(10, ge=1, le=100, description="position register PR[r] for the found offset")
        spot: str = Field("SD=1,P=1,S=1,ED=1", pattern=r"^[A-Za-z]+=[0-9.]+(,[A-Za-z]+=[0-9.]+)*$",
                          description="schedules of SPOT[...] (SD start distance, P pressure, S weld, ED end distance)")
        spot_path: Literal["joint", "planned"] = Field(
            "joint", description="joint: direct joint moves from spot to spot; planned: the planner's vias")
        spot_speed_pct: float | None = Field(
            None, gt=0, le=100, description="speed of the moves between spots, %; default the planner's travel speed")
        via_cnt: int = Field(50, ge=0, le=100, description="CNT of moves through via points (FINE elsewhere)")
        utool: int = Field(1, ge=1, le=10, description="UTOOL_NUM: the tool frame holding the model's TCP")
        max_name_length: int = Field(36, ge=1, le=36, description="longest program name the controller takes")
        comment: str | None = Field(None, max_length=16, pattern=r'^[ !#-:<-~]*$',
                                    description="program COMMENT (default: the block name, 16 characters)")
        stamp: str = Field("00-01-01 00:00:00", pattern=r"^\d\d-\d\d-\d\d \d\d:\d\d:\d\d$",
                           description="CREATE/MODIFIED date 'yy-mm-dd hh:mm:ss' (fixed: same input, same bytes)")
        unreachable: Literal["warn", "error"] = Field(
            "warn", description="a Cartesian point out of reach: warn (default CONFIG written) or fail")
        gantry_standoff_mm: float | None = Field(
            None, ge=0, description="gantry robots, points the plan gives no configuration for: mount point "
            "behind the TCP, mm (default: the model's)")
        gantry_height_mm: float | None = Field(
            None, ge=0, description="gantry robots, points the plan gives no configuration for: mount point "
            "above the TCP, mm (default: the model's)")

    def run(self, inputs: "WriteInputs", ctx: "StageContext") -> "ProgramSet":
        from olp_core.domain import ProgramSet, WrittenProgram
        from olp_core.errors import UserInputError
        from olp_core.naming import safe_filename
        from olp_fanuc.ls_writer import ls_text

        o = self.options
        folder = "/".join(safe_filename(p) for p in o.folder.replace("\\", "/").split("/") if p) or "fanuc"
        written = []
        names: dict[str, str] = {}
        programs = inputs.plan.programs
        seams = inputs.seams.by_id()
        for prog in programs:
            name = fanuc_program_name(prog.name, o.max_name_length)
            if name in names:
                raise UserInputError(f"programs {names[name]!r} and {prog.name!r} would both be FANUC program {name}")
            names[name] = prog.name
            planned = planned_configurations(ctx, inputs.plan, prog, seams)
            ls = ls_program_from_neutral(prog, name, ctx, o, seams, planned)
            text = ls_text(ls)
            model = ctx.robot_model(ctx.cell.robot(prog.robot).model)
            self_check(text, f"{name}.LS", model, o.max_name_length, controller_limits(model, ctx.cell))
            path = ctx.output_path(folder, f"{name}.LS")
            path.write_bytes(text.encode("ascii"))
            written.append(WrittenProgram(robot=prog.robot, name=name, files=[ctx.relative(path)]))
        return ProgramSet(writer="fanuc", neutral=list(programs), written=written)


def self_check(text: str, filename: str, robot, max_name_length: int,
               limits: tuple[list[float], list[float]] | None = None) -> None:
    """Parse ``text`` and raise on the first error the controller's checks find
    (``limits``: the joint ranges in place of the model's, see :func:`controller_limits`)."""
    from olp_fanuc.checks import check_program, raise_on_errors
    from olp_fanuc.ls_parser import parse_ls

    parsed = parse_ls(text, filename)
    raise_on_errors(parsed, check_program(parsed, robot, max_name_length=max_name_length, limits=limits))


def controller_limits(robot, cell) -> tuple[list[float], list[float]]:
    """The joint ranges the controller enforces (deg; mm for linear axes): the model's,
    its gantry axes (the joints before the arm) narrowed to the cell's travel
    ``cell.gantry`` (X, Y, Z spans and rotation range). A robot's ``zone`` is a planning
    rule, not a controller limit, and is not applied."""
    lo, hi = list(robot.lower_deg), list(robot.upper_deg)
    off = robot.dof - 6 if robot.dof > 6 else 0
    g = cell.gantry if cell is not None else None
    if off == 4 and g is not None:
        for i, (a, b) in enumerate((g.span_x_mm, g.span_y_mm, g.span_z_mm, g.rotation_deg)):
            lo[i], hi[i] = max(lo[i], a), min(hi[i], b)
    return lo, hi


def station_params(model_name: str, o) -> dict[str, float]:
    """The gantry station rule's parameters for ``model_name``: the writer's options when
    set, else the model's (:data:`olp_fanuc.robot_models.STATION_RULE`), else the rule's
    defaults."""
    from olp_fanuc.robot_models import STATION_RULE

    params = dict(STATION_RULE.get(model_name, {}))
    if o.gantry_standoff_mm is not None:
        params["standoff_mm"] = o.gantry_standoff_mm
    if o.gantry_height_mm is not None:
        params["height_mm"] = o.gantry_height_mm
    return params


def planned_configurations(ctx: "StageContext", plan, prog: "NeutralProgram", seams: dict | None = None
                           ) -> "tuple[Any, dict[str, Any]] | None":
    """The home configuration and the configuration (controller values, (n,)) of each point
    of ``prog`` as the check stage simulates the plan: the simulator's home (the gantry
    clamped into the robot's zone as the plan's motion settings keep it) and
    :func:`olp_core.simulate.point_configurations` with the plan's motion settings and seam
    choices (gantry mode, station, station rule, approach configuration). None when the
    plan carries no seam choices for the program's robot (a plan not made by a planner,
    e.g. a test's): the writer then places the points itself."""
    from olp_core.simulate import point_configurations, robot_simulator

    robot_plan = next((r for r in plan.robots if r.robot == prog.robot and (r.program is prog or r.program == prog)),
                      None)
    if robot_plan is None or not robot_plan.seams:
        return None
    mount = ctx.cell.robot(prog.robot)
    sim = robot_simulator(ctx.robot_model(mount.model), mount, ctx.cell, plan.motion, seams)
    home = sim.solver.home()
    return home, point_configurations(sim, prog, home, choices={s.seam: s for s in robot_plan.seams})


def robot_solver(ctx: "StageContext", robot: str, o):
    """The :class:`~olp_core.kinematics.solver.RobotSolver` of cell robot ``robot``."""
    from olp_core.kinematics.solver import RobotSolver

    mount = ctx.cell.robot(robot)
    model = ctx.robot_model(mount.model)
    return RobotSolver(model, mount, ctx.cell, gantry_params=station_params(model.name, o))


def group1_frame(solver, gantry_values):
    """Pose (4×4, mm) in {W} of motion group 1's world frame: the robot's base for a floor
    arm; for an arm on a gantry, the arm's own base frame (FANUC's world frame of the arm:
    on its J1 axis at J2 height, moving with the gantry head) at ``gantry_values`` (4,)."""
    import numpy as np

    g = np.asarray(gantry_values, float)
    if solver.gantry is None or len(g) == 0:
        return solver.world_base
    return solver.world_base @ solver.ik.arm_base_pose(np.concatenate([g, np.zeros(solver.n - len(g))]))


def group1_rotation(solver, q):
    """Rotation (3×3) in {W} of group 1's frame at configuration ``q`` (n,)."""
    off = solver.kin.arm_offset if solver.gantry is not None else 0
    return group1_frame(solver, list(q)[:off])[:3, :3]


def _joint_path_steps(prog: "NeutralProgram", spot_joints: dict[str, list[float]], speed_pct: float | None
                      ) -> list["Step"]:
    """The steps of a point-task program with direct joint moves from spot to spot: the
    first spot's approach, every spot in order, the last spot's retreat."""
    from olp_core.domain import Step

    steps = prog.steps
    order: list[str] = []
    for s in steps:
        if s.seam is not None and s.seam not in order:
            order.append(s.seam)
    if not order or any(sid not in spot_joints for sid in order):
        return list(steps)

    def spot_step(sid: str) -> int:
        for i, s in enumerate(steps):
            if s.seam == sid and s.kind in ("move_linear", "move_joint") and prog.point(s.point).role == "start":
                return i
        raise AssertionError(sid)

    def arc_steps(sid: str) -> list[Step]:
        return [s for s in steps if s.seam == sid and s.kind in ("arc_on", "arc_off")]

    first = spot_step(order[0])
    pct = speed_pct
    if pct is None:
        pct = next((s.speed_pct for s in steps[:first] if s.kind == "move_joint" and s.speed_pct), 30.0)
    out = list(steps[: first + 1]) + arc_steps(order[0])
    for sid in order[1:]:
        i = spot_step(sid)
        out.append(Step(kind="move_joint", point=steps[i].point, speed_pct=pct, seam=sid))
        out += arc_steps(sid)
    last_off = max(i for i, s in enumerate(steps) if s.seam == order[-1] and s.kind == "arc_off")
    out += steps[last_off + 1:]
    return out


def ls_program_from_neutral(prog: "NeutralProgram", name: str, ctx: "StageContext", o,
                            seams: dict | None = None, planned: "tuple[Any, dict[str, Any]] | None" = None
                            ) -> "LsProgram":
    """The :class:`LsProgram` of one neutral program (see the module docstring); ``seams``:
    seam id → Seam (the joint configurations of point tasks); ``planned``: the home and, per
    point name, the configuration of the plan's simulation (:func:`planned_configurations`;
    None: the writer places every point itself)."""
    import numpy as np

    from olp_core.domain.seam import GeometryClass
    from olp_core.errors import UnreachableError, UserInputError
    from olp_core.geometry.rotations import inverse_pose, pose_from_xyzwpr, xyzwpr_from_pose
    from olp_fanuc.config import config_from_joints
    from olp_fanuc.gantry_positions import gantry_solutions
    from olp_fanuc.ls_format import FanucConfig, GroupPosition, LsAttributes, LsLine, LsPosition, LsProgram

    mount = ctx.cell.robot(prog.robot)
    model = ctx.robot_model(mount.model)
    solver = robot_solver(ctx, prog.robot, o)
    gantry = solver.gantry is not None
    kin = solver.kin
    seams = seams or {}
    used = [seams[s.seam] for s in prog.steps if s.seam is not None and s.seam in seams]
    spot = o.process == "spot" or (o.process == "auto" and bool(used)
                                   and all(s.geometry_class == GeometryClass.SPOT for s in used))
    spot_joints = {sid: s.points[0].joints_deg for sid, s in seams.items()
                   if s.geometry_class == GeometryClass.SPOT and s.points[0].joints_deg is not None}
    for sid, q in spot_joints.items():
        if spot and len(q) != kin.n and any(st.seam == sid for st in prog.steps):
            raise UserInputError(f"seam {sid} gives a configuration of {len(q)} joints; robot {prog.robot} "
                                 f"({model.name}) has {kin.n}")
    home = solver.home() if planned is None else np.asarray(planned[0], float)
    planned_q = None if planned is None else planned[1]
    steps = list(prog.steps)
    if spot and o.spot_path == "joint":
        steps = _joint_path_steps(prog, spot_joints, o.spot_speed_pct)

    positions: list[LsPosition] = []
    numbers: dict[str, int] = {}
    unreachable: list[str] = []
    q_prev = home
    frame_rot: dict[int, np.ndarray] = {}
    """Per position number: rotation of group 1's frame (its world frame) in {W}."""
    n_gantry = kin.arm_offset if gantry else 0
    units = ["mm" if pr else "deg" for pr in kin.prismatic[:n_gantry]]
    own_rule: dict[str, object] = {}
    by_rule: list[str] = []
    """Positions placed by the writer's own rule although the plan's simulation was given."""

    def solution(pname: str):
        if not own_rule:
            own_rule.update(gantry_solutions(prog, solver))
        return own_rule[pname]

    def w3(values) -> list[float]:
        return [round(float(v), 3) + 0.0 for v in values]

    def gantry_group(g) -> GroupPosition:
        return GroupPosition(group=2, uf=0, ut=o.utool, joints=w3(g), joint_units=units)  # type: ignore[arg-type]

    def add_position(key: str, groups: list[GroupPosition], rot) -> int:
        numbers[key] = len(positions) + 1
        positions.append(LsPosition(number=numbers[key], groups=groups))
        frame_rot[numbers[key]] = rot
        return numbers[key]

    def joint_position(key: str, q) -> int:
        if key not in numbers:
            groups = [GroupPosition(uf=0, ut=o.utool, joints=w3(q[n_gantry:]))]
            if gantry:
                groups.append(gantry_group(q[:n_gantry]))
            add_position(key, groups, group1_rotation(solver, q))
        return numbers[key]

    def point_number(pname: str) -> int:
        nonlocal q_prev
        if pname in numbers:
            return numbers[pname]
        pt = prog.point(pname)
        if pt.role == "start" and pt.seam in spot_joints and spot:
            q = spot_joints[pt.seam]
            q_prev = np.asarray(q, float)
            return joint_position(pname, q)
        t_w = pose_from_xyzwpr([*pt.position, *pt.rpy_deg])
        exc: UnreachableError | None = None
        q = None
        if planned_q is not None and pname in planned_q:
            q = np.asarray(planned_q[pname], float)
            g = np.asarray(w3(q[:n_gantry]))
        elif gantry:
            sol = solution(pname)
            g = np.asarray(w3(sol.gantry))
            q, exc = sol.q, sol.error
        else:
            g = np.zeros(0)
            try:
                q = solver.solve(t_w, q_near=q_prev).best
            except UnreachableError as e:
                exc = e
        # group 1's pose: the TCP in the arm's world frame at the written gantry values
        t_frame = group1_frame(solver, g)
        v = xyzwpr_from_pose((inverse_pose(t_frame) if gantry else solver.base_world) @ t_w)
        if q is not None:
            config = config_from_joints(kin, q)
            q_prev = q
        else:
            where = (f"{name}: P[{len(positions) + 1}] ({pname}, {pt.role}"
                     + (f" of seam {pt.seam})" if pt.seam else ")"))
            if o.unreachable == "error":
                raise UserInputError(f"{where} is not reachable by {prog.robot} ({model.name}): {exc}") from None
            unreachable.append(f"P[{len(positions) + 1}] ({pname} {pt.role}, {exc.reason if exc else '?'})")
            config = FanucConfig()
        if planned_q is not None and pname not in planned_q:
            by_rule.append(f"P[{len(positions) + 1}] ({pname} {pt.role})")
        groups = [GroupPosition(uf=0, ut=o.utool, config=config, xyzwpr=tuple(w3(v)))]  # type: ignore[arg-type]
        if gantry:
            groups.append(gantry_group(g))
        return add_position(pname, groups, t_frame[:3, :3])

    def pct(s) -> str:
        return f"{min(100, max(1, int(round(s.speed_pct or 30.0))))}%"

    def mm_s(v: float | None) -> str:
        return f"{max(1, int(round(v or 100.0)))}mm/sec"

    lines: list[LsLine] = [LsLine(text=f"!{ls_text_from_name(prog.block)} {prog.robot}"[:33]),
                           LsLine(text="UFRAME_NUM=0"), LsLine(text=f"UTOOL_NUM={o.utool}")]
    last_motion: LsLine | None = None
    last_point: int | None = None
    in_weld = weaving = searching = offset = False
    touched_seam: str | None = None

    def motion(text: str) -> LsLine:
        nonlocal last_motion
        ln = LsLine(text=text)
        lines.append(ln)
        last_motion = ln
        return ln

    for s in steps:
        if s.kind == "home":
            n = joint_position("HOME", home)
            q_prev = home
            motion(f"J P[{n}] {pct(s)} FINE")
            last_point = n
        elif s.kind in ("move_joint", "move_linear", "move_circular") and searching:
            lines.append(LsLine(text="Search End"))
            searching = False
        if s.kind == "move_joint":
            n = point_number(s.point)
            role = prog.point(s.point).role
            term = f"CNT{o.via_cnt}" if role == "via" and o.via_cnt > 0 else "FINE"
            motion(f"J P[{n}] {pct(s)} {term}")
            last_point = n
        elif s.kind == "move_linear":
            n = point_number(s.point)
            if offset is False and touched_seam is not None and touched_seam == s.seam and not in_weld:
                lines.append(LsLine(text=f"Touch Offset PR[{o.touch_register}]"))
                offset = True
            speed = "WELD_SPEED" if in_weld and o.weld_speed == "schedule" else mm_s(s.speed_mm_s)
            motion(f"L P[{n}] {speed} FINE")
            last_point = n
        elif s.kind == "move_circular":
            via = point_number(s.via)
            n = point_number(s.point)
            speed = "WELD_SPEED" if in_weld and o.weld_speed == "schedule" else mm_s(s.speed_mm_s)
            ln = motion(f"C P[{via}]")
            ln.continuations.append(f"P[{n}] {speed} FINE")
            last_point = n
        elif s.kind == "touch" and o.touch and not spot:
            rot = frame_rot.get(last_point or 0, solver.world_base[:3, :3])
            d = rot.T @ np.asarray(s.direction, float)  # in group 1's frame
            k = int(np.argmax(np.abs(d)))
            axis = ("+" if d[k] > 0 else "-") + "XYZ"[k]
            off = float(np.degrees(np.arccos(min(1.0, abs(d[k]) / max(np.linalg.norm(d), 1e-12)))))
            if off > AXIS_SNAP_WARN_DEG:
                ctx.warn(f"{name}: touch direction of seam {s.seam} is {off:.1f} deg from {axis}; "
                         f"searched along {axis}")
            if not searching:
                lines.insert(len(lines) - 1 if last_motion is lines[-1] else len(lines),
                             LsLine(text=f"Search Start[{o.search_schedule}] PR[{o.touch_register}]"))
                searching = True
                last_motion.text += f" Search[{axis}]"  # the move to the touch start searches
            else:
                motion(f"L P[{last_point}] {mm_s(s.speed_mm_s)} FINE Search[{axis}]")
            touched_seam = s.seam
        elif s.kind == "arc_on":
            if last_motion is None:
                raise UserInputError(f"{name}: arc on before any move")
            if spot:
                last_motion.continuations.append(f"SPOT[{o.spot}]")
            else:
                last_motion.continuations.append(f"Arc Start[{o.arc_start}]")
                if o.weave is not None and s.conditions is not None and s.conditions.weave_mm > 0:
                    lines.append(LsLine(text=f"Weave Sine[{o.weave}]"))
                    weaving = True
                in_weld = True
        elif s.kind == "arc_off":
            if not spot and last_motion is not None:
                last_motion.continuations.append(f"Arc End[{o.arc_end}]")
                if weaving:
                    lines.append(LsLine(text="Weave End"))
                    weaving = False
                if offset:
                    lines.append(LsLine(text="Touch Offset End"))
                    offset = False
            in_weld = False
            touched_seam = None
    if searching:
        lines.append(LsLine(text="Search End"))

    if unreachable:
        n_cart = sum(1 for p in positions if p.groups[0].xyzwpr is not None)
        ctx.warn(f"{name}: {len(unreachable)} of {n_cart} Cartesian positions are out of reach of {prog.robot} "
                 f"({model.name}) and carry the default CONFIG 'N U T, 0, 0, 0' (the controller stops there): "
                 + ", ".join(unreachable[:8]) + (" ..." if len(unreachable) > 8 else ""))
    if by_rule:
        ctx.warn(f"{name}: {len(by_rule)} positions are not reached by the plan's simulation (their seam or via "
                 f"has no configuration) and are placed by the writer's own rule: " + ", ".join(by_rule[:8])
                 + (" ..." if len(by_rule) > 8 else ""))
    comment = o.comment if o.comment is not None else ls_text_from_name(prog.block)[:16]
    attr = LsAttributes(comment=comment, create=o.stamp, modified=o.stamp, file_name=name[:8],
                        line_count=len(lines), default_group="1,1,*,*,*" if gantry else "1,*,*,*,*")
    appl = (["  SPOT : TRUE ;", "  SPOT Welding Equipment Number : 1 ;"] if spot
            else ["  ARC Welding Equipment : 1,*,*,*,*;"])
    return LsProgram(name=name, attr=attr, appl=appl, lines=lines, positions=positions)
