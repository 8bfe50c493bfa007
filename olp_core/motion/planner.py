"""The motion library the checker and the controller emulator share.

:class:`MotionPlanner` plans one move at a time for a robot (joint, linear, circular);
each move yields its 5 ms setpoints (:meth:`Move.iter_setpoints`). A
:class:`TrajectoryRecorder` chains moves on the controller's 5 ms clock and keeps what
a 16 ms sampler sees (seed 1 §3: "the control input sampling time is 16 ms, whereas the
interpolation time of a robot motion is 5 ms, the robot motion is updated every 16 ms
in simulations"): sample j at t = 16·j ms holds the latest setpoint at or before it,
setpoint ``floor(16·j / 5)``.

Typical emulator loop::

    planner = MotionPlanner(RobotSolver(model, mount, cell))
    move = planner.linear(q, target_pose_W, speed_mm_s=8.0)
    for t, q_ctrl in move.iter_setpoints():   # every 5 ms
        ...
    q = move.q_end
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from olp_core.motion.moves import CartesianMove, JointMove, Move
from olp_core.motion.trajectory import INTERPOLATION_S, SAMPLE_S, TrajectorySegment

if TYPE_CHECKING:
    from olp_core.kinematics.solver import RobotSolver
    from olp_core.motion.io import SampledTrajectory


class MotionPlanner:
    """Plans moves of one robot inside its joint speed and acceleration limits.

    Parameters
    ----------
    solver : RobotSolver
    vmax, amax : (n,) optional overrides of the model's joint speeds (deg/s, mm/s) and
        accelerations (deg/s², mm/s²), e.g. the cell's gantry travel speed.
    accel_mm_s2 : TCP acceleration of Cartesian moves, mm/s² (default 2000).
    rot_speed_deg_s, rot_accel_deg_s2 : TCP rotation limits (default 180 deg/s, 720 deg/s²).
    path_step_mm, path_step_deg : IK grid along Cartesian paths (default 1 mm, 0.5°).
    exact : Cartesian setpoints by exact IK (True, default) or from the grid (False).
    """

    def __init__(self, solver: "RobotSolver", *, vmax=None, amax=None, accel_mm_s2: float = 2000.0,
                 rot_speed_deg_s: float = 180.0, rot_accel_deg_s2: float = 720.0, path_step_mm: float = 1.0,
                 path_step_deg: float = 0.5, exact: bool = True) -> None:
        self.solver = solver
        kin = solver.kin
        self.vmax = np.asarray(kin.vmax if vmax is None else vmax, float)
        self.amax = np.asarray(kin.amax if amax is None else amax, float)
        self.cart = dict(accel_mm_s2=accel_mm_s2, rot_speed_deg_s=rot_speed_deg_s, rot_accel_deg_s2=rot_accel_deg_s2,
                         path_step_mm=path_step_mm, path_step_deg=path_step_deg, exact=exact)

    def joint(self, q0, q1, speed_pct: float = 100.0) -> JointMove:
        """Synchronised joint move between controller configurations."""
        return JointMove(q0, q1, self.vmax, self.amax, speed_pct)

    def _gantry(self, q0, hold_gantry: bool, heading_deg: float | None) -> dict:
        if self.solver.gantry is None:
            return {}
        if hold_gantry:
            return {"station": np.asarray(q0, float)[:4]}
        return {"heading_deg": heading_deg}

    def linear(self, q0, target, speed_mm_s: float, *, hold_gantry: bool = False,
               heading_deg: float | None = None) -> CartesianMove:
        """Linear TCP move from the TCP at ``q0`` to ``target`` (4×4, mm, {W}).

        Gantry robots: ``hold_gantry`` keeps the gantry axes at ``q0``'s (the arm alone
        moves); ``heading_deg`` makes the gantry track the TCP at that fixed heading;
        neither: the station rule per pose."""
        return CartesianMove(self.solver, q0, target, speed_mm_s, vmax=self.vmax, amax=self.amax,
                             **self.cart, **self._gantry(q0, hold_gantry, heading_deg))

    def circular(self, q0, via, target, speed_mm_s: float, *, hold_gantry: bool = False,
                 heading_deg: float | None = None) -> CartesianMove:
        """Circular TCP move from the TCP at ``q0`` through ``via`` to ``target`` ({W});
        gantry options as :meth:`linear`."""
        return CartesianMove(self.solver, q0, target, speed_mm_s, via=via, vmax=self.vmax, amax=self.amax,
                             **self.cart, **self._gantry(q0, hold_gantry, heading_deg))


class Dwell(Move):
    """Standing still at ``q`` for ``seconds`` (arc start, crater fill, a wait)."""

    kind = "dwell"

    def __init__(self, q, seconds: float) -> None:
        self.q_start = self.q_end = np.asarray(q, float)
        self.duration_s = float(seconds)

    def positions_at(self, t) -> np.ndarray:
        return np.repeat(self.q_end[None], len(np.atleast_1d(t)), axis=0)


class TrajectoryRecorder:
    """Chains moves on the 5 ms clock and keeps the 16 ms samples (controller values).

    ``time_s`` is the program time so far (a multiple of 5 ms).
    """

    def __init__(self, q0, dt: float = INTERPOLATION_S, sample_dt: float = SAMPLE_S) -> None:
        self.dt, self.sample_dt = dt, sample_dt
        self.steps = 0
        self._next = 1
        self._q: list[np.ndarray] = [np.asarray(q0, float)[None]]
        self._arc: list[np.ndarray] = [np.array([False])]
        self._line: list[np.ndarray] = [np.array([0])]
        self.segments: list[TrajectorySegment] = []
        self.q = np.asarray(q0, float)

    @property
    def time_s(self) -> float:
        return self.steps * self.dt

    def _setpoint_of_sample(self, j: int) -> int:
        return int(math.floor(j * self.sample_dt / self.dt + 1e-9))

    def add(self, move: Move, *, arc_on: bool = False, line: int = 0, seam: str | None = None) -> None:
        """Append ``move`` (it starts where the previous one ended)."""
        k = move.n_steps(self.dt)
        n0, n1 = self.steps, self.steps + k
        t0 = self.time_s
        js = []
        j = self._next
        while j * self.sample_dt <= n1 * self.dt + 1e-9:  # samples up to the end of this move
            js.append(j)
            j += 1
        if js:
            local = np.array([self._setpoint_of_sample(x) - n0 for x in js], float) * self.dt
            qs = move.positions_at(np.minimum(local, move.duration_s))
            self._q.append(qs)
            self._arc.append(np.full(len(js), arc_on))
            self._line.append(np.full(len(js), line))
        self._next = j
        self.steps = n1
        self.q = move.q_end
        self.segments.append(TrajectorySegment(line=line, kind=move.kind, seam=seam, t0_s=round(t0, 6),
                                               t1_s=round(self.time_s, 6)))

    def mark(self) -> tuple:
        """The recording so far, for :meth:`rollback` and :meth:`sampled_since`."""
        return (self.steps, self._next, len(self._q), len(self.segments), self.q.copy())

    def rollback(self, mark: tuple) -> None:
        """Forget every move added since :meth:`mark` returned ``mark``."""
        self.steps, self._next, n, m, q = mark
        del self._q[n:], self._arc[n:], self._line[n:], self.segments[m:]
        self.q = q.copy()

    def samples_before(self, mark: tuple) -> int:
        """How many samples were recorded when :meth:`mark` returned ``mark``."""
        return int(sum(len(x) for x in self._q[: mark[2]]))

    def sampled_since(self, mark: tuple, robot: str, model: str, kin) -> "SampledTrajectory":
        """The samples recorded since ``mark`` (with their segments) as :meth:`sampled` gives them."""
        from olp_core.motion.io import SampledTrajectory

        n, m = mark[2], mark[3]
        pos = np.concatenate(self._q[n:], axis=0) if len(self._q) > n else np.zeros((0, len(self.q)))
        arc = np.concatenate(self._arc[n:]) if len(self._arc) > n else np.zeros(0, bool)
        line = np.concatenate(self._line[n:]).astype(np.int64) if len(self._line) > n else np.zeros(0, np.int64)
        return SampledTrajectory(robot, model, list(kin.robot.joint_names), kin.to_urdf(pos), arc, line,
                                 self.sample_dt, list(self.segments[m:]))

    def positions(self) -> np.ndarray:
        """Sampled controller values (K, n)."""
        return np.concatenate(self._q, axis=0)

    def joint_travel(self) -> np.ndarray:
        """Summed |Δq| per joint between the sampled configurations (deg, mm)."""
        p = self.positions()
        return np.sum(np.abs(np.diff(p, axis=0)), axis=0) if len(p) > 1 else np.zeros(p.shape[1])

    def sampled(self, robot: str, model: str, kin) -> "SampledTrajectory":
        """The samples as a :class:`~olp_core.motion.io.SampledTrajectory` in the URDF
        convention (``kin`` converts)."""
        from olp_core.motion.io import SampledTrajectory

        return SampledTrajectory(robot, model, list(kin.robot.joint_names), kin.to_urdf(self.positions()),
                                 np.concatenate(self._arc), np.concatenate(self._line).astype(np.int64),
                                 self.sample_dt, list(self.segments))
