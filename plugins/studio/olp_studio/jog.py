"""Joint jog and coordinate jog of one robot, as a teach pendant does them.

- **Joint jog**: one axis by a step (deg, or mm for a gantry's linear axes), clamped into the
  cell's limits (:attr:`RobotSolver.lower`/``upper``: the model's, narrowed to the gantry spans).
- **Coordinate jog**: the TCP moved along or turned about the axes of a frame — ``world``
  ({W}), ``base`` (the arm's base frame: moves with a gantry), ``object`` (the block's {O},
  from the cell's placement) or ``tool`` (the TCP itself) — then solved by the core's IK
  (:class:`~olp_core.kinematics.ik.IkSolver`): every branch, the one nearest the current
  configuration inside the limits chosen. As on a pendant, a jog never flips the arm: it
  is refused when that branch is not the current one, or when it is within the singularity
  threshold (the robot stays and the result says why). A gantry's axes stay
  where they are (a coordinate jog moves the arm; the gantry is jogged axis by axis).

Translation runs along the frame's axes; a rotation turns the tool about the frame's axes
around the TCP point (the TCP stays put), as on a pendant. All values in controller
convention (deg, mm), poses 4×4 in mm.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from olp_core.kinematics.solver import RobotSolver

FRAMES = ("world", "base", "object", "tool")
"""The frames of a coordinate jog."""

NEAR_LIMIT = 5.0
"""A joint closer than this to a limit (deg, or mm) is reported as near it."""


@dataclass
class JogResult:
    """What a jog did.

    ``ok``: the robot moved to ``q``; else ``q`` is the configuration it kept and
    ``message`` says why (``out_of_reach``, ``joint_limit``, ``singular`` …).
    ``branches``: exact IK branches of the target (of at most 8), ``inside_limits`` of them
    within the limits; ``branch``/``current_branch``: the eaik branch index chosen and the
    one the robot was on (None for a joint jog or a numeric solve). ``singularity``: the
    measure at ``q`` (:meth:`Kinematics.singularity_measure`, 0 at a singularity) and
    ``singular`` whether it is under the solver's threshold. ``near_limits``: ``J5 3.1 deg
    from +120``-style lines for joints within :data:`NEAR_LIMIT` of a limit.
    """

    ok: bool
    q: np.ndarray
    message: str = ""
    branches: int | None = None
    inside_limits: int | None = None
    branch: int | None = None
    current_branch: int | None = None
    singularity: float = float("nan")
    singular: bool = False
    clamped: bool = False
    near_limits: list[str] = field(default_factory=list)


def jog_delta(frame_rotation: np.ndarray, t_tcp: np.ndarray, d_mm, drpy_deg, *, tool: bool = False) -> np.ndarray:
    """The TCP pose after a jog by ``d_mm`` (x, y, z mm) and ``drpy_deg`` (rx, ry, rz deg,
    R = Rz·Ry·Rx) along/about the axes of a frame of rotation ``frame_rotation`` (3×3, in
    the frame ``t_tcp`` is given in); ``tool``: the axes are the TCP's own (``t_tcp @ Δ``)."""
    from olp_core.geometry.rotations import matrix_from_rpy_deg

    t = np.asarray(t_tcp, float)
    d = np.asarray(d_mm, float).reshape(3)
    r_d = matrix_from_rpy_deg(*np.asarray(drpy_deg, float).reshape(3))
    out = t.copy()
    if tool:
        out[:3, :3] = t[:3, :3] @ r_d
        out[:3, 3] = t[:3, 3] + t[:3, :3] @ d
        return out
    f = np.asarray(frame_rotation, float)
    out[:3, :3] = f @ r_d @ f.T @ t[:3, :3]
    out[:3, 3] = t[:3, 3] + f @ d
    return out


class Jogger:
    """Jog one robot of a cell from configuration ``q`` (controller values).

    ``world_object``: the block's {O} in {W} (4×4 mm; the cell's placement)."""

    def __init__(self, solver: "RobotSolver", q, world_object: np.ndarray | None = None) -> None:
        self.solver = solver
        self.kin = solver.kin
        self.q = np.asarray(q, float).copy()
        if self.q.shape != (self.kin.n,):
            raise ValueError(f"{self.kin.robot.name}: expected {self.kin.n} joint values, got {self.q.shape}")
        self.world_object = np.eye(4) if world_object is None else np.asarray(world_object, float)

    # ------------------------------------------------------------------ readouts
    @property
    def names(self) -> list[str]:
        return list(self.kin.robot.joint_names)

    @property
    def units(self) -> list[str]:
        return ["mm" if p else "deg" for p in self.kin.prismatic]

    def tcp_world(self, q=None) -> np.ndarray:
        """TCP pose (4×4, mm) in {W} at ``q`` (default: the current configuration)."""
        return self.solver.tcp_world(self.q if q is None else q)

    def frame_world(self, frame: str, q=None) -> np.ndarray:
        """The pose (4×4, mm) in {W} of ``frame`` (:data:`FRAMES`) at ``q``."""
        q = self.q if q is None else np.asarray(q, float)
        if frame == "world":
            return np.eye(4)
        if frame == "object":
            return self.world_object.copy()
        if frame == "tool":
            return self.tcp_world(q)
        if frame == "base":
            return self.solver.world_base @ self.solver.ik.arm_base_pose(q)
        raise ValueError(f"frame must be one of {', '.join(FRAMES)}, not {frame!r}")

    def tcp_in(self, frame: str, q=None) -> np.ndarray:
        """The TCP pose (4×4, mm) expressed in ``frame``."""
        from olp_core.geometry.rotations import inverse_pose

        return inverse_pose(self.frame_world(frame, q)) @ self.tcp_world(q)

    def singularity(self, q=None) -> float:
        return self.kin.singularity_measure(self.q if q is None else q)

    def near_limits(self, q=None) -> list[str]:
        q = self.q if q is None else np.asarray(q, float)
        out = []
        for j, (v, lo, hi) in enumerate(zip(q, self.solver.lower, self.solver.upper)):
            unit = self.units[j]
            if v - lo < NEAR_LIMIT:
                out.append(f"{self.names[j]} {v - lo:.1f} {unit} from its lower limit {lo:g}")
            elif hi - v < NEAR_LIMIT:
                out.append(f"{self.names[j]} {hi - v:.1f} {unit} from its upper limit {hi:g}")
        return out

    def _result(self, ok: bool, q, message: str = "", **kw) -> JogResult:
        q = np.asarray(q, float)
        sig = self.singularity(q)
        return JogResult(ok, q.copy(), message, singularity=sig, singular=bool(sig < self.solver.ik.singular_below),
                         near_limits=self.near_limits(q), **kw)

    # ------------------------------------------------------------------ joint jog
    def set_joint(self, j: int, value: float) -> JogResult:
        """Axis ``j`` to ``value`` (deg/mm), clamped into its limits."""
        if not 0 <= j < self.kin.n:
            raise IndexError(f"{self.kin.robot.name} has joints 0..{self.kin.n - 1}, not {j}")
        lo, hi = float(self.solver.lower[j]), float(self.solver.upper[j])
        v = min(max(float(value), lo), hi)
        self.q[j] = v
        clamped = v != float(value)
        msg = (f"{self.names[j]} stopped at its limit {v:g} {self.units[j]}" if clamped else "")
        return self._result(True, self.q, msg, clamped=clamped)

    def joint_jog(self, j: int, step: float) -> JogResult:
        """Axis ``j`` by ``step`` (deg/mm), clamped into its limits."""
        return self.set_joint(j, float(self.q[j]) + float(step))

    # ------------------------------------------------------------------ coordinate jog
    def cartesian_jog(self, frame: str, d_mm=(0.0, 0.0, 0.0), drpy_deg=(0.0, 0.0, 0.0)) -> JogResult:
        """The TCP by ``d_mm`` along and ``drpy_deg`` about the axes of ``frame``, solved by IK."""
        if frame not in FRAMES:
            raise ValueError(f"frame must be one of {', '.join(FRAMES)}, not {frame!r}")
        t = self.tcp_world()
        target = jog_delta(self.frame_world(frame)[:3, :3], t, d_mm, drpy_deg, tool=frame == "tool")
        return self.move_to(target)

    def move_to(self, t_world_tcp) -> JogResult:
        """Move the TCP to pose ``t_world_tcp`` (4×4 mm, {W}) by the IK branch nearest the
        current configuration (gantry axes held); on failure the robot stays."""
        from olp_core.errors import RobotModelError, UnreachableError
        from olp_core.kinematics.ik import nearness_key

        s, kin = self.solver, self.kin
        off = kin.arm_offset
        ups = self.q[:off][None] if off else None
        t_base = s.base_world @ np.asarray(t_world_tcp, float)
        try:
            cand, status = s.ik.candidates_batch(t_base[None], ups, q_ref=self.q)
        except RobotModelError:
            try:
                sol = s.ik.solve(t_base, self.q, self.q[:off] if off else None)
            except UnreachableError as exc:
                return self._result(False, self.q, f"{exc.reason}: {exc}")
            self.q = sol.best.copy()
            return self._result(True, self.q, "solved numerically (damped least squares)")
        cand, status = cand[0], status[0]
        inside = (status == 0) & s.within_limits(cand)
        current = self.current_branch()
        common = dict(branches=int((status >= 0).sum()), inside_limits=int(inside.sum()), current_branch=current)
        if not (status >= 0).any():
            return self._result(False, self.q, "out_of_reach: no inverse-kinematics solution", **common)
        if not inside.any():
            beyond = cand[status >= 0]
            best = beyond[np.argmin(nearness_key(beyond, self.q, kin.vmax))]
            viol = kin.limit_violations(best) or [
                f"{self.names[j]}={best[j]:.3f} outside the cell's range [{s.lower[j]:g}, {s.upper[j]:g}]"
                for j in range(kin.n) if not s.lower[j] - 1e-7 <= best[j] <= s.upper[j] + 1e-7]
            return self._result(False, self.q, "joint_limit: every solution is beyond a limit: " + "; ".join(viol),
                                **common)
        idx = np.flatnonzero(inside)
        b = int(idx[np.argmin(nearness_key(cand[idx], self.q, kin.vmax))])
        if current is not None and b != current:
            return self._result(False, self.q, f"branch_change: the target is not reachable on the current IK "
                                               f"branch {current} within the limits (nearest is branch {b}); "
                                               "a jog does not flip the arm", branch=b, **common)
        sig = kin.singularity_measure(cand[b])
        if sig < s.ik.singular_below:
            return self._result(False, self.q, f"singular: the target is within the singularity threshold "
                                               f"(measure {sig:.4f} < {s.ik.singular_below})", branch=b, **common)
        self.q = cand[b].copy()
        return self._result(True, self.q, "", branch=b, **common)

    def current_branch(self) -> int | None:
        """The eaik branch (0..7) the current configuration is on: the branch whose solution
        of the current TCP pose equals ``q`` (within 1e-6 deg/mm); None without analytic IK."""
        s, off = self.solver, self.kin.arm_offset
        if s.ik.analytic is None:
            return None
        t_base = s.base_world @ self.tcp_world()
        cand, status = s.ik.candidates_batch(t_base[None], self.q[:off][None] if off else None, q_ref=self.q)
        d = np.where(status[0] >= 0, np.max(np.abs(cand[0] - self.q), axis=-1), np.inf)
        b = int(np.argmin(d))
        return b if d[b] < 1e-6 else None
