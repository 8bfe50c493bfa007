"""Inverse kinematics: every branch of a six-axis arm, within joint limits.

The analytic solver is ``eaik`` (subproblem decomposition). It is built from the arm's
joint axes ``H`` and the offsets ``P`` between them, read from the Pinocchio model at
zero (so its forward kinematics matches Pinocchio's to ~1e-12), expressed in the
**arm base frame** A: the frame where J1 sits at J1 = 0. For a floor arm A is the
model's base frame; behind gantry axes it moves with them.

For each pose eaik returns up to 8 branches (shoulder front/back × elbow up/down ×
wrist flip). Every exact branch is then

1. expanded by ±360° on joints whose range allows another turn (FANUC J4 ±190°,
   J6 ±360°),
2. converted to the controller convention and filtered by the joint limits,
3. ordered by nearness to a previous configuration: the slowest joint's travel time
   ``max_j |Δq_j| / vmax_j`` first, then the plain Euclidean distance in degrees.

Arms eaik cannot decompose fall back to damped least squares on Pinocchio's Jacobian
(:func:`dls_ik`) from the previous configuration, the home and fixed seeds.

Reasons for :class:`~olp_core.errors.UnreachableError`: ``out_of_reach`` (no exact
branch at all), ``joint_limit`` (exact branches, none inside the limits), ``singular``
(every branch inside the limits is closer to a singularity than the threshold).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np

from olp_core.errors import RobotModelError, UnreachableError
from olp_core.kinematics.chain import Kinematics, _se3_to_mm
from olp_core.geometry.rotations import inverse_pose

SINGULAR_BELOW = 0.01
"""Default threshold of :meth:`Kinematics.singularity_measure` under which a
configuration counts as singular. For the M-6iB the measure is ≈ 0.0058 per degree of
J5 near the wrist singularity, so 0.01 flags |J5| < 1.7°."""


@dataclass
class IkSolutions:
    """The solutions of one pose, nearest first.

    ``q`` (m, n): controller joint values (deg/mm); ``sigma`` (m,): singularity
    measure of each (NaN where not computed).
    """

    q: np.ndarray
    sigma: np.ndarray

    def __len__(self) -> int:
        return len(self.q)

    @property
    def best(self) -> np.ndarray:
        return self.q[0]


def nearness_key(q, q_ref, vmax) -> np.ndarray:
    """Sort key of candidate configurations ``q`` (m, n) relative to ``q_ref`` (n,):
    slowest-joint time (s) plus a 1e-6 × Euclidean (deg) tiebreak; shape (m,)."""
    d = np.abs(np.asarray(q, float) - np.asarray(q_ref, float))
    return np.max(d / vmax, axis=-1) + 1e-6 * np.linalg.norm(d, axis=-1)


class AnalyticIK:
    """eaik solver of the arm joints of ``kin``, poses of the flange in the arm base frame A."""

    def __init__(self, kin: Kinematics) -> None:
        import pinocchio as pin

        self.kin = kin
        if kin.n - kin.arm_offset != 6 or not kin.revolute_arm:
            raise RobotModelError(f"robot model {kin.robot.name!r}: analytic IK needs six revolute arm joints")
        model, data = kin.model, kin.model.createData()
        q0 = np.zeros(model.nq)
        pin.computeJointJacobians(model, data, q0)
        pin.updateFramePlacements(model, data)
        jids = kin.joint_ids[kin.arm_joints]
        a0 = self.arm_base_pose_root(q0, data)  # 4x4 mm, root frame
        a0_inv = inverse_pose(a0)
        pts, axes = [], []
        for jid in jids:
            t = a0_inv @ _se3_to_mm(data.oMi[jid])
            pts.append(t[:3, 3] / 1000.0)
            jw = pin.getJointJacobian(model, data, jid, pin.WORLD)[3:, model.joints[jid].idx_v]
            axes.append(a0_inv[:3, :3] @ jw)
        fl = a0_inv @ _se3_to_mm(data.oMf[kin.flange_frame])
        p = [pts[0]] + [pts[i + 1] - pts[i] for i in range(5)] + [fl[:3, 3] / 1000.0 - pts[5]]
        self.H = np.array(axes)
        self.P = np.array(p)
        self.R0 = fl[:3, :3]  # flange orientation in A at zero
        from eaik.IK_HP import HPRobot

        self.solver = HPRobot(self.H, self.P)
        self.decomposable = bool(self.solver.hasKnownDecomposition())
        # turn expansion: offsets of 0, ±360 where a joint's range is wider than 360°
        arm = slice(kin.arm_offset, kin.n)
        lo, hi = kin.lower[arm], kin.upper[arm]
        choices = [(0.0, -360.0, 360.0) if (h - l) > 360.0 else (0.0,) for l, h in zip(lo, hi)]
        self.turns = np.array(list(product(*choices)))  # (T, 6) degrees

    def arm_base_pose_root(self, q_pin, data=None) -> np.ndarray:
        """Pose (4×4, mm) of the arm base frame A in the URDF root for Pinocchio ``q_pin``
        (joint placements of the upstream joints must be up to date in ``data``)."""
        kin = self.kin
        data = data if data is not None else kin.data
        j1 = kin.joint_ids[kin.arm_offset]
        parent = kin.model.parents[j1]
        return _se3_to_mm(data.oMi[parent] * kin.model.jointPlacements[j1])

    def flange_targets(self, t_a_tcp_mm) -> np.ndarray:
        """eaik targets (K, 4, 4) in metres for TCP poses (K, 4, 4) mm in frame A."""
        t = np.asarray(t_a_tcp_mm, float).reshape(-1, 4, 4) @ inverse_pose(self.kin.flange_tcp)
        out = t.copy()
        out[:, :3, :3] = t[:, :3, :3] @ self.R0.T
        out[:, :3, 3] = t[:, :3, 3] / 1000.0
        return out

    def raw_batch(self, t_a_tcp_mm) -> tuple[np.ndarray, np.ndarray]:
        """All exact arm branches for TCP poses (K, 4, 4) mm in A.

        Returns ``q`` (K, 8, 6) URDF degrees (NaN where a branch is missing or only a
        least-squares approximation) and ``ok`` (K, 8) bool.
        """
        targets = self.flange_targets(t_a_tcp_mm)
        k = len(targets)
        q = np.full((k, 8, 6), np.nan)
        if k == 0:
            return q, np.zeros((0, 8), bool)
        sols = (self.solver.IK_batched(list(targets), 1) if k > 16 else [self.solver.IK(t) for t in targets])
        qs_all = [s.Q for s in sols]
        ls_all = [s.is_LS for s in sols]
        full = [i for i, x in enumerate(qs_all) if x.shape == (8, 6)]
        if full:  # fast path: eaik returned its 8 branches
            qs = np.array([qs_all[i] for i in full], dtype=float)
            ls = np.array([ls_all[i] for i in full], dtype=bool)
            q[full] = np.where(ls[..., None], np.nan, np.degrees(qs))
        if len(full) < k:
            fs = set(full)
            for i in range(k):
                if i in fs or qs_all[i].size == 0:
                    continue
                qe = np.asarray(qs_all[i], float).reshape(-1, 6)[~np.asarray(ls_all[i], bool)][:8]
                q[i, : len(qe)] = np.degrees(qe)
        ok = ~np.isnan(q[..., 0])
        return q, ok


def dls_ik(kin: Kinematics, t_base_tcp_mm, q_start_ctrl, *, tol_mm: float = 1e-6, tol_rad: float = 1e-9,
           iters: int = 200, damping: float = 1e-6) -> np.ndarray | None:
    """Damped-least-squares IK with Pinocchio (numeric fallback).

    Returns controller joint values (n,) reaching ``t_base_tcp_mm`` within the
    tolerances from ``q_start_ctrl``, or None when it does not converge. Only the arm
    joints move (gantry axes stay where ``q_start_ctrl`` puts them).
    """
    import pinocchio as pin

    target = np.asarray(t_base_tcp_mm, float)
    tgt = pin.SE3(target[:3, :3], target[:3, 3] / 1000.0)
    base = kin.model.frames[kin.base_frame].placement
    tgt_root = base * tgt
    q = kin.pin_q(kin.to_urdf(q_start_ctrl))
    data = kin.model.createData()
    vidx = [kin.model.joints[j].idx_v for j in kin.joint_ids[kin.arm_joints]]
    for _ in range(iters):
        pin.framesForwardKinematics(kin.model, data, q)
        cur = data.oMf[kin.tcp_frame]
        err = pin.log6(cur.actInv(tgt_root)).vector  # in the TCP frame
        if np.linalg.norm(err[:3]) < tol_mm / 1000.0 and np.linalg.norm(err[3:]) < tol_rad:
            qd = np.zeros(kin.n)
            qd[:] = q[kin.q_index] / kin.scale
            return kin.to_controller(qd)
        j = np.asarray(pin.computeFrameJacobian(kin.model, data, q, kin.tcp_frame, pin.LOCAL)).reshape(6, -1)
        jl = pin.Jlog6(cur.actInv(tgt_root))
        ja = -(jl @ j)[:, vidx]
        dq = -ja.T @ np.linalg.solve(ja @ ja.T + damping * np.eye(6), err)
        v = np.zeros(kin.model.nv)
        v[vidx] = dq
        q = pin.integrate(kin.model, q, v)
    return None


class IkSolver:
    """All IK branches of a robot's TCP pose, within limits, nearest first.

    Parameters
    ----------
    kin : Kinematics
    singular_below : float
        Threshold of the singularity measure (see :data:`SINGULAR_BELOW`).
    """

    def __init__(self, kin: Kinematics, singular_below: float = SINGULAR_BELOW) -> None:
        self.kin = kin
        self.singular_below = singular_below
        self.analytic: AnalyticIK | None = None
        if kin.n - kin.arm_offset == 6 and kin.revolute_arm:
            a = AnalyticIK(kin)
            if a.decomposable:
                self.analytic = a
        self._rng_seeds = np.random.default_rng(0).uniform(kin.lower, kin.upper, size=(12, kin.n))

    # -------------------------------------------------------------- frames
    def arm_base_pose(self, q_ctrl) -> np.ndarray:
        """Pose (4×4, mm) of the arm base frame A in the model's base frame at ``q_ctrl``
        (only the joints before the arm matter)."""
        import pinocchio as pin

        kin = self.kin
        pin.forwardKinematics(kin.model, kin.data, kin.pin_q(kin.to_urdf(q_ctrl)))
        j1 = kin.joint_ids[kin.arm_offset]
        a = _se3_to_mm(kin.data.oMi[kin.model.parents[j1]] * kin.model.jointPlacements[j1])
        b = kin._base_inv()
        return a if b is None else b @ a

    # -------------------------------------------------------------- candidates
    def candidates_batch(self, t_base_tcp_mm, upstream_ctrl=None, q_ref=None) -> tuple[np.ndarray, np.ndarray]:
        """Candidate configurations for TCP poses (K, 4, 4) mm in the base frame.

        ``upstream_ctrl`` (K, arm_offset) gives the joints before the arm (gantry axes)
        per pose. Without ``q_ref`` every ±360° variant inside the limits is returned
        (M = 8 × turn combinations); with ``q_ref`` ((n,) or (K, n), controller values)
        each branch keeps, joint by joint, the turn nearest to it (M = 8) — the nearest
        variant under :func:`nearness_key`, since that key grows with each |Δq_j|.

        Returns ``q`` (K, M, n) controller values and ``status`` (K, M) int: 0 inside
        limits, 1 exact but beyond a limit, -1 no solution (padding, q is NaN).
        """
        kin, an = self.kin, self.analytic
        if an is None:
            raise RobotModelError(f"robot model {kin.robot.name!r}: eaik cannot decompose this arm; "
                                  "use IkSolver.solve (numeric fallback)")
        t = np.asarray(t_base_tcp_mm, float).reshape(-1, 4, 4)
        k, off = len(t), kin.arm_offset
        if off:
            ups = np.asarray(upstream_ctrl, float).reshape(k, off)
            # the arm base depends on the upstream axes only: once per distinct setting (a gantry
            # stands still along a weld, so a tracked path has one)
            uniq, which = np.unique(ups, axis=0, return_inverse=True)
            a_inv = inverse_pose(np.stack([self.arm_base_pose(np.concatenate([u, np.zeros(6)])) for u in uniq]))
            t_a = a_inv[np.asarray(which).reshape(-1)] @ t
        else:
            ups = np.zeros((k, 0))
            t_a = t
        raw, ok = an.raw_batch(t_a)  # (K, 8, 6) urdf deg
        full_u = np.concatenate([np.broadcast_to(ups[:, None, :], (k, 8, off)), raw], axis=-1)
        ctrl = kin.to_controller(full_u)  # (K, 8, n)
        arm = (ctrl[..., off:] + 180.0) % 360.0 - 180.0  # revolute arm joints into [-180, 180)
        lo, hi = kin.lower[off:], kin.upper[off:]
        if q_ref is not None:
            ref = np.broadcast_to(np.asarray(q_ref, float), (k, kin.n))[:, None, off:]  # (K, 1, 6)
            offs = np.array([-360.0, 0.0, 360.0])
            var = arm[..., None] + offs  # (K, 8, 6, 3)
            inl = (var >= lo[:, None] - 1e-7) & (var <= hi[:, None] + 1e-7)
            dist = np.where(inl, np.abs(var - ref[..., None]), np.inf)
            pick = np.argmin(dist, axis=-1)
            chosen = np.take_along_axis(var, pick[..., None], axis=-1)[..., 0]
            any_in = inl.any(axis=-1)
            arm = np.where(any_in, chosen, arm)
            cand = np.concatenate([ctrl[..., :off], arm], axis=-1)
            okm = ok
        else:
            tt = an.turns  # (T, 6)
            cand_arm = arm[:, :, None, :] + tt[None, None, :, :]  # (K, 8, T, 6)
            up = np.broadcast_to(ctrl[:, :, None, :off], (k, 8, len(tt), off))
            cand = np.concatenate([up, cand_arm], axis=-1).reshape(k, 8 * len(tt), kin.n)
            okm = np.repeat(ok, len(tt), axis=1)
        inside = kin.within_limits(cand) & okm
        status = np.where(inside, 0, np.where(okm, 1, -1))
        if q_ref is None:
            # drop turn variants beyond the limits when their branch has one inside
            keep = (status == 0) | (np.arange(cand.shape[1]) % len(an.turns) == 0)[None, :]
            status = np.where(keep, status, -1)
        return cand, status

    # -------------------------------------------------------------- single pose
    def solve(self, t_base_tcp_mm, q_near=None, upstream_ctrl=None, *, check_singular: bool = True) -> IkSolutions:
        """Every solution of TCP pose ``t_base_tcp_mm`` (4×4, mm, base frame), nearest to
        ``q_near`` (controller values; default: home) first.

        Raises :class:`UnreachableError` with reason out_of_reach, joint_limit or singular.
        """
        kin = self.kin
        q_ref = kin.home if q_near is None else np.asarray(q_near, float)
        if self.analytic is None:
            return self._solve_numeric(t_base_tcp_mm, q_ref, upstream_ctrl, check_singular)
        ups = None if kin.arm_offset == 0 else np.asarray(upstream_ctrl, float)[None]
        cand, status = self.candidates_batch(np.asarray(t_base_tcp_mm, float)[None], ups)
        cand, status = cand[0], status[0]
        if not (status >= 0).any():
            raise UnreachableError("no inverse-kinematics solution: the pose is out of reach", "out_of_reach")
        inside = cand[status == 0]
        if len(inside) == 0:
            best = cand[status == 1][np.argmin(nearness_key(cand[status == 1], q_ref, kin.vmax))]
            raise UnreachableError("every solution is beyond a joint limit: "
                                   + "; ".join(kin.limit_violations(best)), "joint_limit")
        inside = inside[np.argsort(nearness_key(inside, q_ref, kin.vmax), kind="stable")]
        sig = np.full(len(inside), np.nan)
        if check_singular:
            sig = np.array([kin.singularity_measure(q) for q in inside])
            good = sig >= self.singular_below
            if not good.any():
                raise UnreachableError(f"every solution is within the singularity threshold "
                                       f"(measure {sig.max():.4f} < {self.singular_below})", "singular")
            inside, sig = inside[good], sig[good]
        return IkSolutions(inside, sig)

    def _solve_numeric(self, t, q_ref, upstream_ctrl, check_singular) -> IkSolutions:
        kin = self.kin
        starts = [q_ref, kin.home, *self._rng_seeds]
        sols: list[np.ndarray] = []
        for s in starts:
            s = np.array(s, float)
            if kin.arm_offset and upstream_ctrl is not None:
                s[: kin.arm_offset] = upstream_ctrl
            q = dls_ik(kin, t, s)
            if q is None:
                continue
            arm = q[kin.arm_joints]
            q[kin.arm_joints] = np.where(kin.prismatic[kin.arm_joints], arm, (arm + 180.0) % 360.0 - 180.0)
            if not any(np.allclose(q, o, atol=1e-6) for o in sols):
                sols.append(q)
        if not sols:
            raise UnreachableError("numeric inverse kinematics did not converge: the pose is out of reach",
                                   "out_of_reach")
        cand = np.array(sols)
        inside = cand[kin.within_limits(cand)]
        if len(inside) == 0:
            raise UnreachableError("every solution is beyond a joint limit: "
                                   + "; ".join(kin.limit_violations(cand[0])), "joint_limit")
        inside = inside[np.argsort(nearness_key(inside, q_ref, kin.vmax), kind="stable")]
        sig = np.array([kin.singularity_measure(q) for q in inside]) if check_singular else np.full(len(inside), np.nan)
        if check_singular:
            if not (sig >= self.singular_below).any():
                raise UnreachableError("every solution is within the singularity threshold", "singular")
            inside, sig = inside[sig >= self.singular_below], sig[sig >= self.singular_below]
        return IkSolutions(inside, sig)
