"""The running state of one program execution: the 5 ms interpolation clock, the 16 ms
sampler, the teaching points and the moves (planned by :mod:`olp_core.motion.planner`, the
checker's motion code).

Only the interpolation ticks the sampler reads (and each move's last tick) are evaluated;
sample j at t = 16·j ms holds the setpoint of tick ``floor(16·j / 5)`` (zero-order hold).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Iterator

from olp_dsme_controller.collision_probe import RunCollisionProbe
from olp_dsme_controller.runtime import (
    TICK_S,
    TOOL_ACCEL_MM_S2,
    ProgramRuntimeError,
    Sample,
    Stopped,
    error_from_unreachable,
)
from olp_dsme_controller.seam_plans import SeamPlans

if TYPE_CHECKING:
    from olp_dsme_controller.controller import Execution


def pose_matrix(position, rotation) -> Any:
    """The 4×4 pose (mm) of ``position`` (3,) and ``rotation`` (3, 3)."""
    import numpy as np

    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = position
    return t


class RunState:
    """The running state of one execution (the interpreter loop,
    :func:`olp_dsme_controller.instructions.run_program`, drives it).

    ``q``: the current controller values; ``line``: the program line executing; ``tick``:
    interpolation ticks so far; ``next_sample``: index of the next 16 ms sample.
    """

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
        self.collision = RunCollisionProbe.create(self.c, ex.world)
        self.a52_ref: Any = None
        from olp_core.motion.planner import MotionPlanner

        self.planner = MotionPlanner(self.k.solver, accel_mm_s2=TOOL_ACCEL_MM_S2)
        self.seam_gantry: dict[str, Any] | None = None
        self.seams = SeamPlans(self)
        self.index = 0  # the instruction executing (0-based)
        self.touching = False  # inside an RTOUCH search move or its RIMOV back-off (sensing clearances)
        self.after_touch = False  # since the last RTOUCH, only RIMOV/RTOUCH/PSET/GETP ran

    # -- samples ---------------------------------------------------------------------
    def sample(self, q) -> Sample:
        from olp_core.geometry.rotations import rpy_deg_from_matrix

        t = self.k.tcp(q)
        urdf = self.k.kin.to_urdf(q)
        r = rpy_deg_from_matrix(t[:3, :3])
        return Sample(tuple(urdf.tolist()), (float(t[0, 3]), float(t[1, 3]), float(t[2, 3]), *map(float, r)),
                      self.arc, self.line)

    def samples_of(self, qs) -> list[Sample]:
        """:meth:`sample` of each row of ``qs`` (m, n controller values), the TCP poses of
        all rows in one call (:meth:`~olp_core.simulate.RobotSolver.tcp_world_many`: the
        same floats as row by row)."""
        from olp_core.geometry.rotations import rpy_deg_from_matrix

        if not len(qs):
            return []
        tcp = self.k.solver.tcp_world_many(qs)
        urdf = self.k.kin.to_urdf(qs).tolist()
        arc, line = self.arc, self.line
        out = []
        for m, t in enumerate(tcp):
            r = rpy_deg_from_matrix(t[:3, :3])
            out.append(Sample(tuple(urdf[m]), (float(t[0, 3]), float(t[1, 3]), float(t[2, 3]), *map(float, r)),
                              arc, line))
        return out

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
        q_due = self._held_setpoints(qs, idx, first_tick, last_tick)
        probe = self.collision
        free = probe.proven_free(self, q_due) if probe is not None else None
        samples = self.samples_of(q_due)
        for m in range(len(q_due)):
            q = q_due[m]
            self.check_stop()
            s = samples[m]
            if free is not None and free[m] is False and not probe.settled(self):
                probe.check(self, q)
            self.next_sample += 1
            yield s
        self.tick = last_tick
        self.last_q = qs[-1].copy()
        if self.arc:
            self.ex.arc_s += n * TICK_S
        self.q = qs[-1].copy()

    def _held_setpoints(self, qs, idx: Any, first_tick: int, last_tick: int) -> Any:
        """The setpoints (m, n) the 16 ms sampler reads from sample ``next_sample`` on while
        ticks up to ``last_tick`` exist: sample j holds tick ``floor(16·j / 5)`` (before
        ``first_tick``: the last setpoint of the previous move)."""
        np = self.np
        j0 = self.next_sample
        j1 = int((last_tick + 1) * TICK_S / self.c.dt_s) + 2
        due = np.floor(np.arange(j0, max(j0, j1) + 1) * self.c.dt_s / TICK_S + 1e-9).astype(np.int64)
        due = due[:int(np.searchsorted(due, last_tick, side="right"))]  # zero-order hold, due rising
        out = np.empty((len(due), self.k.n))
        before = due < first_tick
        out[before] = self.last_q
        rows = due[~before] - first_tick
        out[~before] = qs[rows] if idx is None else qs[np.searchsorted(idx, rows)]
        return out

    def final_samples(self) -> Iterator[Sample]:
        """Hold the last setpoint until the next sample time so the trace ends at rest."""
        end_time = self.tick * TICK_S
        while (self.next_sample - 1) * self.c.dt_s < end_time - 1e-9:
            yield self.sample(self.last_q)
            self.next_sample += 1

    def check_stop(self) -> None:
        """Raise :class:`Stopped` when the execution's stop event is set."""
        stop = self.ex.stop
        if stop is not None and stop.is_set():
            raise Stopped()

    # -- points ----------------------------------------------------------------------
    def point_pose(self, name: str) -> Any:
        """The pose (4×4, mm, {W}) of teaching point ``name``, A52 rules shifted by ``P00``."""
        from olp_core.geometry.rotations import matrix_from_rpy_deg

        if name not in self.rule or name not in self.rpy:
            raise ProgramRuntimeError("undefined_point", f"undefined teaching point {name}", line=self.line,
                                      file=self.file)
        shift = self.ex.registers.get("P00", (0.0, 0.0, 0.0))
        rule = self.rule[name]
        pos = rule.position_mm(shift)
        return pose_matrix(pos, matrix_from_rpy_deg(*self.rpy[name].rpy_deg))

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
        return error_from_unreachable(exc, what, self.line, self.file)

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

