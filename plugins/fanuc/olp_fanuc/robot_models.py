"""FANUC robot models: the ArcMate 100iB / M-6iB (and its short-arm /6S variant), and
the M-6iB hanging from seed 1's four-axis gantry (``fanuc_m6ib_gantry``).

Dimensions (mm) from the ROS-Industrial ``fanuc_m6ib_support`` package, as collected in
the project's FANUC digest §4.1; joint ranges and speeds from §4.2 (FANUC manual
B-81545EN/01 via that package). Everything else is this module's documented choice:

- **Base frame** = FANUC's world frame: on the J1 axis at the height of the J2 axis
  (the robot's foot is 450 mm below it). A floor robot standing on z = 0 of {W} therefore
  has ``base`` z_mm = 450 in the cell.
- **Zero pose**: upper arm vertical, forearm horizontal, flange facing +X: the flange is at
  x = 150 + 615 + 100 = 865 mm, y = 0, z = 600 + 100 = 700 mm.
- **Joint convention** ``fanuc``: J3 is measured against the horizontal
  (J3_fanuc = J3_urdf − J2); limits, home, speeds and accelerations below are in FANUC
  terms, the URDF's own joint_3 limit is the coupled range (J3 + J2).
- **Accelerations** are not published: each joint reaches its top speed in 0.4 s
  (a plausible figure for this class of arm; a controller's real value depends on
  payload and the ACC setting).
- **TCP**: a 22° gooseneck MIG torch: tip at x = −65, y = 0, z = 420 mm from the flange,
  tool z tilted by P = −22° (tool frame W, P, R = 0, −22, 0 degrees). The torch: a Ø56 body
  260 mm along the flange axis, a Ø24 gooseneck along the TCP axis to a Ø18 × 60 mm gas
  nozzle whose face is 15 mm (the contact-tip-to-work distance, bare wire) from the TCP.
- **Masses** (kg, total ≈ 135 with the torch): base 40, J1 turret 35, upper arm 20,
  elbow 14, forearm 12, wrist 6, flange 1, torch 3; solids are boxes and cylinders that
  bound the links (visual = collision).

**On the gantry** (``fanuc_m6ib_gantry``): the same arm (:data:`M6IB`), its base frame
renamed ``arm_base`` and hung :data:`HANGING_DROP_M` below the gantry head's mount point,
z down (:func:`olp_core.kinematics.gantry_urdf.arm_under_gantry`: the gantry of
``dsme_gantry_robot``). Joints ``gantry_x``, ``gantry_y``, ``gantry_z`` (mm), ``gantry_r``
(deg), then J1…J6 in the FANUC convention; home: gantry (0, 0, 2500 mm, 0°), arm
(0, 0, 0, 0, 90, 0) — J5 = +90 points the hanging arm's torch down. A FANUC controller
drives the gantry as motion group 2 (see :mod:`olp_fanuc.writer`).

Imports are pure Python: this module is imported when plugins load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from olp_core.kinematics.gantry_urdf import (GANTRY_ACCEL_TIME_S, GANTRY_HOME, GANTRY_JOINTS, GANTRY_LIMITS,
                                             GANTRY_SPEEDS, arm_under_gantry)
from olp_core.kinematics.urdf import Box, Cylinder, JointSpec, LinkSpec, RobotSpec, cylinder_between, urdf_from_spec
from olp_core.robots import RobotModel

R = math.radians

TCP_22DEG_TORCH = (-65.0, 0.0, 420.0, 0.0, -22.0, 0.0)
"""The default torch: TCP (x, y, z) mm and (w, p, r) deg relative to the flange."""

NOZZLE_RADIUS_MM = 9.0
"""Gas nozzle radius (Ø18, within the Ø16–20 of MIG nozzles), mm."""
NOZZLE_LENGTH_MM = 60.0
"""Length of the gas nozzle, mm."""
STICKOUT_MM = 15.0
"""Contact-tip-to-work distance: bare wire between the nozzle's face and the TCP, mm."""

ACCEL_TIME_S = 0.4
"""Assumed time for each joint to reach its top speed, s (accelerations = speed / this)."""

ARM_JOINTS = tuple(f"joint_{i}" for i in range(1, 7))

HOME_FLOOR_DEG = (0.0, 0.0, 0.0, 0.0, -90.0, 0.0)
"""Home of a floor arm (FANUC convention): torch pointing down in front of the robot."""


def _m6ib_spec(name: str, upper_arm_m: float, forearm_m: float, tcp: tuple[float, ...],
               limits_urdf: list[tuple[float, float]], speeds_deg_s: list[float]) -> RobotSpec:
    """The URDF spec of an M-6iB-type arm with the given upper arm (J2→J3) and forearm
    (J3→wrist centre) lengths (m); J3 offset 0.100 m, J1→J2 0.150 m, wrist→flange 0.100 m."""
    a1, a3, d6 = 0.150, 0.100, 0.100
    x_t, y_t, z_t = (c / 1000.0 for c in tcp[:3])
    w_t, p_t, r_t = (R(c) for c in tcp[3:])
    # the gooseneck runs from the body's end along the TCP axis (which passes through it)
    # to the gas nozzle; the nozzle ends STICKOUT_MM before the TCP (the bare wire, which
    # the collision check models itself)
    neck_start = (0.0, 0.0, 0.26)
    axis = (x_t - neck_start[0], y_t - neck_start[1], z_t - neck_start[2])
    length = math.sqrt(sum(a * a for a in axis))

    def on_axis(back_mm: float) -> tuple[float, float, float]:
        f = 1.0 - back_mm / 1000.0 / length
        return tuple(n + f * a for n, a in zip(neck_start, axis))  # type: ignore[return-value]

    neck_end = on_axis(STICKOUT_MM + NOZZLE_LENGTH_MM)
    nozzle_end = on_axis(STICKOUT_MM)
    links = [
        LinkSpec("base_link", 40.0, (Cylinder(0.17, 0.20, (0.0, 0.0, -0.35)),), "yellow"),
        LinkSpec("link_1", 35.0, (Cylinder(0.15, 0.20, (0.0, 0.0, -0.15)),
                                  Box((0.26, 0.26, 0.22), (0.09, 0.0, 0.0))), "yellow"),
        LinkSpec("link_2", 20.0, (Box((0.13, 0.15, upper_arm_m + 0.16), (0.0, 0.0, upper_arm_m / 2.0)),), "yellow"),
        LinkSpec("link_3", 14.0, (Box((0.22, 0.17, 0.22), (0.0, 0.0, 0.03)),), "yellow"),
        LinkSpec("link_4", 12.0, (cylinder_between((0.10, 0.0, 0.0), (forearm_m - 0.06, 0.0, 0.0), 0.065),), "yellow"),
        LinkSpec("link_5", 6.0, (Box((0.12, 0.10, 0.11), (0.0, 0.0, 0.0)),), "yellow"),
        LinkSpec("link_6", 1.0, (cylinder_between((-0.03, 0.0, 0.0), (0.0, 0.0, 0.0), 0.045),), "dark"),
        LinkSpec("flange"),
        LinkSpec("torch", 3.0, (Cylinder(0.028, 0.26, (0.0, 0.0, 0.13)),
                                cylinder_between(neck_start, neck_end, 0.012),
                                cylinder_between(neck_end, nozzle_end, NOZZLE_RADIUS_MM / 1000.0)), "dark"),
        LinkSpec("tcp"),
    ]
    axes = [(0, 0, 1), (0, 1, 0), (0, -1, 0), (-1, 0, 0), (0, -1, 0), (-1, 0, 0)]
    origins = [(0.0, 0.0, 0.0), (a1, 0.0, 0.0), (0.0, 0.0, upper_arm_m), (0.0, 0.0, a3), (forearm_m, 0.0, 0.0),
               (d6, 0.0, 0.0)]
    parents = ["base_link", "link_1", "link_2", "link_3", "link_4", "link_5"]
    joints = [
        JointSpec(f"joint_{i + 1}", "revolute", parents[i], f"link_{i + 1}", origins[i], (0.0, 0.0, 0.0),
                  axes[i], R(limits_urdf[i][0]), R(limits_urdf[i][1]), R(speeds_deg_s[i]))  # type: ignore[arg-type]
        for i in range(6)
    ]
    joints += [
        JointSpec("joint_6-flange", "fixed", "link_6", "flange", (0.0, 0.0, 0.0), (math.pi, -math.pi / 2.0, 0.0)),
        JointSpec("flange-torch", "fixed", "flange", "torch"),
        JointSpec("torch-tcp", "fixed", "torch", "tcp", (x_t, y_t, z_t), (w_t, p_t, r_t)),
    ]
    return RobotSpec(name, links, joints, {"yellow": (0.95, 0.78, 0.05, 1.0), "dark": (0.2, 0.2, 0.22, 1.0)})


@dataclass(frozen=True)
class M6ibArm:
    """Dimensions (m) and ranges (deg, FANUC convention) of an M-6iB-type arm (digest §4)."""

    upper_arm_m: float
    forearm_m: float
    lower_deg: tuple[float, ...]
    upper_deg: tuple[float, ...]
    speeds_deg_s: tuple[float, ...]

    def limits_urdf(self) -> list[tuple[float, float]]:
        """URDF joint ranges (deg): joint_3 = J3_fanuc + J2, its range the sum of both ranges."""
        lim = [(lo, hi) for lo, hi in zip(self.lower_deg, self.upper_deg)]
        lim[2] = (self.lower_deg[2] + self.lower_deg[1], self.upper_deg[2] + self.upper_deg[1])
        return lim

    def spec(self, name: str, tcp: tuple[float, ...] = TCP_22DEG_TORCH) -> RobotSpec:
        """The arm's URDF spec (root ``base_link`` = FANUC's world frame)."""
        return _m6ib_spec(name, self.upper_arm_m, self.forearm_m, tcp, self.limits_urdf(), list(self.speeds_deg_s))


M6IB = M6ibArm(0.600, 0.615, (-170.0, -90.0, -170.0, -190.0, -140.0, -360.0),
               (170.0, 160.0, 170.0, 190.0, 140.0, 360.0), (150.0, 160.0, 170.0, 400.0, 400.0, 520.0))
"""The standard M-6iB / ArcMate 100iB arm."""

M6IB_6S = M6ibArm(0.360, 0.430, (-170.0, -90.0, -155.0, -190.0, -140.0, -360.0),
                  (170.0, 160.0, 155.0, 190.0, 140.0, 360.0), (200.0, 200.0, 260.0, 400.0, 400.0, 720.0))
"""The short-arm M-6iB/6S."""


def _m6ib(name: str, description: str, *, short_arm: bool = False) -> RobotModel:
    arm = M6IB_6S if short_arm else M6IB
    speeds = list(arm.speeds_deg_s)
    return RobotModel(
        name=name,
        description=description,
        urdf=urdf_from_spec(arm.spec(name)),
        joint_names=list(ARM_JOINTS),
        lower_deg=list(arm.lower_deg),
        upper_deg=list(arm.upper_deg),
        max_speed_deg_s=speeds,
        max_accel_deg_s2=[round(v / ACCEL_TIME_S, 6) for v in speeds],
        home_deg=list(HOME_FLOOR_DEG),
        base_link="base_link",
        flange_link="flange",
        tcp=TCP_22DEG_TORCH,
        convention="fanuc",
        mount="floor",
        tool_speed_max_mm_s=2000.0,
    )


def fanuc_m6ib() -> RobotModel:
    """FANUC M-6iB (ArcMate 100iB), standard arm: reach 1373 mm to the wrist centre."""
    return _m6ib("fanuc_m6ib", "FANUC M-6iB / ArcMate 100iB, 6 kg, reach 1373 mm, 22 deg torch")


def arcmate_100ib() -> RobotModel:
    """The ArcMate 100iB: the arc-welding name of the M-6iB (same arm)."""
    return _m6ib("arcmate_100ib", "FANUC ArcMate 100iB (= M-6iB), reach 1373 mm, 22 deg torch")


def fanuc_m6ib_6s() -> RobotModel:
    """FANUC M-6iB/6S (ArcMate 100iB/6S): short arm (upper arm 360, forearm 430 mm)."""
    return _m6ib("fanuc_m6ib_6s", "FANUC M-6iB/6S short arm, reach 951 mm, 22 deg torch", short_arm=True)


HANGING_DROP_M = 0.450
"""Mount point (the robot's foot on the gantry head) to the arm's base frame (J2 height), m."""

HOME_HANGING_DEG = (0.0, 0.0, 0.0, 0.0, 90.0, 0.0)
"""Home of the hanging arm (FANUC convention): J5 = +90 turns the torch down, the arm's
frame being upside down."""


def fanuc_m6ib_gantry() -> RobotModel:
    """The M-6iB hanging from the four-axis gantry of seed 1's cell (see the module
    docstring): joints ``gantry_x``, ``gantry_y``, ``gantry_z`` (mm), ``gantry_r`` (deg),
    then ``joint_1`` … ``joint_6`` (deg, FANUC convention)."""
    name = "fanuc_m6ib_gantry"
    arm = M6IB
    spec = arm_under_gantry(name, arm.spec(name), drop_m=HANGING_DROP_M)
    gantry_accel = [round(v / GANTRY_ACCEL_TIME_S, 6) for v in GANTRY_SPEEDS]
    arm_accel = [round(v / ACCEL_TIME_S, 6) for v in arm.speeds_deg_s]
    return RobotModel(
        name=name,
        description="FANUC M-6iB hanging from a 4-axis gantry (X, Y, Z, rotation), reach 1373 mm, 22 deg torch",
        urdf=urdf_from_spec(spec),
        joint_names=[*GANTRY_JOINTS, *ARM_JOINTS],
        lower_deg=[lo for lo, _ in GANTRY_LIMITS] + list(arm.lower_deg),
        upper_deg=[hi for _, hi in GANTRY_LIMITS] + list(arm.upper_deg),
        max_speed_deg_s=[*GANTRY_SPEEDS, *arm.speeds_deg_s],
        max_accel_deg_s2=gantry_accel + arm_accel,
        home_deg=[*GANTRY_HOME, *HOME_HANGING_DEG],
        base_link="base_link",
        flange_link="flange",
        tcp=TCP_22DEG_TORCH,
        convention="fanuc",
        mount="hanging",
        tool_speed_max_mm_s=2000.0,
    )


STATION_RULE: dict[str, dict[str, float]] = {"fanuc_m6ib_gantry": {"standoff_mm": 900.0, "height_mm": 1300.0}}
"""Parameters of the gantry station rule (:class:`olp_core.kinematics.gantry.GantryRule`)
that suit each gantry model's arm: the M-6iB's mount 900 mm behind and 1300 mm above the
TCP. The rule's defaults (1000/1500 mm) are the longer DSME arm's; on fr65 they bring the
M-6iB to singularity measure 0.023 and make the gantry track 35 weld points, these keep
the measure ≥ 0.042 and track 10 (``docs/robots.md``)."""


MODELS: dict[str, Callable[[], RobotModel]] = {
    "fanuc_m6ib": fanuc_m6ib,
    "arcmate_100ib": arcmate_100ib,
    "fanuc_m6ib_6s": fanuc_m6ib_6s,
    "fanuc_m6ib_gantry": fanuc_m6ib_gantry,
}
"""Robot-model factories registered by the fanuc plugin, by name."""
