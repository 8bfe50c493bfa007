"""FANUC robot models: the ArcMate 100iB / M-6iB (and its short-arm /6S variant).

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
  tool z tilted by P = −22° (tool frame W, P, R = 0, −22, 0 degrees).
- **Masses** (kg, total ≈ 135 with the torch): base 40, J1 turret 35, upper arm 20,
  elbow 14, forearm 12, wrist 6, flange 1, torch 3; solids are boxes and cylinders that
  bound the links (visual = collision).

Imports are pure Python: this module is imported when plugins load.
"""

from __future__ import annotations

import math
from typing import Callable

from olp_core.kinematics.urdf import Box, Cylinder, JointSpec, LinkSpec, RobotSpec, cylinder_between, urdf_from_spec
from olp_core.robots import RobotModel

R = math.radians

TCP_22DEG_TORCH = (-65.0, 0.0, 420.0, 0.0, -22.0, 0.0)
"""The default torch: TCP (x, y, z) mm and (w, p, r) deg relative to the flange."""

ACCEL_TIME_S = 0.4
"""Assumed time for each joint to reach its top speed, s (accelerations = speed / this)."""


def _m6ib_spec(name: str, upper_arm_m: float, forearm_m: float, tcp: tuple[float, ...],
               limits_urdf: list[tuple[float, float]], speeds_deg_s: list[float]) -> RobotSpec:
    """The URDF spec of an M-6iB-type arm with the given upper arm (J2→J3) and forearm
    (J3→wrist centre) lengths (m); J3 offset 0.100 m, J1→J2 0.150 m, wrist→flange 0.100 m."""
    a1, a3, d6 = 0.150, 0.100, 0.100
    x_t, y_t, z_t = (c / 1000.0 for c in tcp[:3])
    w_t, p_t, r_t = (R(c) for c in tcp[3:])
    neck_start = (0.0, 0.0, 0.26)
    neck_end = (x_t * 0.9 + neck_start[0] * 0.1, 0.0, neck_start[2] + (z_t - neck_start[2]) * 0.9)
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
                                cylinder_between(neck_start, neck_end, 0.012)), "dark"),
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


def _m6ib(name: str, description: str, *, short_arm: bool = False) -> RobotModel:
    upper, fore = (0.360, 0.430) if short_arm else (0.600, 0.615)
    lower_deg = [-170.0, -90.0, -155.0 if short_arm else -170.0, -190.0, -140.0, -360.0]
    upper_deg = [170.0, 160.0, 155.0 if short_arm else 170.0, 190.0, 140.0, 360.0]
    speeds = [200.0, 200.0, 260.0, 400.0, 400.0, 720.0] if short_arm else [150.0, 160.0, 170.0, 400.0, 400.0, 520.0]
    # URDF joint_3 = J3_fanuc + J2: its range is the sum of both ranges
    limits_urdf = [(lo, hi) for lo, hi in zip(lower_deg, upper_deg)]
    limits_urdf[2] = (lower_deg[2] + lower_deg[1], upper_deg[2] + upper_deg[1])
    spec = _m6ib_spec(name, upper, fore, TCP_22DEG_TORCH, limits_urdf, speeds)
    return RobotModel(
        name=name,
        description=description,
        urdf=urdf_from_spec(spec),
        joint_names=[f"joint_{i}" for i in range(1, 7)],
        lower_deg=lower_deg,
        upper_deg=upper_deg,
        max_speed_deg_s=speeds,
        max_accel_deg_s2=[round(v / ACCEL_TIME_S, 6) for v in speeds],
        home_deg=[0.0, 0.0, 0.0, 0.0, -90.0, 0.0],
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


MODELS: dict[str, Callable[[], RobotModel]] = {
    "fanuc_m6ib": fanuc_m6ib,
    "arcmate_100ib": arcmate_100ib,
    "fanuc_m6ib_6s": fanuc_m6ib_6s,
}
"""Robot-model factories registered by the fanuc plugin, by name."""
