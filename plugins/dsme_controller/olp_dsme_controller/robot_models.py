"""Seed 1's cell: a hanging six-axis welding robot on a four-axis gantry (X, Y, Z, rotation).

Seed 1 gives no dimensions; these are plausible ones for a shipyard subassembly line,
documented in ``docs/robots.md``. One model = one robot **with its own four gantry
axes** (a carriage on the shared bridge); a cell with three robots on one gantry lists
three robots of this model, each with its own ``zone`` along X.

Joint order (controller order, ``joint_names``):
``gantry_x``, ``gantry_y``, ``gantry_z`` (prismatic, mm), ``gantry_r`` (revolute about
the vertical, deg), then the arm ``joint_1`` … ``joint_6`` (deg, URDF convention: each
joint relative to the previous link, as the DSME controller reports them).

Frames: the URDF root ``base_link`` **is the cell's world frame {W}** (z up, floor at
z = 0). At gantry values (x, y, z, r) the head's mount point is at (x, y, z) mm in {W},
turned by r about z; the arm hangs from it (its J1 axis points down). The gantry's
URDF limits are generous; the checker clamps the axes to the job's ``cell.gantry``
spans and the robot's ``zone`` at run time (:mod:`olp_core.kinematics.gantry`).

Arm (mm): mount → J2 axis 450 down and 150 out; upper arm 700; elbow offset 120;
forearm 750 to the wrist centre; wrist → flange 100. Reach to the wrist centre
150 + 700 + √(750² + 120²) ≈ 1610 mm. Joint axes as a FANUC-type arm (J1 +z, J2 +y,
J3 −y, J4 −x, J5 −y, J6 −x in the hanging arm's frame). Torch: straight 22° gooseneck,
TCP (−65, 0, 420) mm, P = −22° from the flange, as the FANUC model's. The torch: a Ø56 body 260 mm
along the flange axis, then along the TCP's z axis (which passes through the body's end)
a Ø25 neck, a Ø18 × 60 mm gas nozzle and 15 mm of bare wire (contact tip to work).

Link names (stable; the scene exporter prefixes them with the robot name):
``base_link`` (= {W}), ``gantry_bridge``, ``gantry_carriage``, ``gantry_column``,
``gantry_head``, ``arm_base``, ``link_1`` … ``link_6``, ``flange``, ``torch``, ``tcp``.
"""

from __future__ import annotations

import math
from typing import Callable

from olp_core.kinematics.gantry_urdf import (BRIDGE_HEIGHT_M, GANTRY_JOINTS, GANTRY_LIMITS, GANTRY_SPEEDS,  # noqa: F401
                                             gantry_links_joints)
from olp_core.kinematics.urdf import Box, Cylinder, JointSpec, LinkSpec, RobotSpec, cylinder_between, urdf_from_spec
from olp_core.robots import RobotModel

R = math.radians

TCP_TORCH = (-65.0, 0.0, 420.0, 0.0, -22.0, 0.0)
"""TCP (x, y, z) mm, (w, p, r) deg relative to the flange: a 22° gooseneck MIG torch."""

NECK_RADIUS_MM = 12.5
"""Gooseneck radius (Ø25), mm."""
NOZZLE_RADIUS_MM = 9.0
"""Gas nozzle radius (Ø18, within the Ø16–20 of MIG nozzles), mm."""
NOZZLE_LENGTH_MM = 60.0
"""Length of the gas nozzle, mm."""
STICKOUT_MM = 15.0
"""Contact-tip-to-work distance: bare wire between the nozzle and the TCP, mm."""

ACCEL_TIME_S = 0.5
"""Assumed time for each axis to reach its top speed, s."""

ARM_JOINTS = tuple(f"joint_{i}" for i in range(1, 7))


def _gantry_arm_spec(name: str) -> RobotSpec:
    d1, a1, a2, a3, d4, d6 = 0.450, 0.150, 0.700, 0.120, 0.750, 0.100
    x_t, y_t, z_t = (c / 1000.0 for c in TCP_TORCH[:3])
    w_t, p_t, r_t = (R(c) for c in TCP_TORCH[3:])
    # the torch: a straight body along the flange axis, then the gooseneck and the
    # nozzle along the TCP's z axis (which passes through the body's end); the last
    # STICKOUT_MM before the TCP is bare wire (the collision check models it itself)
    neck0 = (0.0, 0.0, 0.26)
    axis = tuple((t - n) for t, n in zip((x_t, y_t, z_t), neck0))
    length = math.sqrt(sum(a * a for a in axis))

    def on_axis(back_mm: float) -> tuple[float, float, float]:
        f = 1.0 - back_mm / 1000.0 / length
        return tuple(n + f * a for n, a in zip(neck0, axis))  # type: ignore[return-value]

    neck1 = on_axis(STICKOUT_MM + NOZZLE_LENGTH_MM)
    nozzle1 = on_axis(STICKOUT_MM)
    links, joints = gantry_links_joints("arm_base")  # the shared gantry (olp_core.kinematics.gantry_urdf)
    links += [
        # arm base: hanging (z down); the J1 housing
        LinkSpec("arm_base", 60.0, (Cylinder(0.20, 0.20, (0.0, 0.0, 0.10)),), "orange"),
        LinkSpec("link_1", 50.0, (Cylinder(0.17, 0.15, (0.0, 0.0, 0.275)),
                                  Box((0.30, 0.30, 0.24), (0.10, 0.0, d1))), "orange"),
        LinkSpec("link_2", 30.0, (Box((0.16, 0.17, a2 + 0.18), (0.0, 0.0, a2 / 2.0)),), "orange"),
        LinkSpec("link_3", 20.0, (Box((0.26, 0.19, 0.26), (0.0, 0.0, a3 / 2.0)),), "orange"),
        LinkSpec("link_4", 16.0, (cylinder_between((0.12, 0.0, 0.0), (d4 - 0.07, 0.0, 0.0), 0.075),), "orange"),
        LinkSpec("link_5", 7.0, (Box((0.13, 0.11, 0.12), (0.0, 0.0, 0.0)),), "orange"),
        LinkSpec("link_6", 1.0, (cylinder_between((-0.03, 0.0, 0.0), (0.0, 0.0, 0.0), 0.05),), "dark"),
        LinkSpec("flange"),
        LinkSpec("torch", 3.0, (Cylinder(0.028, 0.26, (0.0, 0.0, 0.13)),
                                cylinder_between(neck0, neck1, NECK_RADIUS_MM / 1000.0),
                                cylinder_between(neck1, nozzle1, NOZZLE_RADIUS_MM / 1000.0)), "dark"),
        LinkSpec("tcp"),
    ]
    axes = [(0, 0, 1), (0, 1, 0), (0, -1, 0), (-1, 0, 0), (0, -1, 0), (-1, 0, 0)]
    origins = [(0.0, 0.0, 0.0), (a1, 0.0, d1), (0.0, 0.0, a2), (0.0, 0.0, a3), (d4, 0.0, 0.0), (d6, 0.0, 0.0)]
    parents = ["arm_base", "link_1", "link_2", "link_3", "link_4", "link_5"]
    lim = _ARM_LIMITS_DEG
    for i in range(6):
        joints.append(JointSpec(ARM_JOINTS[i], "revolute", parents[i], f"link_{i + 1}", origins[i],
                                (0.0, 0.0, 0.0), axes[i], R(lim[i][0]), R(lim[i][1]),  # type: ignore[arg-type]
                                R(_ARM_SPEEDS[i])))
    joints += [
        JointSpec("joint_6-flange", "fixed", "link_6", "flange", rpy=(math.pi, -math.pi / 2.0, 0.0)),
        JointSpec("flange-torch", "fixed", "flange", "torch"),
        JointSpec("torch-tcp", "fixed", "torch", "tcp", (x_t, y_t, z_t), (w_t, p_t, r_t)),
    ]
    return RobotSpec(name, links, joints, {
        "blue": (0.15, 0.3, 0.6, 1.0), "grey": (0.6, 0.6, 0.62, 1.0),
        "orange": (0.95, 0.45, 0.1, 1.0), "dark": (0.2, 0.2, 0.22, 1.0)})


_ARM_LIMITS_DEG = [(-180.0, 180.0), (-100.0, 135.0), (-160.0, 165.0), (-200.0, 200.0), (-135.0, 135.0),
                   (-360.0, 360.0)]
_ARM_SPEEDS = [120.0, 120.0, 140.0, 250.0, 250.0, 400.0]
_GANTRY_LIMITS = GANTRY_LIMITS
_GANTRY_SPEEDS = GANTRY_SPEEDS


def dsme_gantry_robot() -> RobotModel:
    """The hanging six-axis welding robot of seed 1 on its four-axis gantry carriage."""
    speeds = _GANTRY_SPEEDS + _ARM_SPEEDS
    return RobotModel(
        name="dsme_gantry_robot",
        description="hanging 6-axis welding robot on a 4-axis gantry (X, Y, Z, rotation), reach 1610 mm",
        urdf=urdf_from_spec(_gantry_arm_spec("dsme_gantry_robot")),
        joint_names=[*GANTRY_JOINTS, *ARM_JOINTS],
        lower_deg=[lo for lo, _ in _GANTRY_LIMITS + _ARM_LIMITS_DEG],
        upper_deg=[hi for _, hi in _GANTRY_LIMITS + _ARM_LIMITS_DEG],
        max_speed_deg_s=speeds,
        max_accel_deg_s2=[round(v / ACCEL_TIME_S, 6) for v in speeds],
        home_deg=[0.0, 0.0, 2500.0, 0.0, 0.0, 0.0, 0.0, 0.0, 90.0, 0.0],
        base_link="base_link",
        flange_link="flange",
        tcp=TCP_TORCH,
        convention="urdf",
        mount="hanging",
        tool_speed_max_mm_s=1000.0,
    )


MODELS: dict[str, Callable[[], RobotModel]] = {"dsme_gantry_robot": dsme_gantry_robot}
"""Robot-model factories registered by the dsme_controller plugin, by name."""


def dsme_robot_model(name: str) -> RobotModel:
    """The DSME plugin's robot model ``name`` (one of :data:`MODELS`), freshly built.

    Raises :class:`~olp_core.errors.UserInputError` for another name: a model of another
    plugin must be looked up in the registry (``ctx.robot_model`` in a stage).
    """
    factory = MODELS.get(name)
    if factory is None:
        from olp_core.errors import UserInputError

        raise UserInputError(f"unknown robot model {name!r}: the DSME controller knows {', '.join(sorted(MODELS))}; "
                             "a model of another plugin needs its registry (run the job's link stage, or "
                             "'olp controller serve dsme')")
    return factory()
