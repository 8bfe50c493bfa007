"""A robot model loaded into Pinocchio: forward kinematics, Jacobians, limits.

Units at this surface: joint values in degrees (mm for prismatic joints), poses as
4×4 matrices with translation in **mm**, expressed in the model's base frame
(``RobotModel.base_link``). Inside, Pinocchio works in metres and radians.

Joint values come in two conventions (see :mod:`olp_core.kinematics.conventions`):
``"controller"`` (the robot model's own: FANUC J3 against the horizontal, limits and
speeds in these terms) and ``"urdf"`` (the URDF's joint values, as in
:class:`~olp_core.motion.trajectory.Trajectory`).
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from olp_core.errors import RobotModelError
from olp_core.kinematics.conventions import controller_from_urdf_deg, urdf_from_controller_deg
from olp_core.geometry.rotations import inverse_pose

if TYPE_CHECKING:
    from olp_core.robots import RobotModel

TCP_FRAME = "olp_tcp"
"""Name of the frame added to the Pinocchio model at the model's TCP."""


def _se3_to_mm(m) -> np.ndarray:
    t = m.homogeneous
    t[:3, 3] *= 1000.0
    return t


class Kinematics:
    """Pinocchio model and data of one :class:`~olp_core.robots.RobotModel`.

    Attributes
    ----------
    robot : RobotModel
    n : int
        Number of actuated joints (``robot.joint_names``).
    prismatic : ndarray of bool, shape (n,)
    lower, upper, vmax, amax : ndarray, shape (n,)
        Limits in the controller convention: deg (mm), deg/s (mm/s), deg/s² (mm/s²).
    arm_offset : int
        Index of the arm's J1 (0 for a floor arm, 4 for an arm behind gantry axes).
    reach_m : float
        Characteristic length of the arm, m: distance from the J2 axis to the flange at
        zero. Used to make the Jacobian's linear rows dimensionless.
    """

    def __init__(self, robot: "RobotModel") -> None:
        import pinocchio as pin

        self.robot = robot
        try:
            self.model = pin.buildModelFromXML(robot.urdf)
        except Exception as exc:  # noqa: BLE001 - Pinocchio raises plain RuntimeError
            raise RobotModelError(f"robot model {robot.name!r}: URDF does not load: {exc}") from exc
        self.data = self.model.createData()
        self.n = robot.dof
        if self.model.nq != self.n:
            raise RobotModelError(f"robot model {robot.name!r}: the URDF has {self.model.nq} joint values, "
                                  f"the model lists {self.n} joints")
        self.joint_ids = []
        self.q_index = np.zeros(self.n, dtype=int)
        prismatic = []
        for k, name in enumerate(robot.joint_names):
            if not self.model.existJointName(name):
                raise RobotModelError(f"robot model {robot.name!r}: joint {name!r} is not in the URDF")
            jid = self.model.getJointId(name)
            j = self.model.joints[jid]
            if j.nq != 1:
                raise RobotModelError(f"robot model {robot.name!r}: joint {name!r} has {j.nq} values; "
                                      "only revolute and prismatic joints are supported")
            self.joint_ids.append(jid)
            self.q_index[k] = j.idx_q
            prismatic.append(j.shortname().replace("JointModel", "").startswith("P"))
        self.prismatic = np.array(prismatic, dtype=bool)
        self.scale = np.where(self.prismatic, 1e-3, np.pi / 180.0)  # deg|mm -> rad|m
        for frame in (robot.base_link, robot.flange_link):
            if not self.model.existFrame(frame):
                raise RobotModelError(f"robot model {robot.name!r}: frame {frame!r} is not in the URDF")
        self.base_frame = self.model.getFrameId(robot.base_link)
        self.flange_frame = self.model.getFrameId(robot.flange_link)
        from olp_core.geometry.rotations import pose_from_xyzwpr

        t_tcp = pose_from_xyzwpr(robot.tcp)
        self.flange_tcp = t_tcp  # 4x4, mm
        fl = self.model.frames[self.flange_frame]
        placement = fl.placement * pin.SE3(t_tcp[:3, :3], t_tcp[:3, 3] / 1000.0)
        self.tcp_frame = self.model.addFrame(
            pin.Frame(TCP_FRAME, fl.parentJoint, self.flange_frame, placement, pin.FrameType.OP_FRAME))
        self.data = self.model.createData()
        bf = self.model.frames[self.base_frame]
        self._base_fixed = None
        if bf.parentJoint != 0:
            raise RobotModelError(f"robot model {robot.name!r}: base frame {robot.base_link!r} must be fixed to "
                                  "the URDF root")
        if not np.allclose(bf.placement.homogeneous, np.eye(4), atol=1e-12):
            self._base_fixed = inverse_pose(_se3_to_mm(bf.placement))
        self.lower = np.asarray(robot.lower_deg, float)
        self.upper = np.asarray(robot.upper_deg, float)
        self.vmax = np.asarray(robot.max_speed_deg_s, float)
        self.amax = np.asarray(robot.max_accel_deg_s2, float)
        self.home = np.asarray(robot.home_deg, float)
        self.convention = robot.convention
        self.arm_offset = max(0, self.n - 6)
        self.arm_joints = slice(self.arm_offset, self.n)
        self.revolute_arm = not bool(self.prismatic[self.arm_joints].any())
        q0 = np.zeros(self.n)
        p2 = self.joint_origin_mm(q0, min(self.arm_offset + 1, self.n - 1))
        pf = self.frame_pose(q0, self.flange_frame)[:3, 3]
        self.reach_m = max(float(np.linalg.norm(pf - p2)) / 1000.0, 1e-3)

    # ----------------------------------------------------------------- conventions
    def to_urdf(self, q) -> np.ndarray:
        """URDF joint values (..., n) from controller values, deg/mm."""
        return urdf_from_controller_deg(q, self.convention, self.arm_offset)

    def to_controller(self, q) -> np.ndarray:
        """Controller joint values (..., n) from URDF values, deg/mm."""
        return controller_from_urdf_deg(q, self.convention, self.arm_offset)

    def pin_q(self, q_urdf) -> np.ndarray:
        """Pinocchio configuration vector (rad/m) from URDF joint values (n,) in deg/mm."""
        q = np.zeros(self.model.nq)
        q[self.q_index] = np.asarray(q_urdf, float) * self.scale
        return q

    def _q(self, q, convention: str) -> np.ndarray:
        if convention == "controller":
            return self.pin_q(self.to_urdf(q))
        if convention == "urdf":
            return self.pin_q(q)
        raise ValueError(f"convention must be 'controller' or 'urdf', not {convention!r}")

    # ----------------------------------------------------------------- kinematics
    def _update(self, q, convention: str) -> None:
        import pinocchio as pin

        pin.framesForwardKinematics(self.model, self.data, self._q(q, convention))

    def _base_inv(self) -> np.ndarray | None:
        """Inverse of the base frame's (constant) pose in the URDF root; None when identity."""
        return self._base_fixed

    def _in_base(self, fid: int) -> np.ndarray:
        t = _se3_to_mm(self.data.oMf[fid])
        b = self._base_inv()
        return t if b is None else b @ t

    def frame_pose(self, q, frame: int | str, convention: str = "urdf") -> np.ndarray:
        """4×4 pose (mm) of ``frame`` (id or name) in the base frame at joint values ``q``."""
        fid = self.model.getFrameId(frame) if isinstance(frame, str) else frame
        self._update(q, convention)
        return self._in_base(fid)

    def fk(self, q, convention: str = "controller") -> tuple[np.ndarray, np.ndarray]:
        """(flange, tcp) 4×4 poses (mm) in the base frame at joint values ``q`` (n,)."""
        self._update(q, convention)
        return self._in_base(self.flange_frame), self._in_base(self.tcp_frame)

    def tcp_pose(self, q, convention: str = "controller") -> np.ndarray:
        """TCP pose (4×4, mm) in the base frame at joint values ``q`` (n,) (the flange is not computed)."""
        self._update(q, convention)
        return self._in_base(self.tcp_frame)

    def tcp_poses(self, qs, convention: str = "controller") -> np.ndarray:
        """TCP poses (K, 4, 4) in mm in the base frame for joint values ``qs`` (K, n): the
        very floats :meth:`tcp_pose` gives row by row (the same Pinocchio call per row, the
        conversions and products done for all rows at once)."""
        import pinocchio as pin

        qs = np.atleast_2d(np.asarray(qs, float))
        out = np.empty((len(qs), 4, 4))
        if not len(qs):
            return out
        if convention not in ("controller", "urdf"):
            raise ValueError(f"convention must be 'controller' or 'urdf', not {convention!r}")
        urdf = self.to_urdf(qs) if convention == "controller" else qs
        pq = np.zeros((len(qs), self.model.nq))
        pq[:, self.q_index] = urdf * self.scale
        fid, model, data = self.tcp_frame, self.model, self.data
        for i in range(len(qs)):
            pin.framesForwardKinematics(model, data, pq[i])
            out[i] = data.oMf[fid].homogeneous
        out[:, :3, 3] *= 1000.0
        b = self._base_inv()
        return out if b is None else b @ out

    def fk_tcp_many(self, qs, convention: str = "controller") -> np.ndarray:
        """TCP poses (K, 4, 4) in mm for joint values ``qs`` (K, n)."""
        qs = np.atleast_2d(np.asarray(qs, float))
        return np.stack([self.tcp_pose(q, convention) for q in qs]) if len(qs) else np.zeros((0, 4, 4))

    def link_poses(self, q, convention: str = "urdf") -> dict[str, np.ndarray]:
        """4×4 poses (mm) of every URDF link (Pinocchio BODY frames) in the base frame."""
        import pinocchio as pin

        self._update(q, convention)
        return {f.name: self._in_base(i) for i, f in enumerate(self.model.frames) if f.type == pin.FrameType.BODY}

    def joint_origin_mm(self, q, k: int, convention: str = "urdf") -> np.ndarray:
        """Position (mm, base frame) of the origin of joint ``k`` (index into joint_names)."""
        self._update(q, convention)
        t = _se3_to_mm(self.data.oMi[self.joint_ids[k]])
        b = self._base_inv()
        return (t if b is None else b @ t)[:3, 3]

    def jacobian(self, q, convention: str = "controller") -> np.ndarray:
        """TCP Jacobian (6, n) in the base frame's axes (LOCAL_WORLD_ALIGNED) with respect
        to the **URDF** joint values: rows 0–2 linear velocity in m/s, rows 3–5 angular
        velocity in rad/s, per rad/s (revolute) or m/s (prismatic) of each joint."""
        import pinocchio as pin

        qq = self._q(q, convention)
        j = pin.computeFrameJacobian(self.model, self.data, qq, self.tcp_frame, pin.LOCAL_WORLD_ALIGNED)
        rb = self.model.frames[self.base_frame].placement.rotation
        out = np.empty((6, self.n))
        jj = j[:, [self.model.joints[jid].idx_v for jid in self.joint_ids]]
        out[:3] = rb.T @ jj[:3]
        out[3:] = rb.T @ jj[3:]
        return out

    def singularity_measure(self, q, convention: str = "controller") -> float:
        """Distance to singularity: the smallest singular value of the arm's 6×6 TCP
        Jacobian with its linear rows divided by ``reach_m`` (dimensionless).

        It is 0 exactly at a singularity (wrist J5 = 0, elbow stretched, wrist centre on
        the J1 axis) and of order 0.1–1 in the middle of the workspace. Gantry axes are
        left out: they would hide the arm's singularities.
        """
        j = self.jacobian(q, convention)[:, self.arm_joints].copy()
        j[:3] /= self.reach_m
        return float(np.linalg.svd(j, compute_uv=False)[-1])

    def within_limits(self, q, tol: float = 1e-7) -> np.ndarray:
        """True where controller joint values ``q`` (..., n) lie inside all limits."""
        q = np.asarray(q, float)
        return np.all((q >= self.lower - tol) & (q <= self.upper + tol), axis=-1)

    def limit_violations(self, q, tol: float = 1e-7) -> list[str]:
        """Human-readable list of the joints of ``q`` (controller values) beyond limits."""
        out = []
        for k, v in enumerate(np.asarray(q, float)):
            if v < self.lower[k] - tol or v > self.upper[k] + tol:
                unit = "mm" if self.prismatic[k] else "deg"
                out.append(f"{self.robot.joint_names[k]}={v:.3f} {unit} outside "
                           f"[{self.lower[k]:g}, {self.upper[k]:g}]")
        return out


@lru_cache(maxsize=32)
def _cached(key: str, urdf_hash: int, robot_json: str) -> Kinematics:
    from olp_core.robots import RobotModel

    return Kinematics(RobotModel.model_validate_json(robot_json))


def kinematics_for(robot: "RobotModel") -> Kinematics:
    """A (cached) :class:`Kinematics` for ``robot``; the same model gives the same object."""
    js = robot.model_dump_json()
    return _cached(robot.name, hash(js), js)
