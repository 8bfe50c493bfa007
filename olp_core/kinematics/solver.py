"""IK of TCP poses given in the cell's world frame {W} for one robot of a cell.

- A **floor robot** stands at its mount's ``base`` = (x, y, z mm, rz deg) in {W}: the pose
  of the model's base frame (for the FANUC models: FANUC's world frame, at J2 height).
- A **gantry robot** (a model with three prismatic and one revolute axis before the arm)
  has its URDF root at the mount's ``base`` too (normally (0, 0, 0, 0): the root is
  {W}); the gantry axes come from :class:`GantryRule` (seam heading + station per point,
  computed in the root frame, where the cell's spans apply), the arm from the analytic
  IK relative to the moving arm base.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from olp_core.errors import UnreachableError
from olp_core.kinematics.chain import Kinematics, kinematics_for
from olp_core.kinematics.gantry import GantryRule
from olp_core.kinematics.ik import SINGULAR_BELOW, IkSolutions, IkSolver, nearness_key
from olp_core.geometry.rotations import inverse_pose, pose_from_xyz_rz

if TYPE_CHECKING:
    from olp_core.domain import Cell, RobotMount
    from olp_core.robots import RobotModel


def _memo_arm_base_pose(fk, size: int = 4096):
    """``IkSolver.arm_base_pose`` remembered by the upstream (gantry) values: a gantry that
    holds its station, or tracks at one heading, asks for the same few poses thousands of
    times along a path (one Pinocchio FK each otherwise). Same results, bit for bit."""
    cache: dict[bytes, np.ndarray] = {}

    def arm_base_pose(q_ctrl) -> np.ndarray:
        q = np.asarray(q_ctrl, float)
        key = q.tobytes()
        hit = cache.get(key)
        if hit is None:
            if len(cache) >= size:
                cache.clear()
            hit = cache[key] = fk(q)
        return hit.copy()

    return arm_base_pose


class RobotSolver:
    """Kinematics of one robot of a cell, with poses in {W} (4×4, mm).

    Parameters
    ----------
    robot : RobotModel
    mount : RobotMount, optional
        Where the robot is (``base`` for floor robots, ``zone`` for gantry robots).
    cell : Cell, optional
        For the gantry spans.
    singular_below : float
        Singularity threshold (see :data:`olp_core.kinematics.ik.SINGULAR_BELOW`).
    gantry_params : dict
        Overrides of :class:`GantryRule` parameters (``standoff_mm``, ``height_mm``).
    kinematics : Kinematics, optional
        The Pinocchio model and data to solve with. Default: the model's shared one
        (:func:`~olp_core.kinematics.chain.kinematics_for`, one per model and process).
        Pass one of its own (``Kinematics(robot)``) for a solver used from its own thread
        alongside others of the same model (a controller emulator's robots): Pinocchio's
        data is not thread-safe.

    Attributes
    ----------
    kin : Kinematics
    ik : IkSolver
    gantry : GantryRule or None
        The station rule of a gantry robot (None for a floor robot). It may be replaced by
        another rule with the same axis ranges (e.g. one of
        :meth:`olp_core.simulate.ProgramSimulator.station_rules`) to plan with it.
    """

    def __init__(self, robot: "RobotModel", mount: "RobotMount | None" = None, cell: "Cell | None" = None,
                 singular_below: float = SINGULAR_BELOW, gantry_params: dict | None = None, *,
                 kinematics: Kinematics | None = None) -> None:
        self.kin: Kinematics = kinematics_for(robot) if kinematics is None else kinematics
        self.ik = IkSolver(self.kin, singular_below)
        if self.kin.arm_offset:
            self.ik.arm_base_pose = _memo_arm_base_pose(self.ik.arm_base_pose)  # type: ignore[method-assign]
        self.mount = mount
        self.gantry: GantryRule | None = None
        if self.kin.arm_offset == 4 and self.kin.prismatic[:3].all():
            self.gantry = GantryRule.for_robot(self.kin, mount, cell, **(gantry_params or {}))
        base = mount.base if mount is not None else (0.0, 0.0, 0.0, 0.0)
        self.world_base = pose_from_xyz_rz(*base)
        self.base_world = inverse_pose(self.world_base)
        self.lower, self.upper = self.kin.lower.copy(), self.kin.upper.copy()
        if self.gantry is not None:
            self.lower[:4], self.upper[:4] = self.gantry.lower, self.gantry.upper

    @property
    def n(self) -> int:
        return self.kin.n

    def home(self) -> np.ndarray:
        """The start configuration (controller values): the mount's ``home_deg`` when
        given, else the model's home with gantry axes clamped into their ranges."""
        q = np.asarray(self.mount.home_deg if self.mount is not None and self.mount.home_deg else self.kin.home,
                       float).copy()
        if len(q) != self.n:
            from olp_core.errors import UserInputError

            raise UserInputError(f"robot {self.mount.name if self.mount else '?'}: home_deg has {len(q)} values, "
                                 f"model {self.kin.robot.name!r} has {self.n} joints")
        if self.gantry is not None:
            q[:4] = np.clip(q[:4], self.gantry.lower, self.gantry.upper)
        return q

    def within_limits(self, q) -> np.ndarray:
        """Limits of the model narrowed to the cell's gantry ranges; (..., n) → (...,)."""
        q = np.asarray(q, float)
        return np.all((q >= self.lower - 1e-7) & (q <= self.upper + 1e-7), axis=-1)

    def tcp_world(self, q) -> np.ndarray:
        """TCP pose (4×4, mm) in {W} at controller values ``q``."""
        return self.world_base @ self.kin.tcp_pose(q)

    def tcp_world_many(self, qs) -> np.ndarray:
        """TCP poses (K, 4, 4, mm) in {W} at controller values ``qs`` (K, n): row by row
        the floats of :meth:`tcp_world`, computed for all rows at once."""
        return self.world_base @ self.kin.tcp_poses(qs)

    def gantry_values(self, t_world_tcp, previous_heading_deg: float = 0.0, *, station=None,
                      heading_deg: float | None = None) -> np.ndarray | None:
        """Gantry axis values (K, 4) for TCP poses (K, 4, 4) in {W}; None for floor robots.

        - ``station`` (4,) given (x, y, z mm, r deg): the gantry **holds** it for every
          pose (a weld from one station, the arm alone moves);
        - else ``heading_deg`` given: the gantry **tracks** the TCP by the station rule at
          that fixed heading (no heading jumps along a seam);
        - else the station rule per pose, headings continued from ``previous_heading_deg``.
        """
        if self.gantry is None:
            return None
        t_root = self.base_world @ np.asarray(t_world_tcp, float).reshape(-1, 4, 4)
        if station is not None:
            return np.broadcast_to(np.asarray(station, float)[:4], (len(t_root), 4)).copy()
        if heading_deg is not None:
            return self.gantry.station(t_root[:, :3, 3], float(heading_deg))
        h = self.gantry.headings_for_poses(t_root, previous_heading_deg)
        return self.gantry.station(t_root[:, :3, 3], h)

    def solve(self, t_world_tcp, q_near=None, heading_deg: float | None = None) -> IkSolutions:
        """Every solution (nearest ``q_near`` first) of TCP pose ``t_world_tcp`` (4×4 mm, {W}).
        ``heading_deg``: previous gantry heading (default: ``q_near``'s, or 0).
        Raises :class:`UnreachableError` (reason out_of_reach, joint_limit, singular)."""
        t = np.asarray(t_world_tcp, float)
        ups = None
        if self.gantry is not None:
            if heading_deg is None:
                heading_deg = float(q_near[3]) if q_near is not None else 0.0
            ups = self.gantry_values(t, heading_deg)[0]
            if q_near is not None:
                q_near = np.concatenate([ups, np.asarray(q_near, float)[4:]])
        return self.ik.solve(self.base_world @ t, q_near, ups)

    def solve_chain(self, t_world_tcp, q_start, *, station=None, heading_deg: float | None = None
                    ) -> tuple[np.ndarray, list[UnreachableError | None]]:
        """Solve poses (K, 4, 4) in {W} one after the other, each nearest the previous
        solution (the first nearest ``q_start``; gantry headings continue from its).
        ``station``/``heading_deg``: the gantry mode of :meth:`gantry_values`.

        Returns ``q`` (K, n) controller values (NaN rows where unreachable) and a list of
        K entries: None or the :class:`UnreachableError` of that pose. Vectorised over
        the poses; the singularity check runs on the chosen branch (and the next ones
        when it is singular).
        """
        kin = self.kin
        t = np.asarray(t_world_tcp, float).reshape(-1, 4, 4)
        k = len(t)
        ups = (self.gantry_values(t, float(np.asarray(q_start)[3]), station=station, heading_deg=heading_deg)
               if self.gantry is not None else None)
        q_out = np.full((k, kin.n), np.nan)
        errs: list[UnreachableError | None] = [None] * k
        if self.ik.analytic is None:
            prev = np.asarray(q_start, float)
            for i in range(k):
                try:
                    sol = self.solve(t[i], prev)
                    q_out[i] = prev = sol.best
                except UnreachableError as e:
                    errs[i] = e
            return q_out, errs
        cand, status = self.ik.candidates_batch(self.base_world @ t, ups)
        inside = (status == 0) & self.within_limits(cand)
        prev = np.asarray(q_start, float)
        for i in range(k):
            ci = cand[i][inside[i]]
            if len(ci) == 0:
                if (status[i] >= 0).any():
                    beyond = cand[i][status[i] >= 0]
                    best = beyond[np.argmin(nearness_key(beyond, prev, kin.vmax))]
                    viol = kin.limit_violations(best)
                    if not viol:
                        viol = [f"{kin.robot.joint_names[j]}={best[j]:.3f} outside the cell's range "
                                f"[{self.lower[j]:g}, {self.upper[j]:g}]" for j in range(kin.n)
                                if not self.lower[j] - 1e-7 <= best[j] <= self.upper[j] + 1e-7]
                    errs[i] = UnreachableError("every solution is beyond a joint limit: " + "; ".join(viol),
                                               "joint_limit")
                else:
                    errs[i] = UnreachableError("no inverse-kinematics solution: the pose is out of reach",
                                               "out_of_reach")
                continue
            ref = prev if ups is None else np.concatenate([ups[i], prev[4:]])
            order = np.argsort(nearness_key(ci, ref, kin.vmax), kind="stable")
            chosen = None
            best_sig = 0.0
            for j in order:
                sig = kin.singularity_measure(ci[j])
                if sig >= self.ik.singular_below:
                    chosen = ci[j]
                    break
                best_sig = max(best_sig, sig)
            if chosen is None:
                errs[i] = UnreachableError(f"every solution is within the singularity threshold "
                                           f"(measure {best_sig:.4f} < {self.ik.singular_below})", "singular")
                continue
            q_out[i] = prev = chosen
        return q_out, errs

    def track_path(self, t_world_tcp, q_start, singular_stride: int = 8, *, station=None,
                   heading_deg: float | None = None) -> tuple[np.ndarray, int | None, UnreachableError | None]:
        """Follow a dense path of TCP poses (K, 4, 4) in {W} on one IK branch.
        ``station``/``heading_deg``: the gantry mode of :meth:`gantry_values` (default:
        the station rule per pose).

        The first pose takes the branch nearest ``q_start``; each next pose the branch
        nearest the previous one (all neighbour pairs compared at once), revolute arm
        joints are unwrapped along the path so turns continue smoothly, then limits are
        checked and the singularity measure every ``singular_stride`` poses (and at the
        last one).

        Returns ``q`` (K, n) controller values, and the index and error of the first
        pose that fails (``None, None`` when the whole path is fine).
        """
        kin = self.kin
        t = np.asarray(t_world_tcp, float).reshape(-1, 4, 4)
        k = len(t)
        if self.ik.analytic is None:
            q, errs = self.solve_chain(t, q_start)
            bad = [i for i, e in enumerate(errs) if e is not None]
            return q, (bad[0] if bad else None), (errs[bad[0]] if bad else None)
        q0 = np.asarray(q_start, float)
        ups = (self.gantry_values(t, float(q0[3]), station=station, heading_deg=heading_deg)
               if self.gantry is not None else None)
        cand, status = self.ik.candidates_batch(self.base_world @ t, ups, q_ref=q0)
        valid = status >= 0
        off = kin.arm_offset
        key0 = np.where(valid[0] & (status[0] == 0), nearness_key(cand[0], q0, kin.vmax), np.inf)
        if not np.isfinite(key0).any():
            key0 = np.where(valid[0], nearness_key(cand[0], q0, kin.vmax), np.inf)
        q = np.full((k, kin.n), np.nan)
        if not np.isfinite(key0).any():
            return q, 0, UnreachableError("no inverse-kinematics solution: the pose is out of reach", "out_of_reach")
        idx = np.empty(k, dtype=int)
        idx[0] = int(np.argmin(key0))
        if k > 1:
            a, b = cand[:-1, :, None, off:], cand[1:, None, :, off:]
            # turns were chosen nearest q_start, so plain differences compare branches
            d = np.abs(b - a).max(axis=-1)  # (K-1, 8, 8) deg
            d = np.where(valid[1:, None, :], d, np.inf)
            nxt = np.argmin(d, axis=2).tolist()
            dmin = np.min(d, axis=2)
            cur = idx[0]
            for i in range(1, k):
                if not np.isfinite(dmin[i - 1, cur]):
                    q[:i] = cand[np.arange(i), idx[:i]]
                    return q, i, UnreachableError("no inverse-kinematics solution: the pose is out of reach",
                                                  "out_of_reach")
                cur = nxt[i - 1][cur]
                idx[i] = cur
        q = cand[np.arange(k), idx]
        arm = q[:, off:]
        q[:, off:] = arm[0] + np.cumsum(np.concatenate([np.zeros((1, arm.shape[1])),
                                                          (np.diff(arm, axis=0) + 180.0) % 360.0 - 180.0]), axis=0)
        inside = self.within_limits(q)
        if not inside.all():
            i = int(np.argmin(inside))
            viol = kin.limit_violations(q[i]) or [f"{kin.robot.joint_names[j]}={q[i, j]:.3f} outside the cell's "
                                                  f"range [{self.lower[j]:g}, {self.upper[j]:g}]"
                                                  for j in range(kin.n)
                                                  if not self.lower[j] - 1e-7 <= q[i, j] <= self.upper[j] + 1e-7]
            return q, i, UnreachableError("beyond a joint limit: " + "; ".join(viol), "joint_limit")
        for i in [*range(0, k, max(1, singular_stride)), k - 1]:
            sig = kin.singularity_measure(q[i])
            if sig < self.ik.singular_below:
                return q, i, UnreachableError(f"singular (measure {sig:.4f} < {self.ik.singular_below})", "singular")
        return q, None, None

