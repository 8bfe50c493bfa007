"""W, P, R and the CONFIG string of a FANUC position, from the pose and the configuration.

- **W, P, R** (degrees): fixed-axis X-Y-Z angles, ``R = Rz(R) Ry(P) Rx(W)``, from
  :func:`olp_core.geometry.rotations.xyzwpr_from_pose` (digest §2.1; gimbal lock at
  P = ±90° puts the whole rotation about z into R).
- **CONFIG** ``'<F|N> <U|D> <T|B>, t1, t4, t6'`` (digest §2.2) from the joint values in
  FANUC's convention (J3 against the horizontal), with the wrist centre (the J5 axis
  origin) from Pinocchio's forward kinematics:

  - **F** when J5 > 0, **N** otherwise;
  - **U/D**: the side of the shoulder–elbow line the wrist centre lies on, in the arm's
    vertical plane (the J1-rotated frame): with ``a`` = elbow − shoulder (J3 origin − J2
    origin) and ``w`` = wrist centre − shoulder, the elbow is **up** when
    ``a_x w_z − a_z w_x < 0`` — the sign of the zero pose (upper arm vertical, forearm
    forward), which FANUC calls U. For the M-6iB the boundary is the elbow singularity
    (forearm turned ≈ 9.24° past the upper-arm line, atan2(100, 615));
  - **T/B**: **B** when the wrist centre lies behind the J1 axis (x ≤ 0 in the J1-rotated
    frame), **T** otherwise;
  - **turn numbers** of J1, J4, J6: ``t`` such that the angle lies in
    (−180 + 360 t, 180 + 360 t]; +180° exactly is turn 1, −180° turn −1 (RoboDK's rule,
    matching the controller's measured behaviour). The angle is first rounded to the
    3 decimals written in /POS, so the turn matches the written value (the controller's
    tolerance is ≈ 0.0005°, half the last written digit).

numpy is imported inside the functions (the writer's module is loaded with the plugins).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from olp_fanuc.ls_format import FanucConfig

if TYPE_CHECKING:
    from olp_core.kinematics.chain import Kinematics


def turn_number(angle_deg: float) -> int:
    """FANUC turn number of a joint angle (degrees), after rounding to 3 decimals.

    >>> turn_number(180.0), turn_number(179.9993), turn_number(-180.0), turn_number(-181.0), turn_number(540.0)
    (1, 0, -1, -1, 2)
    """
    a = round(float(angle_deg), 3)
    if a >= 0:
        return int(math.floor((a + 180.0) / 360.0))
    return -int(math.floor((-a + 180.0) / 360.0))


def config_from_joints(kin: "Kinematics", q_deg) -> FanucConfig:
    """The CONFIG of controller joint values ``q_deg`` (n,), degrees, FANUC convention.

    The arm's joints are ``q_deg[kin.arm_offset : kin.arm_offset + 6]`` (J1..J6).

    Parameters
    ----------
    kin : the robot's :class:`~olp_core.kinematics.chain.Kinematics`.
    q_deg : array_like, shape (n,)
        Joint values in degrees (mm for prismatic joints), controller convention.
    """
    import numpy as np

    q = np.asarray(q_deg, float)
    o = kin.arm_offset
    j1, j4, j5, j6 = q[o], q[o + 3], q[o + 4], q[o + 5]
    shoulder = kin.joint_origin_mm(q, o + 1, convention="controller")
    elbow = kin.joint_origin_mm(q, o + 2, convention="controller")
    wrist = kin.joint_origin_mm(q, o + 4, convention="controller")
    j1_origin = kin.joint_origin_mm(q, o, convention="controller")
    # the J1-rotated frame: its x axis is the arm's forward direction, z the J1 axis
    base_to_j1 = _j1_axes(kin, q)
    xa, za = base_to_j1[:, 0], base_to_j1[:, 2]
    a = elbow - shoulder
    w = wrist - shoulder
    cross = float(a @ xa) * float(w @ za) - float(a @ za) * float(w @ xa)
    top = float((wrist - j1_origin) @ xa) > 0.0
    return FanucConfig(flip=bool(j5 > 0), up=cross < 0.0, top=top,
                       turns=(turn_number(j1), turn_number(j4), turn_number(j6)))


def _j1_axes(kin: "Kinematics", q) -> "np.ndarray":  # noqa: F821
    """Rotation (3×3) of the link J1 turns, in the base frame, at controller values ``q``."""
    link = kin.robot.joint_names[kin.arm_offset]
    import pinocchio as pin

    jid = kin.model.getJointId(link)
    pin.forwardKinematics(kin.model, kin.data, kin._q(q, "controller"))
    r = kin.data.oMi[jid].rotation.copy()
    b = kin._base_inv()
    return r if b is None else b[:3, :3] @ r


def xyzwpr_config_from_joints(kin: "Kinematics", q_deg) -> tuple[tuple[float, ...], FanucConfig]:
    """TCP pose as (x, y, z mm, w, p, r deg) in the base frame and the CONFIG at ``q_deg``."""
    from olp_core.geometry.rotations import xyzwpr_from_pose

    t = kin.fk(q_deg)[1]
    v = tuple(float(x) for x in xyzwpr_from_pose(t))
    return v, config_from_joints(kin, q_deg)
