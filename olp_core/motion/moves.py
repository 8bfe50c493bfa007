"""Single moves: synchronised joint moves and linear / circular TCP moves.

Joint values are in the robot model's controller convention (deg, mm for gantry axes);
TCP poses are 4×4 matrices in {W} with translation in mm.

A Cartesian move interpolates the TCP path (position along a line or arc, orientation by
slerp; a circular move slerps start → via → end), with a trapezoidal profile of the
path parameter bounded by the TCP speed (mm/s), a TCP acceleration, and a rotation
speed/acceleration for the orientation. IK is solved on a grid along the path (every
``path_step_mm`` and ``path_step_deg``), each point on the branch nearest the previous.
The profile is then slowed down uniformly until every joint stays within its speed and
acceleration (``|q'(s)|·ṡ ≤ vmax`` and ``|q''(s)|·ṡ² + |q'(s)|·s̈ ≤ amax``, derivatives
from the grid). ``positions_at`` either solves IK exactly at the requested times
(``exact=True``: the controller's "IK every 5 ms") or interpolates the grid's joint
values (``exact=False``, for long simulations: a 1 mm grid stays within micrometres of
the path for straight seams).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Iterator

import numpy as np

from olp_core.errors import UnreachableError
from olp_core.motion.profiles import Trapezoid, sync_profile
from olp_core.motion.trajectory import INTERPOLATION_S

if TYPE_CHECKING:
    from olp_core.kinematics.solver import RobotSolver

BRANCH_JUMP_DEG = 10.0
"""A revolute joint jumping more than this (deg) between neighbouring path grid points
means the path crossed a singularity (the IK switched branch, or a gantry heading
flipped): the move is reported ``singular``."""
BRANCH_JUMP_MM = 50.0
"""The same for prismatic (gantry) axes, mm."""


def _hat(w) -> np.ndarray:
    w = np.asarray(w, float)
    k = np.zeros(w.shape[:-1] + (3, 3))
    k[..., 0, 1], k[..., 0, 2] = -w[..., 2], w[..., 1]
    k[..., 1, 0], k[..., 1, 2] = w[..., 2], -w[..., 0]
    k[..., 2, 0], k[..., 2, 1] = -w[..., 1], w[..., 0]
    return k


def rotations_from_rotvec(w) -> np.ndarray:
    """Rotation matrices (..., 3, 3) from rotation vectors (..., 3) in rad (Rodrigues)."""
    w = np.asarray(w, float)
    th = np.linalg.norm(w, axis=-1)[..., None, None]
    k = _hat(w)
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(th > 1e-12, np.sin(th) / th, 1.0)
        b = np.where(th > 1e-12, (1.0 - np.cos(th)) / (th * th), 0.5)
    return np.eye(3) + a * k + b * (k @ k)


def rotvec_from_rotation(r) -> np.ndarray:
    """Rotation vector (3,) in rad of a rotation matrix (Pinocchio's log3)."""
    import pinocchio as pin

    return np.asarray(pin.log3(np.asarray(r, float)), float)


def rotation_between(r0, r1, s: float) -> np.ndarray:
    """The rotation a fraction ``s`` (0–1) of the way from ``r0`` to ``r1`` (slerp), as a
    linear move turns the tool: ``r0 · exp(s · log(r0ᵀ r1))``."""
    r0 = np.asarray(r0, float)
    return r0 @ rotations_from_rotvec(s * rotvec_from_rotation(r0.T @ np.asarray(r1, float)))


class Move:
    """A planned move: ``duration_s``, start and end configurations (controller values),
    and :meth:`positions_at` for any times in [0, duration]."""

    duration_s: float
    q_start: np.ndarray
    q_end: np.ndarray
    kind: str = "move"

    def positions_at(self, t) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def n_steps(self, dt: float = INTERPOLATION_S) -> int:
        """Number of interpolation steps: the move ends on the first tick at or after its end."""
        return int(math.ceil(self.duration_s / dt - 1e-9)) if self.duration_s > 0 else 0

    def setpoints(self, dt: float = INTERPOLATION_S) -> np.ndarray:
        """Setpoints (n_steps, n) at t = dt, 2·dt, …; the last one is the end configuration."""
        k = self.n_steps(dt)
        return self.positions_at(np.minimum(np.arange(1, k + 1) * dt, self.duration_s))

    def iter_setpoints(self, dt: float = INTERPOLATION_S, chunk: int = 200) -> Iterator[tuple[float, np.ndarray]]:
        """Yield ``(t, q)`` every ``dt`` (computed ``chunk`` at a time), for a controller loop."""
        k = self.n_steps(dt)
        for i0 in range(0, k, chunk):
            ts = np.minimum(np.arange(i0 + 1, min(k, i0 + chunk) + 1) * dt, self.duration_s)
            for t, q in zip(ts, self.positions_at(ts)):
                yield float(t), q


class JointMove(Move):
    """Synchronised joint move q0 → q1 with a trapezoidal profile inside every joint's
    speed (scaled by ``speed_pct``) and acceleration."""

    kind = "joint"

    def __init__(self, q0, q1, vmax, amax, speed_pct: float = 100.0) -> None:
        if not 0.0 < speed_pct <= 100.0:
            raise ValueError(f"speed_pct must be in (0, 100], not {speed_pct}")
        self.q_start = np.asarray(q0, float)
        self.q_end = np.asarray(q1, float)
        self.profile = sync_profile(self.q_end - self.q_start, np.asarray(vmax, float) * speed_pct / 100.0, amax)
        self.duration_s = self.profile.duration

    def positions_at(self, t) -> np.ndarray:
        s = self.profile.s(np.atleast_1d(t))
        return self.q_start + np.outer(s, self.q_end - self.q_start)


class CartesianMove(Move):
    """Linear (``via=None``) or circular TCP move from the TCP pose at ``q0`` to ``target``.

    Parameters
    ----------
    solver : RobotSolver
    q0 : (n,) controller values at the start.
    target, via : (4, 4) TCP poses in {W}, mm.
    speed_mm_s : TCP speed along the path.
    accel_mm_s2, rot_speed_deg_s, rot_accel_deg_s2 : TCP limits of the profile.
    path_step_mm, path_step_deg : IK grid spacing.
    exact : solve IK at every requested time (True) or interpolate the grid (False).
    station, heading_deg : gantry robots only: hold the gantry at ``station`` (4,) =
        x, y, z mm, r deg during the move, or track the TCP at the fixed heading
        ``heading_deg``; neither: the station rule per pose
        (:meth:`~olp_core.kinematics.solver.RobotSolver.gantry_values`).

    Raises
    ------
    UnreachableError
        When a grid point is unreachable (its reason) or the path crosses a
        singularity (``singular``); the message gives the path fraction and position.
    """

    def __init__(self, solver: "RobotSolver", q0, target, speed_mm_s: float, *, via=None,
                 vmax=None, amax=None, accel_mm_s2: float = 2000.0, rot_speed_deg_s: float = 180.0,
                 rot_accel_deg_s2: float = 720.0, path_step_mm: float = 1.0,
                 path_step_deg: float = 0.5, exact: bool = True, station=None,
                 heading_deg: float | None = None) -> None:
        if not speed_mm_s > 0:
            raise ValueError(f"speed_mm_s must be positive, not {speed_mm_s}")
        self.solver = solver
        self.kind = "linear" if via is None else "circular"
        self.exact = exact
        self.gantry_mode = {"station": None if station is None else np.asarray(station, float)[:4].copy(),
                            "heading_deg": heading_deg}
        kin = solver.kin
        self.vmax = kin.vmax if vmax is None else np.asarray(vmax, float)
        self.amax = kin.amax if amax is None else np.asarray(amax, float)
        cap = kin.robot.tool_speed_max_mm_s
        v_tcp = min(speed_mm_s, cap) if cap else speed_mm_s
        self.q_start = np.asarray(q0, float)
        t0 = solver.tcp_world(self.q_start)
        t1 = np.asarray(target, float)
        self.p0, self.r0 = t0[:3, 3], t0[:3, :3]
        self.p1, self.r1 = t1[:3, 3], t1[:3, :3]
        self.arc = None
        if via is None:
            self.length_mm = float(np.linalg.norm(self.p1 - self.p0))
            self.s_via = 1.0
            self.w1 = rotvec_from_rotation(self.r0.T @ self.r1)
            self.rot_deg = math.degrees(float(np.linalg.norm(self.w1)))
        else:
            from olp_core.geometry.arcs import arc_through_points

            tv = np.asarray(via, float)
            self.arc = arc_through_points(self.p0, tv[:3, 3], self.p1)
            self.length_mm = self.arc.length_mm
            u, w = self.arc.start - self.arc.center, tv[:3, 3] - self.arc.center
            ang = math.atan2(float(np.dot(np.cross(u, w), self.arc.normal)), float(np.dot(u, w)))
            self.s_via = (ang % (2 * math.pi)) / self.arc.sweep_rad
            self.rv = tv[:3, :3]
            self.w0v = rotvec_from_rotation(self.r0.T @ self.rv)
            self.wv1 = rotvec_from_rotation(self.rv.T @ self.r1)
            self.rot_deg = math.degrees(float(np.linalg.norm(self.w0v) + np.linalg.norm(self.wv1)))
        # Cartesian profile bounds on s
        vb, ab = [], []
        if self.length_mm > 1e-9:
            vb.append(v_tcp / self.length_mm)
            ab.append(accel_mm_s2 / self.length_mm)
        if self.rot_deg > 1e-9:
            vb.append(rot_speed_deg_s / self.rot_deg)
            ab.append(rot_accel_deg_s2 / self.rot_deg)
        n = max(1, math.ceil(self.length_mm / path_step_mm), math.ceil(self.rot_deg / path_step_deg))
        self.s_grid = np.linspace(0.0, 1.0, n + 1)
        if not vb:
            self.q_grid = self.q_start[None].repeat(2, axis=0)
            self.s_grid = np.array([0.0, 1.0])
            self.profile = Trapezoid(0.0, 0.0, 0.0, 0.0)
            self.q_end = self.q_start.copy()
            self.duration_s = 0.0
            self.slowdown = 1.0
            return
        self.q_grid = self._solve_grid(self.s_grid)
        self.q_end = self.q_grid[-1]
        v, a = min(vb), min(ab)
        # joint-limit slow-down from the grid derivatives
        ds = np.diff(self.s_grid)
        d1 = np.diff(self.q_grid, axis=0) / ds[:, None]
        q1max = np.max(np.abs(d1), axis=0)
        q2max = np.zeros_like(q1max)
        if len(d1) > 1:
            d2 = np.diff(d1, axis=0) / (0.5 * (ds[1:] + ds[:-1]))[:, None]
            q2max = np.max(np.abs(d2), axis=0)
        v0 = v
        with np.errstate(divide="ignore"):
            v = min(v, float(np.min(np.where(q1max > 0, self.vmax / q1max, np.inf))),
                    float(np.min(np.where(q2max > 0, np.sqrt(0.5 * self.amax / q2max), np.inf))))
            a = min(a, float(np.min(np.where(q1max > 0, (self.amax - q2max * v * v) / q1max, np.inf))))
        self.slowdown = v0 / v
        self.profile = Trapezoid.fastest(v, a)
        self.duration_s = self.profile.duration

    # ------------------------------------------------------------------ path
    def poses_at_s(self, s) -> np.ndarray:
        """TCP poses (K, 4, 4) in {W} at path parameters ``s`` (K,)."""
        s = np.atleast_1d(np.asarray(s, float))
        out = np.zeros((len(s), 4, 4))
        out[:, 3, 3] = 1.0
        if self.arc is None:
            out[:, :3, 3] = self.p0 + np.outer(s, self.p1 - self.p0)
            out[:, :3, :3] = self.r0 @ rotations_from_rotvec(np.outer(s, self.w1))
        else:
            a = self.arc
            u = a.start - a.center
            vv = np.cross(a.normal, u)
            ang = s * a.sweep_rad
            out[:, :3, 3] = a.center + np.outer(np.cos(ang), u) + np.outer(np.sin(ang), vv)
            sv = max(self.s_via, 1e-12)
            f0 = np.clip(s / sv, 0.0, 1.0)
            f1 = np.clip((s - sv) / max(1.0 - sv, 1e-12), 0.0, 1.0)
            first = s <= sv
            r_a = self.r0 @ rotations_from_rotvec(np.outer(f0, self.w0v))
            r_b = self.rv @ rotations_from_rotvec(np.outer(f1, self.wv1))
            out[:, :3, :3] = np.where(first[:, None, None], r_a, r_b)
        return out

    def _solve_grid(self, s) -> np.ndarray:
        poses = self.poses_at_s(s)
        q, bad, err = self.solver.track_path(poses, self.q_start, **self.gantry_mode)
        if err is not None:
            p = poses[bad, :3, 3]
            raise UnreachableError(f"{self.kind} move: {err} at {100 * s[bad]:.1f} % of the path "
                                   f"({p[0]:.1f}, {p[1]:.1f}, {p[2]:.1f}) mm", err.reason)
        if len(q) > 1:
            kin = self.solver.kin
            limit = np.where(kin.prismatic, BRANCH_JUMP_MM, BRANCH_JUMP_DEG)
            ratio = np.abs(np.diff(q, axis=0)) / limit
            i, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
            if ratio[i, j] > 1.0:
                p = poses[i + 1, :3, 3]
                unit = "mm" if kin.prismatic[j] else "deg"
                raise UnreachableError(
                    f"{self.kind} move crosses a singularity: {kin.robot.joint_names[j]} jumps "
                    f"{abs(q[i + 1, j] - q[i, j]):.1f} {unit} at {100 * s[i + 1]:.1f} % of the path "
                    f"({p[0]:.1f}, {p[1]:.1f}, {p[2]:.1f}) mm", "singular")
        return q

    # ------------------------------------------------------------------ timing
    def s_at(self, t) -> np.ndarray:
        return self.profile.s(np.atleast_1d(t))

    def positions_at(self, t) -> np.ndarray:
        s = self.s_at(t)
        if self.duration_s == 0.0:
            return np.repeat(self.q_end[None], len(s), axis=0)
        ref = np.stack([np.interp(s, self.s_grid, self.q_grid[:, j]) for j in range(self.q_grid.shape[1])], axis=1)
        if not self.exact:
            return ref
        return self._exact(s, ref)

    def _exact(self, s, ref) -> np.ndarray:
        solver = self.solver
        poses = self.poses_at_s(s)
        ups = None
        if solver.gantry is not None:
            ups = solver.gantry_values(poses, float(self.q_start[3]), **self.gantry_mode)
        cand, status = solver.ik.candidates_batch(solver.base_world @ poses, ups, q_ref=ref)
        from olp_core.kinematics.ik import nearness_key

        key = nearness_key(cand, ref[:, None, :], solver.kin.vmax)
        key = np.where(status == 0, key, np.inf)
        pick = np.argmin(key, axis=1)
        out = cand[np.arange(len(s)), pick]
        bad = ~np.isfinite(key[np.arange(len(s)), pick])
        out[bad] = ref[bad]  # cannot happen on a path whose grid solved; keep the grid value
        return out
