"""The DSME robot-language interpreter: runs a standard (or job) program on one robot.

This is the controller's own code path (seed 1 §3: kinematics, motion planning and
interpreter "identical to those of the real controller's"): instructions are turned
into motions by the shared motion library (:mod:`olp_core.motion`, 5 ms interpolation,
16 ms samples) with the shared kinematics (:mod:`olp_core.kinematics`, Pinocchio FK and
the analytic IK), and every 16 ms sample is yielded to the caller (the server's run
thread, which keeps the trace and streams the state).

Instruction semantics (the instruction set is documented in the plugin README):

===========  ==========================================================================
``RHOME``    joint move of the arm to the home configuration (``HF=1``: the model's
             home; ``HF=2``: the same arm home with the gantry axes where they are)
``GETP``     ``Pnn`` ← current TCP position + (dx, dy, dz) mm (``CRD=BASE``/``WORLD``:
             axes of {W}; ``CRD=TOOL``: axes of the tool)
``PSET``     ``Pnn`` ← (x, y, z) mm
``GMOVJ``    joint move of all axes to a teaching point: the gantry's heading turns to
             the point's torch direction and its station follows the rule of
             :mod:`olp_core.kinematics.gantry` (the checker's rule), the arm from the IK
``RMOVJ``    the same joint move keeping the gantry's heading (the gantry still goes to
             the station rule's position: the rule the checker plans every point with)
``RMOVL``    linear TCP move (orientation slerped) at V mm/s, trapezoidal; the gantry
             follows the TCP on the station rule (its start offset fading out along
             the move); ``D`` dwell s
``RMOVC``    circular TCP move through the mid point to the end point, likewise
``RTOUCH``   touch search along (X, Y, Z) for at most L mm at V mm/s, contact by ray
             casting against the real block; with p1 the reference point of the last
             A52 point moved to, δ = (c − p1)·d replaces the register's component along
             d (``P00``: the touch shift that A52 rules add to their points)
``RIMOV``    relative linear move by (x, y, z) mm (``CRD=BASE``/``WORLD``/``TOOL``)
``ARCON``    arc on with condition ``Cnn`` (and, in a job program, its values)
``ARCOF``    arc off
``END``      end of program
===========  ==========================================================================

Errors stop the program and carry the program line (:class:`ProgramRuntimeError`):
``undefined_point``, ``unreachable`` (out of reach or singular), ``joint_limit``,
``collision`` (when the collision world is available), ``touch`` (no plate within L),
``register`` (a register read before it was set).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any, Iterator, NamedTuple

from olp_core.errors import ProgramFileError

if TYPE_CHECKING:
    from olp_core.domain.cell import Gantry, RobotMount
    from olp_core.robots import RobotModel
    from olp_dsme_controller.program import StandardProgram
    from olp_dsme_controller.touch import BlockWorld


class Sample(NamedTuple):
    """The robot's state at one 16 ms sample.

    ``joints``: URDF joint values (deg; mm for the gantry's linear axes); ``tcp``:
    x, y, z (mm) and roll, pitch, yaw (deg) of the TCP in {W}; ``arc_on``; ``line``:
    the program line (1-based line of the ``.pgm`` file) being executed.
    """

    joints: tuple[float, ...]
    tcp: tuple[float, float, float, float, float, float]
    arc_on: bool
    line: int


class ProgramRuntimeError(Exception):
    """An error that stops a running program, at a line of its ``.pgm`` file."""

    def __init__(self, code: str, message: str, *, line: int | None, file: str | None = None,
                 instruction: int | None = None) -> None:
        self.code, self.message, self.line, self.file = code, message, line, file
        self.instruction = instruction
        """The instruction number (``003``) of the failing line, when known."""
        where = f"{file}:{line}: " if file and line else (f"line {line}: " if line else "")
        super().__init__(f"{where}{message}")


@lru_cache(maxsize=None)
def _registered_models() -> Any:
    from olp_core.plugins import load_plugins

    return load_plugins(strict=False).registry


def robot_model_by_name(name: str) -> "RobotModel":
    """The registered robot model ``name`` (any plugin's)."""
    from olp_core.errors import UserInputError

    registry = _registered_models()
    try:
        entry = registry.get("robot_model", name)
    except UserInputError as exc:
        raise UserInputError(str(exc)) from None
    return entry.impl()


def program_from_texts(name: str, parts: dict[str, bytes]) -> "StandardProgram":
    """Parse the three parts of a program as received (UTF-8 bytes) and check that every
    teaching point an instruction uses has an rpy and a rule entry.

    Raises
    ------
    ProgramFileError
        Naming ``<name>.<part>``, the line and column; an undefined teaching point is
        reported at the line of the first instruction that uses it.
    """
    from olp_dsme_controller.program import StandardProgram, parse_pgm, parse_rpy, parse_rule

    texts = {}
    for part in ("pgm", "rpy", "rule"):
        path = f"{name}.{part}"
        try:
            texts[part] = parts[part].decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ProgramFileError(f"not UTF-8 text (byte {exc.start})", path=path) from None
    pgm = parse_pgm(texts["pgm"], f"{name}.pgm")
    rpy = parse_rpy(texts["rpy"], f"{name}.rpy")
    rule = parse_rule(texts["rule"], f"{name}.rule")
    for f, ext in ((pgm, "pgm"), (rpy, "rpy"), (rule, "rule")):
        if f.name != name:
            raise ProgramFileError(f"header names {f.name!r}, expected {name!r}", path=f"{name}.{ext}", line=1,
                                   column=2)
    program = StandardProgram(name=name, pgm=pgm, rpy=rpy, rule=rule)
    rpy_names = {e.name for e in rpy.entries}
    rule_names = {e.name for e in rule.entries}
    for ins in pgm.instructions:
        for key in ("via", "point"):
            p = ins.args().get(key)
            if p is None:
                continue
            missing = [ext for ext, names in (("rule", rule_names), ("rpy", rpy_names)) if p not in names]
            if missing:
                raise ProgramFileError(f"{ins.mnemonic}: undefined teaching point {p} (no entry in "
                                       f"{' or '.join(f'{name}.{m}' for m in missing)})", path=f"{name}.pgm",
                                       line=ins.line)
    return program


TICK_S = 0.005
"""Interpolation period of the controller, s (seed 1 §3)."""
TOOL_ACCEL_MM_S2 = 2000.0
"""TCP acceleration of linear and circular moves, mm/s²."""
TIP_CONTACT_MM = 10.0
"""The torch tip (the last 20 mm, radius 8 mm) may touch plates while the TCP is this close
to one, mm: the nozzle at a seam or a touch point is not a crash; any other contact is."""
MAX_REPORTED_COLLISIONS = 200
"""Collisions kept in a run's report in ``report`` mode (the first per program line)."""



CONTROLLER_SINGULAR_FRACTION = 0.5
"""The controller's singularity stop, as a fraction of the checker's ``singular_below``."""

def checker_options() -> Any:
    """The core's default motion settings (:class:`olp_core.domain.MotionSettings`): the
    gantry station rules and thresholds the controller plans each seam with (the plan
    stage's defaults)."""
    from olp_core.domain import MotionSettings

    return MotionSettings()


class ControllerKinematics:
    """Kinematics of one controller: its own Pinocchio model and data (never shared
    between robots, so robots running in parallel threads cannot disturb each other),
    IK in {W}, and the gantry rule of :mod:`olp_core.kinematics.gantry`.

    Joint values are controller values: deg (mm for the gantry's linear axes).
    """

    def __init__(self, robot: "RobotModel", mount: "RobotMount | None", gantry: "Gantry | None") -> None:
        from olp_core.domain.cell import Cell, RobotMount
        from olp_core.kinematics.chain import Kinematics
        from olp_core.kinematics.ik import IkSolver
        from olp_core.kinematics.solver import RobotSolver

        mount = mount or RobotMount(name="R1", model=robot.name)
        cell = Cell(gantry=gantry, robots=[mount]) if gantry is not None else None
        opts = checker_options()
        # The controller stops only at half the checker's singularity threshold: the checker
        # plans with that margin, so a block lying a few mm off the drawing still runs.
        solver = RobotSolver(robot, mount, cell, opts.singular_below * CONTROLLER_SINGULAR_FRACTION,
                             {"standoff_mm": opts.gantry_standoff_mm, "height_mm": opts.gantry_height_mm,
                              "zone_margin_mm": opts.gantry_zone_margin_mm})
        # RobotSolver shares one cached Kinematics per model; give this controller its own
        solver.kin = Kinematics(robot)
        solver.ik = IkSolver(solver.kin, solver.ik.singular_below)
        self.solver = solver
        self.kin = solver.kin
        self.n = self.kin.n
        self.gantry_axes = 4 if solver.gantry is not None else 0

    def home(self) -> "Any":
        return self.solver.home()

    def tcp(self, q) -> "Any":
        """TCP pose in {W} (4×4, mm) at controller values ``q``."""
        return self.solver.tcp_world(q)


def _pose(position, rotation) -> "Any":
    import numpy as np

    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = position
    return t


def _err_from_unreachable(exc: Any, what: str, line: int | None, file: str) -> ProgramRuntimeError:
    code = "joint_limit" if getattr(exc, "reason", "") == "joint_limit" else "unreachable"
    reason = getattr(exc, "reason", "out_of_reach")
    return ProgramRuntimeError(code, f"{what}: {reason.replace('_', ' ')}: {exc}", line=line, file=file)


class _Interp:
    """The running state of one execution (used by :func:`run_program` only)."""

    def __init__(self, ex: "Execution") -> None:
        import numpy as np

        self.ex = ex
        self.c = ex.controller
        self.k = self.c.kinematics()
        self.np = np
        self.program = ex.program
        self.file = f"{ex.program.name}.pgm"
        self.rpy = {e.name: e for e in ex.program.rpy.entries}
        self.rule = {e.name: e for e in ex.program.rule.entries}
        self.q = np.asarray(self.k.home(), float)
        self.arc = False
        self.line = 0
        self.tick = 0  # interpolation ticks emitted so far (global 5 ms clock)
        self.next_sample = 0  # index of the next 16 ms sample
        self.last_q = self.q.copy()
        self.collision = _CollisionProbe.create(self.c, ex.world)
        self.a52_ref: Any = None
        from olp_core.motion.planner import MotionPlanner

        self.planner = MotionPlanner(self.k.solver, accel_mm_s2=TOOL_ACCEL_MM_S2)
        self.seam_gantry: dict[str, Any] | None = None
        self.seams = _SeamPlans(self)

    # -- samples ---------------------------------------------------------------------
    def _sample(self, q) -> Sample:
        from olp_core.geometry.rotations import rpy_deg_from_matrix

        t = self.k.tcp(q)
        urdf = self.k.kin.to_urdf(q)
        r = rpy_deg_from_matrix(t[:3, :3])
        return Sample(tuple(urdf.tolist()), (float(t[0, 3]), float(t[1, 3]), float(t[2, 3]), *map(float, r)),
                      self.arc, self.line)

    def due_ticks(self, n: int) -> Any:
        """Local indices (0-based) of the next ``n`` ticks that the 16 ms sampler will read,
        plus the last one (a move's end is always computed)."""
        np = self.np
        first, last = self.tick + 1, self.tick + n
        j0 = self.next_sample
        j1 = int(np.floor(last * TICK_S / self.c.dt_s + 1e-9))
        ticks = np.floor(np.arange(j0, j1 + 1) * self.c.dt_s / TICK_S + 1e-9).astype(int)
        local = ticks[(ticks >= first) & (ticks <= last)] - first
        return np.unique(np.append(local, n - 1))

    def setpoints(self, qs, n: int | None = None, idx: Any = None) -> Iterator[Sample]:
        """Feed interpolation setpoints of 5 ms ticks; yield the 16 ms samples due.

        ``qs`` (m, n_joints) holds the setpoints of every tick of the move, or, with
        ``idx``, of the ``m`` local ticks ``idx`` of a move of ``n`` ticks (the ticks the
        sampler reads, see :meth:`due_ticks`, the last one included).
        """
        np = self.np
        qs = np.asarray(qs, float).reshape(-1, self.k.n)
        if not len(qs):
            return
        if idx is None:
            n, idx = len(qs), None
        first_tick = self.tick + 1
        last_tick = self.tick + n
        while True:
            due = int(np.floor(self.next_sample * self.c.dt_s / TICK_S + 1e-9))  # zero-order hold
            if due > last_tick:
                break
            if due < first_tick:
                q = self.last_q
            elif idx is None:
                q = qs[due - first_tick]
            else:
                q = qs[int(np.searchsorted(idx, due - first_tick))]
            self._check_stop()
            s = self._sample(q)
            if self.collision is not None and self.next_sample % self.collision.every == 0:
                self.collision.check(self, q)
            self.next_sample += 1
            yield s
        self.tick = last_tick
        self.last_q = qs[-1].copy()
        if self.arc:
            self.ex.arc_s += n * TICK_S
        self.q = qs[-1].copy()

    def final_samples(self) -> Iterator[Sample]:
        """Hold the last setpoint until the next sample time so the trace ends at rest."""
        np = self.np
        end_time = self.tick * TICK_S
        while (self.next_sample - 1) * self.c.dt_s < end_time - 1e-9:
            yield self._sample(self.last_q)
            self.next_sample += 1
        del np

    def _check_stop(self) -> None:
        stop = self.ex.stop
        if stop is not None and stop.is_set():
            raise _Stopped()

    # -- points ----------------------------------------------------------------------
    def point_pose(self, name: str) -> Any:
        from olp_core.geometry.rotations import matrix_from_rpy_deg

        if name not in self.rule or name not in self.rpy:
            raise ProgramRuntimeError("undefined_point", f"undefined teaching point {name}", line=self.line,
                                      file=self.file)
        shift = self.ex.registers.get("P00", (0.0, 0.0, 0.0))
        rule = self.rule[name]
        pos = rule.position_mm(shift)
        return _pose(pos, matrix_from_rpy_deg(*self.rpy[name].rpy_deg))

    def moved_to(self, name: str) -> None:
        """Remember the reference point p1 of an A52 point the robot moved to (RTOUCH measures from it)."""
        rule = self.rule.get(name)
        if rule is not None and rule.code == "A52":
            self.a52_ref = self.np.array(rule.numbers[:3], float)

    # -- motions (olp_core.motion.planner: the checker's motion code) ---------------------
    def play(self, move: Any, what: str) -> Iterator[Sample]:
        """Run a planned move on the 5 ms clock; yield the 16 ms samples it covers.

        Only the ticks the sampler reads (and the move's last tick) are evaluated."""
        np = self.np
        n = move.n_steps(TICK_S)
        if n == 0:
            return
        idx = self.due_ticks(n)
        t = np.minimum((idx + 1) * TICK_S, move.duration_s)
        yield from self.setpoints(move.positions_at(t), n, idx)
        self.q = np.asarray(move.q_end, float).copy()
        self.last_q = self.q.copy()

    def _unreachable(self, exc: Any, what: str) -> ProgramRuntimeError:
        return _err_from_unreachable(exc, what, self.line, self.file)

    def joint_move(self, q1, pct: float, what: str = "joint move") -> Iterator[Sample]:
        np = self.np
        q1 = np.asarray(q1, float)
        viol = self.k.kin.limit_violations(q1)
        if viol or not self.k.solver.within_limits(q1):
            raise ProgramRuntimeError("joint_limit", f"{what}: target beyond a joint limit: " + (
                "; ".join(viol) or "outside the cell's gantry range"), line=self.line, file=self.file)
        yield from self.play(self.planner.joint(self.q, q1, pct), what)

    def _gantry_mode(self) -> dict[str, Any]:
        """Cartesian moves of a gantry robot: the gantry tracks the TCP at the current
        heading when it stands on the station rule's position, else it holds still."""
        k = self.k
        if not k.gantry_axes:
            return {}
        if self.seam_gantry is not None:  # the mode the seam's plan chose (hold / track)
            return dict(self.seam_gantry)
        np = self.np
        heading = float(self.q[3])
        station = k.solver.gantry_values(k.tcp(self.q)[None], heading, heading_deg=heading)[0]
        off = np.abs(station - self.q[:4])
        if off[:3].max() > 1.0 or off[3] > 0.1:
            return {"hold_gantry": True}
        return {"heading_deg": heading}

    def linear_to(self, target, speed_mm_s: float, what: str) -> Iterator[Sample]:
        from olp_core.errors import UnreachableError

        mode = self._gantry_mode()
        try:
            move = self.planner.linear(self.q, target, speed_mm_s, **mode)
        except UnreachableError as exc:
            move = self._retry_tracking(lambda m: self.planner.linear(self.q, target, speed_mm_s, **m), mode, exc,
                                        what)
        yield from self.play(move, what)

    def _retry_tracking(self, plan: Any, mode: dict[str, Any], exc: Any, what: str) -> Any:
        """A seam planned with the gantry holding whose move fails on the touch-shifted
        points (a few mm off the nominal ones the plan was checked on): the checker's
        second gantry mode, the gantry following the TCP at its heading, for this move."""
        from olp_core.errors import UnreachableError

        if not mode.get("hold_gantry"):
            raise self._unreachable(exc, what) from None
        try:
            return plan({"heading_deg": float(self.q[3])})
        except UnreachableError:
            raise self._unreachable(exc, what) from None

    def circular_to(self, via, target, speed_mm_s: float, what: str) -> Iterator[Sample]:
        from olp_core.errors import UnreachableError
        from olp_core.geometry.arcs import DegenerateArcError

        mode = self._gantry_mode()
        try:
            move = self.planner.circular(self.q, via, target, speed_mm_s, **mode)
        except UnreachableError as exc:
            move = self._retry_tracking(lambda m: self.planner.circular(self.q, via, target, speed_mm_s, **m), mode,
                                        exc, what)
        except DegenerateArcError as exc:
            raise ProgramRuntimeError("bad_arc", f"{what}: {exc}", line=self.line, file=self.file) from None
        yield from self.play(move, what)

    def dwell(self, seconds: float) -> Iterator[Sample]:
        from olp_core.motion.planner import Dwell

        yield from self.play(Dwell(self.q, seconds), "dwell")


_JOINT = ("GMOVJ", "RMOVJ")
_CARTESIAN = ("RMOVL", "RMOVC", "RTOUCH", "RIMOV")
_SEAM_END = ("GMOVJ", "RMOVJ", "RHOME", "END", "PSET")


class _PlanPoint:
    """A teaching point as the checker's simulator reads it (nominal: ``P00`` = 0)."""

    def __init__(self, position: Any, rpy_deg: Any, role: str) -> None:
        self.position = tuple(float(v) for v in position)
        self.rpy_deg = tuple(float(v) for v in rpy_deg)
        self.role = role


class _PlanProgram:
    """The teaching points of a program for :class:`~olp_core.check.program_motion.ProgramSimulator`."""

    def __init__(self) -> None:
        self.points: dict[str, _PlanPoint] = {}

    def point(self, name: str) -> _PlanPoint:
        return self.points[name]


class _SeamPlans:
    """The per-seam choices of the checker (:mod:`olp_core.check.program_motion`): at a
    seam's approach (a joint move followed by Cartesian moves) the gantry mode (hold at
    the seam's station / track at its heading) and the IK branch and wrist turns that
    carry the whole seam, planned once on the nominal points; the via points before it
    as the checker places them (:meth:`ProgramSimulator.via_configuration`).
    """

    def __init__(self, it: "_Interp") -> None:
        from olp_core.check.program_motion import ProgramSimulator

        self.it = it
        self.ins = list(it.program.pgm.instructions)
        self.sim = ProgramSimulator(it.k.solver, it.planner, {}, stations_mm=checker_options().gantry_stations_mm)
        self.starts = {i for i in range(len(self.ins)) if self._is_seam_start(i)}
        self.plans: dict[int, Any] = {}
        self.base_rule = it.k.solver.gantry
        self.rules: dict[int, Any] = {}
        """Per tracking seam: the station rule the plan chose (the gantry follows the TCP on it)."""

    def _is_seam_start(self, i: int) -> bool:
        if self.ins[i].mnemonic not in _JOINT:
            return False
        j = i + 1
        while j < len(self.ins) and self.ins[j].mnemonic not in _SEAM_END:
            if self.ins[j].mnemonic in ("RMOVL", "RMOVC"):
                return True
            j += 1
        return False

    def _nominal(self, name: str, role: str, prog: _PlanProgram) -> None:
        it = self.it
        if name not in it.rule or name not in it.rpy:
            raise KeyError(name)
        if name not in prog.points or prog.points[name].role in ("approach", "retreat"):
            prog.points[name] = _PlanPoint(it.rule[name].position_mm((0.0, 0.0, 0.0)), it.rpy[name].rpy_deg, role)

    def plan(self, i: int) -> Any:
        """The checker's :class:`SeamResult` for the seam starting at instruction ``i``
        (None when it cannot be planned, e.g. a move in the tool frame)."""
        if i in self.plans:
            return self.plans[i]
        from olp_core.domain.program import Step

        self.plans[i] = None
        prog = _PlanProgram()
        steps: list[Any] = []
        block = [self.ins[i]]
        j = i + 1
        while j < len(self.ins) and self.ins[j].mnemonic not in _SEAM_END:
            block.append(self.ins[j])
            j += 1
        arc_on = next((k for k, x in enumerate(block) if x.mnemonic == "ARCON"), None)
        arc_off = next((k for k, x in enumerate(block) if x.mnemonic == "ARCOF"), len(block))
        start_k = None
        if arc_on is not None:
            start_k = max((k for k in range(arc_on) if block[k].mnemonic == "RMOVL"), default=None)
        last_weld = max((k for k in range(len(block)) if block[k].mnemonic in ("RMOVL", "RMOVC")
                         and arc_on is not None and arc_on < k < arc_off), default=None)
        try:
            for k, x in enumerate(block):
                a = x.args()
                m = x.mnemonic
                if k == 0:
                    self._nominal(a["point"], "approach", prog)
                    steps.append(Step(kind="move_joint", point=a["point"], speed_pct=a["speed_pct"], seam="s"))
                elif m in ("RMOVL", "RMOVC"):
                    weld = arc_on is not None and arc_on < k < arc_off
                    role = ("start" if k == start_k else ("end" if k == last_weld else "mid") if weld
                            else ("retreat" if k > arc_off else "approach"))
                    self._nominal(a["point"], role, prog)
                    if m == "RMOVC":
                        self._nominal(a["via"], "mid" if weld else role, prog)
                        steps.append(Step(kind="move_circular", point=a["point"], via=a["via"],
                                          speed_mm_s=a["speed_mm_s"], seam="s"))
                    else:
                        steps.append(Step(kind="move_linear", point=a["point"], speed_mm_s=a["speed_mm_s"], seam="s"))
                elif m == "RTOUCH":
                    d = [a["dir_x"], a["dir_y"], a["dir_z"]]
                    n = sum(c * c for c in d) ** 0.5
                    steps.append(Step(kind="touch", direction=tuple(c / n for c in d), distance_mm=a["distance_mm"],
                                      speed_mm_s=a["speed_mm_s"], seam="s"))
                elif m == "RIMOV":
                    if a["frame"] == "TOOL":
                        return None
                    steps.append(Step(kind="shift", offset_mm=(a["dx_mm"], a["dy_mm"], a["dz_mm"]),
                                      speed_mm_s=a["speed_mm_s"], seam="s"))
                elif m in ("ARCON", "ARCOF"):
                    steps.append(Step(kind="arc_on" if m == "ARCON" else "arc_off", seam="s"))
                else:
                    return None
        except (KeyError, ValueError):
            return None
        self.prog = prog
        res = self.sim.plan_seam("s", steps, prog, self.it.q)
        if res.mode in ("hold", "track", "floor"):
            self.plans[i] = res
        if res.mode == "track":
            self.rules[i] = self._rule_of(res, prog.point(block[0].args()["point"]))
        return self.plans[i]

    def _rule_of(self, res: Any, approach: _PlanPoint) -> Any:
        """The station rule whose gantry values at the approach are the plan's."""
        from olp_core.check.program_motion import pose_of_point

        np = self.it.np
        s = self.it.k.solver
        t = pose_of_point(approach)[None]
        heading = float(res.q_approach[3])
        try:
            for rule in self.sim._rules():
                s.gantry = rule
                ups = s.gantry_values(t, heading, heading_deg=heading)[0]
                if np.allclose(ups, res.q_approach[:4], atol=1e-6):
                    return rule
        finally:
            s.gantry = self.base_rule
        return self.base_rule

    def use_rule(self, i: int | None) -> None:
        """Put the gantry on the station rule of the seam starting at ``i`` (None: the default rule)."""
        if self.base_rule is not None:
            self.it.k.solver.gantry = self.rules.get(i, self.base_rule) if i is not None else self.base_rule

    def _next_seam(self, i: int) -> int | None:
        """The seam start reached from the via point at ``i`` through via points only."""
        j = i + 1
        while j < len(self.ins) and self.ins[j].mnemonic in ("GMOVJ", "PSET") and j not in self.starts:
            j += 1
        return j if j in self.starts else None

    def joint_target(self, i: int) -> Any:
        """The configuration for the joint move at instruction ``i`` the checker would use, or None."""
        it = self.it
        if i in self.starts:
            res = self.plan(i)
            return None if res is None else it.np.asarray(res.q_approach, float)
        name = self.ins[i].args()["point"]
        if name not in it.rule or name not in it.rpy:
            return None
        pt = _PlanPoint(it.rule[name].position_mm(it.ex.registers.get("P00", (0.0, 0.0, 0.0))),
                        it.rpy[name].rpy_deg, "via")
        after_seam = i > 0 and self.ins[i - 1].mnemonic in _CARTESIAN + ("ARCOF",)
        k = None if after_seam else self._next_seam(i)
        res = self.plan(k) if k is not None else None
        below = it.q if res is None else res.q_approach
        return self.sim.via_configuration(pt, below, it.q)

    def gantry_mode(self, i: int) -> dict[str, Any] | None:
        """The Cartesian moves' gantry mode of the seam starting at ``i`` (None: no plan)."""
        if i not in self.starts or self.plan(i) is None or not self.it.k.gantry_axes:
            return None
        res = self.plans[i]
        if res.mode == "hold":
            return {"hold_gantry": True}
        return {"heading_deg": float(res.q_approach[3])}


class _Stopped(Exception):
    """The stop event was set: the run ends where it is."""


class _CollisionProbe:
    """Collision checks along the run with :mod:`olp_core.collision` (robot vs the real
    block, and the robot with itself), every ``every`` samples."""

    every = 8

    def __init__(self, world: Any, name: str) -> None:
        self.world = world
        self.name = name

    @classmethod
    def create(cls, controller: "RobotController", block: "BlockWorld | None") -> "_CollisionProbe | None":
        if controller.collision == "off":
            return None
        try:
            from olp_core.collision.robot_instance import robot_instance_from_model, world_from_mount
            from olp_core.collision.world import CollisionWorld
        except ImportError:  # collision checking not installed
            return None
        from olp_core.domain.block import Block, BlockGeometry, Mesh
        from olp_core.domain.cell import Placement

        geometry = None
        placement = None
        if block is not None:
            meshes = [Mesh(name=n, vertices=[tuple(map(float, p)) for p in v], faces=[tuple(map(int, f)) for f in fc])
                      for n, v, fc in block.meshes if len(fc)]
            geometry = Block(name=block.name, geometry=BlockGeometry(meshes=meshes))
            x, y, z, rz = block.placement
            d = block.deviation
            placement = Placement(x_mm=x + d.x_mm, y_mm=y + d.y_mm, z_mm=z + d.z_mm, rz_deg=rz + d.rz_deg)
        from olp_core.collision.world import CollisionOptions

        opts = CollisionOptions(tip_tolerance_mm=TIP_CONTACT_MM, robot_robot=False)
        inst = robot_instance_from_model(controller.name, controller.robot, world_from_mount(controller.mount),
                                         torch_radius_mm=opts.torch_radius_mm, tip_radius_mm=opts.tip_radius_mm,
                                         tip_length_mm=opts.tip_length_mm)
        return cls(CollisionWorld(geometry, [inst], placement, opts), controller.name)

    def check(self, interp: _Interp, q) -> None:
        urdf = interp.k.kin.to_urdf(q)
        # the torch tip (nozzle, wire) may touch a plate while the TCP is within
        # TIP_CONTACT_MM of one: welding, touch sensing, approaching or leaving a seam
        issues = self.world.issues_at(self.name, list(map(float, urdf)), at_seam=True)
        if not issues:
            return
        if interp.c.collision == "stop":
            raise ProgramRuntimeError("collision", f"collision: {issues[0].detail}", line=interp.line,
                                      file=interp.file)
        found = interp.ex.collisions
        if len(found) < MAX_REPORTED_COLLISIONS and (not found or found[-1]["line"] != interp.line):
            found.append({"line": interp.line, "t_s": round(interp.next_sample * interp.c.dt_s, 3),
                          "detail": issues[0].detail})


def run_program(ex: "Execution") -> Iterator[Sample]:
    """Execute ``ex.program`` instruction by instruction; yield every 16 ms sample.

    Raises
    ------
    ProgramRuntimeError
        At the line of the instruction that failed (the samples up to the failure
        have been yielded).
    """
    it = _Interp(ex)
    np = it.np
    it.touching = False
    it.after_touch = False
    it.line = ex.program.pgm.instructions[0].line if ex.program.pgm.instructions else 1
    yield it._sample(it.q)  # t = 0
    it.next_sample = 1
    try:
        for i, ins in enumerate(ex.program.pgm.instructions):
            it.index = i
            it.line = ins.line or ins.number
            it._check_stop()
            if ins.mnemonic not in ("RIMOV", "RTOUCH", "PSET", "GETP"):
                it.after_touch = False
            try:
                yield from _execute_instruction(it, ins)
            except ProgramRuntimeError as exc:
                exc.instruction = ins.number
                yield from it.final_samples()  # the robot stands where its last move ended
                raise
            ex.lines_executed += 1
            if ins.mnemonic == "END":
                break
        yield from it.final_samples()
    except _Stopped:
        return
    finally:
        ex.registers = dict(ex.registers)
    del np


def _execute_instruction(it: _Interp, ins: Any) -> Iterator[Sample]:
    np = it.np
    m = ins.mnemonic
    a = ins.args()
    ex = it.ex
    what = f"{m} {a.get('point', '')}".strip()
    if m == "RHOME":
        it.seam_gantry = None
        it.seams.use_rule(None)
        home = np.asarray(it.k.home(), float)
        q1 = home.copy()
        if a["home"] != 1 and it.k.gantry_axes:  # HF=2..: the arm's home, the gantry stays
            q1[:it.k.gantry_axes] = it.q[:it.k.gantry_axes]
        yield from it.joint_move(q1, a["speed_pct"], "RHOME")
    elif m == "PSET":
        ex.registers[a["register"]] = (a["x_mm"], a["y_mm"], a["z_mm"])
    elif m == "GETP":
        t = it.k.tcp(it.q)
        off = np.array([a["dx_mm"], a["dy_mm"], a["dz_mm"]])
        if a["frame"] == "TOOL":
            off = t[:3, :3] @ off
        ex.registers[a["register"]] = tuple(float(v) for v in t[:3, 3] + off)
    elif m in ("GMOVJ", "RMOVJ"):
        target = it.point_pose(a["point"])
        it.seams.use_rule(None)
        q1 = it.seams.joint_target(it.index)
        it.seam_gantry = it.seams.gantry_mode(it.index)
        if q1 is None:
            q1 = _joint_target(it, target, gantry=(m == "GMOVJ"), what=what)
        yield from it.joint_move(q1, a["speed_pct"], what)
        it.seams.use_rule(it.index)
        it.moved_to(a["point"])
    elif m == "RMOVL":
        yield from it.linear_to(it.point_pose(a["point"]), a["speed_mm_s"], what)
        it.moved_to(a["point"])
        if a.get("dwell_s"):
            yield from it.dwell(a["dwell_s"])
    elif m == "RMOVC":
        yield from it.circular_to(it.point_pose(a["via"]), it.point_pose(a["point"]), a["speed_mm_s"],
                                  f"RMOVC {a['via']} {a['point']}")
        it.moved_to(a["point"])
        if a.get("dwell_s"):
            yield from it.dwell(a["dwell_s"])
    elif m == "RTOUCH":
        yield from _touch(it, a)
    elif m == "RIMOV":
        t0 = it.k.tcp(it.q)
        off = np.array([a["dx_mm"], a["dy_mm"], a["dz_mm"]])
        if a["frame"] == "TOOL":
            off = t0[:3, :3] @ off
        target = t0.copy()
        target[:3, 3] += off
        yield from it.linear_to(target, a["speed_mm_s"], "RIMOV")
    elif m == "ARCON":
        it.arc = True
        if len(ex.arcs) < 10000:
            ex.arcs.append({"line": it.line, **{k: v for k, v in a.items()}})
    elif m == "ARCOF":
        it.arc = False
    elif m == "END":
        return
    else:  # the parser knows more mnemonics than this controller executes
        raise ProgramRuntimeError("unknown_instruction", f"instruction {m} is not executable", line=it.line,
                                  file=it.file)


def _joint_target(it: _Interp, target: Any, *, gantry: bool, what: str) -> Any:
    from olp_core.errors import UnreachableError

    np = it.np
    k = it.k
    solver = k.solver
    try:
        if k.gantry_axes:
            # GMOVJ: the head turns to the target's torch heading; RMOVJ keeps the heading.
            # Both put the gantry on the station rule's position for the target (the rule
            # the checker plans with), the arm reaches the point.
            heading = solver.gantry.heading_deg(target[:3, 2], previous_deg=float(it.q[3])) if gantry \
                else float(it.q[3])
            return solver.solve(target, q_near=it.q, heading_deg=heading).best
        sols = solver.ik.solve(solver.base_world @ target, it.q, None)
        inside = [q for q in sols.q if solver.within_limits(q)]
        if not inside:
            raise UnreachableError("every solution is outside the cell's axis ranges", "joint_limit")
        return np.asarray(inside[0])
    except UnreachableError as exc:
        raise _err_from_unreachable(exc, what, it.line, it.file) from None


def _touch(it: _Interp, a: dict[str, Any]) -> Iterator[Sample]:
    np = it.np
    ex = it.ex
    d = np.array([a["dir_x"], a["dir_y"], a["dir_z"]], float)
    d /= np.linalg.norm(d)
    length = float(a["distance_mm"])
    t0 = it.k.tcp(it.q)
    if ex.world is None:
        raise ProgramRuntimeError("touch", "RTOUCH needs the block geometry: send the block to the controller "
                                  "before running a touch-sensing program", line=it.line, file=it.file)
    res = ex.world.touch(t0[:3, 3], d, length)
    travel = res.found_mm if res.found_mm is not None else length
    target = t0.copy()
    target[:3, 3] += travel * d
    it.touching = True
    try:
        yield from it.linear_to(target, a["speed_mm_s"], "RTOUCH")
    finally:
        it.touching = False
    it.after_touch = True
    if res.found_mm is None:
        raise ProgramRuntimeError("touch", f"RTOUCH found no plate within {length:g} mm along "
                                  f"({d[0]:g}, {d[1]:g}, {d[2]:g})", line=it.line, file=it.file)
    reg = a["register"]
    old = np.array(ex.registers.get(reg, (0.0, 0.0, 0.0)), float)
    contact = t0[:3, 3] + res.found_mm * d
    if it.a52_ref is not None:  # δ = (c − p1)·d replaces the register's component along d
        delta = float((contact - it.a52_ref) @ d)
        reference = "a52"
    else:  # no A52 point reached yet: measure against the CAD contact
        delta = res.deviation_mm if res.deviation_mm is not None else float(old @ d)
        reference = "cad"
    ex.registers[reg] = tuple(float(v) for v in old + (delta - float(old @ d)) * d)
    ex.touches.append(TouchRecord(line=it.line, register=reg, direction=tuple(float(v) for v in d),
                                  found_mm=round(res.found_mm, 4),
                                  nominal_mm=None if res.nominal_mm is None else round(res.nominal_mm, 4),
                                  deviation_mm=round(delta, 4), reference=reference,
                                  cad_deviation_mm=None if res.deviation_mm is None else round(res.deviation_mm, 4),
                                  injected_mm=None if res.injected_mm is None else round(res.injected_mm, 4)))


class RobotController:
    """The controller of one robot: its model, mount and the interpreter.

    Parameters
    ----------
    name : str
        The robot's name in the cell.
    robot : RobotModel
        Its registered model (the DSME model has four gantry axes before the arm).
    mount : RobotMount, optional
        Zone along the gantry and home override.
    gantry : Gantry, optional
        Axis ranges of the gantry (mm, deg).
    collision : {"stop", "report", "off"}
        Collisions (robot vs the real block, robot vs itself) along the run: stop the
        program with a ``collision`` error, or list them in the run's report (the first
        per program line) and go on, or do not check.
    """

    def __init__(self, name: str, robot: "RobotModel", mount: "RobotMount | None" = None,
                 gantry: "Gantry | None" = None, collision: str = "stop") -> None:
        if collision not in ("stop", "report", "off"):
            raise ValueError(f"collision mode must be stop, report or off, not {collision!r}")
        from olp_core.motion.trajectory import SAMPLE_S

        self.name = name
        self.robot = robot
        self.mount = mount
        self.gantry = gantry
        self.collision = collision
        self.model_name = robot.name
        self.joint_names = tuple(robot.joint_names)
        self.dt_s = SAMPLE_S
        self._kinematics: ControllerKinematics | None = None

    @classmethod
    def for_mount(cls, mount: "RobotMount", gantry: "Gantry | None" = None, **kw: Any) -> "RobotController":
        return cls(mount.name, robot_model_by_name(mount.model), mount, gantry, **kw)

    # -- programs --------------------------------------------------------------------
    def program_from_parts(self, name: str, parts: dict[str, bytes]) -> "StandardProgram":
        return program_from_texts(name, parts)

    @staticmethod
    def program_lines(program: "StandardProgram") -> int:
        return len(program.pgm.instructions)

    # -- running ---------------------------------------------------------------------
    def kinematics(self) -> ControllerKinematics:
        """This controller's own kinematics (Pinocchio data is not shared between robots)."""
        if self._kinematics is None:
            self._kinematics = ControllerKinematics(self.robot, self.mount, self.gantry)
        return self._kinematics

    def execute(self, program: "StandardProgram", *, world: "BlockWorld | None" = None,
                stop: Any = None) -> "Execution":
        """An :class:`Execution` of ``program``; iterate it to run."""
        return Execution(self, program, world, stop)


@dataclass
class TouchRecord:
    """One executed RTOUCH.

    ``found_mm``: search distance to the contact on the real block; ``nominal_mm``: to
    the contact on the CAD block; ``deviation_mm``: the deviation the controller found,
    δ = (c − p1)·d against the reference point p1 of the last A52 point (``reference``
    ``"a52"``) or found − nominal (``"cad"``) before any A52 point; ``cad_deviation_mm``:
    found − nominal; ``injected_mm``: the emulator's injected offset seen along d. mm.
    """

    line: int
    register: str
    direction: tuple[float, float, float]
    found_mm: float | None
    nominal_mm: float | None
    deviation_mm: float | None
    reference: str
    cad_deviation_mm: float | None
    injected_mm: float | None


class Execution:
    """One run of a program: iterate it to get its 16 ms samples.

    ``lines_executed`` counts instructions completed; :meth:`report` summarises
    touches, registers and arc time.
    """

    def __init__(self, controller: RobotController, program: "StandardProgram", world: "BlockWorld | None",
                 stop: Any) -> None:
        self.controller = controller
        self.program = program
        self.world = world
        self.stop = stop
        self.lines_executed = 0
        self.touches: list[TouchRecord] = []
        self.registers: dict[str, tuple[float, float, float]] = {}
        self.arc_s = 0.0
        self.collisions: list[dict[str, Any]] = []
        self.arcs: list[dict[str, Any]] = []
        self._iter: Iterator[Sample] | None = None

    def __iter__(self) -> Iterator[Sample]:
        if self._iter is None:
            self._iter = run_program(self)
        return self._iter

    def report(self) -> dict[str, Any]:
        return {
            "lines_executed": self.lines_executed,
            "arc_time_s": round(self.arc_s, 6),
            "registers": {k: [round(c, 4) for c in v] for k, v in sorted(self.registers.items())},
            "touches": [dict(t.__dict__) for t in self.touches],
            "collisions": list(self.collisions),
            "arcs": list(self.arcs),
        }
