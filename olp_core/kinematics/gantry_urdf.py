"""Seed 1's four-axis gantry (X, Y, Z, rotation) as URDF parts, and an arm hung under it.

Pure Python (imported when plugins register their robot models). Shared by every
gantry-mounted robot model (``dsme_gantry_robot``, ``fanuc_m6ib_gantry``), so all of them
have the same gantry: the same link and joint names, geometry, limits and speeds.

Frames (URDF, metres): the root ``base_link`` is the robot's mount ``base`` (normally the
cell's world frame {W}, z up). At gantry values (x, y, z, r) the head's mount point is at
(x, y, z) turned by r about the vertical; the arm's root link hangs from it, turned by π
about x (its z axis points down), ``drop_m`` below the mount point.

Joint order (controller order): ``gantry_x``, ``gantry_y``, ``gantry_z`` (prismatic, mm at
the user's surface), ``gantry_r`` (revolute about the vertical, deg). The URDF limits are
generous (x ±100 m, y ±20 m, z 0…10 m, r ±360°); a job's ``cell.gantry`` narrows them
(:class:`olp_core.kinematics.gantry.GantryRule`).

Geometry (documented in ``docs/robots.md``): a bridge beam 0.6 × 12 × 0.8 m at
:data:`BRIDGE_HEIGHT_M`, a carriage 0.9 × 0.9 × 0.5 m riding on it, a telescopic column
0.35 × 0.35 × 2.2 m rising above the mount point, a rotary head Ø 560 mm; masses 2500,
400, 300, 120 kg.
"""

from __future__ import annotations

import math
from dataclasses import replace

from olp_core.kinematics.urdf import Box, Cylinder, JointSpec, LinkSpec, RobotSpec

BRIDGE_HEIGHT_M = 5.0
"""Height of the gantry bridge's beam above the mount base, m (geometry only)."""

GANTRY_JOINTS = ("gantry_x", "gantry_y", "gantry_z", "gantry_r")
"""The gantry's joint names, controller order."""

GANTRY_LIMITS = [(-100000.0, 100000.0), (-20000.0, 20000.0), (0.0, 10000.0), (-360.0, 360.0)]
"""The URDF's gantry ranges (mm, mm, mm, deg): generous; the cell's spans narrow them."""

GANTRY_SPEEDS = [500.0, 500.0, 300.0, 45.0]
"""Top speeds of the gantry axes: mm/s (x, y, z), deg/s (r)."""

GANTRY_ACCEL_TIME_S = 0.5
"""Assumed time for each gantry axis to reach its top speed, s."""

GANTRY_HOME = [0.0, 0.0, 2500.0, 0.0]
"""Gantry home (mm, mm, mm, deg): head 2.5 m above the base, heading +X."""

GANTRY_MATERIALS = {"blue": (0.15, 0.3, 0.6, 1.0), "grey": (0.6, 0.6, 0.62, 1.0)}
"""Colours (r, g, b, a) of the gantry's links."""


def gantry_links_joints(arm_base_link: str = "arm_base", drop_m: float = 0.0
                        ) -> tuple[list[LinkSpec], list[JointSpec]]:
    """The gantry's links (``base_link`` … ``gantry_head``) and joints (the four axes and
    the fixed ``arm_mount`` from ``gantry_head`` to ``arm_base_link``).

    Parameters
    ----------
    arm_base_link : name of the arm's root link (child of ``arm_mount``).
    drop_m : distance (m) from the head's mount point down to the arm's root frame, whose
        z axis points down (``rpy = (π, 0, 0)``).

    Returns
    -------
    links : 5 :class:`LinkSpec` (the arm's root link is not among them).
    joints : 5 :class:`JointSpec` in URDF order.
    """
    h = BRIDGE_HEIGHT_M
    links = [
        LinkSpec("base_link"),
        # bridge frame: (x, 0, 0); a beam across Y at the bridge height
        LinkSpec("gantry_bridge", 2500.0, (Box((0.6, 12.0, 0.8), (0.0, 0.0, h)),), "blue"),
        # carriage frame: (x, y, 0); rides on the beam
        LinkSpec("gantry_carriage", 400.0, (Box((0.9, 0.9, 0.5), (0.0, 0.0, h - 0.65)),), "blue"),
        # column frame: the mount point (x, y, z); the telescopic column rises above it
        LinkSpec("gantry_column", 300.0, (Box((0.35, 0.35, 2.2), (0.0, 0.0, 1.25)),), "blue"),
        # head frame: the mount point turned by gantry_r; the rotary head sits above it
        LinkSpec("gantry_head", 120.0, (Cylinder(0.28, 0.15, (0.0, 0.0, 0.075)),), "grey"),
    ]
    (lx, hx), (ly, hy), (lz, hz), (lr, hr) = GANTRY_LIMITS
    vx, vy, vz, vr = GANTRY_SPEEDS
    joints = [
        JointSpec("gantry_x", "prismatic", "base_link", "gantry_bridge", axis=(1.0, 0.0, 0.0),
                  lower=lx / 1000.0, upper=hx / 1000.0, velocity=vx / 1000.0, effort=20000.0),
        JointSpec("gantry_y", "prismatic", "gantry_bridge", "gantry_carriage", axis=(0.0, 1.0, 0.0),
                  lower=ly / 1000.0, upper=hy / 1000.0, velocity=vy / 1000.0, effort=10000.0),
        JointSpec("gantry_z", "prismatic", "gantry_carriage", "gantry_column", axis=(0.0, 0.0, 1.0),
                  lower=lz / 1000.0, upper=hz / 1000.0, velocity=vz / 1000.0, effort=10000.0),
        JointSpec("gantry_r", "revolute", "gantry_column", "gantry_head", axis=(0.0, 0.0, 1.0),
                  lower=math.radians(lr), upper=math.radians(hr), velocity=math.radians(vr), effort=5000.0),
        JointSpec("arm_mount", "fixed", "gantry_head", arm_base_link, xyz=(0.0, 0.0, -float(drop_m) + 0.0),
                  rpy=(math.pi, 0.0, 0.0)),
    ]
    return links, joints


def renamed_link(spec: RobotSpec, old: str, new: str) -> RobotSpec:
    """A copy of ``spec`` with link ``old`` called ``new`` (in its links and joints)."""
    links = [replace(lk, name=new) if lk.name == old else lk for lk in spec.links]
    joints = [replace(j, parent=new if j.parent == old else j.parent, child=new if j.child == old else j.child)
              for j in spec.joints]
    return RobotSpec(spec.name, links, joints, dict(spec.materials))


def arm_under_gantry(name: str, arm: RobotSpec, arm_root: str = "base_link", arm_base_link: str = "arm_base",
                     drop_m: float = 0.0) -> RobotSpec:
    """The robot spec of ``arm`` (a floor arm's spec, root link ``arm_root``) hanging from
    the gantry: the gantry's links and joints first, then the arm's, its root link
    renamed ``arm_base_link`` and hung ``drop_m`` (m) below the head's mount point.

    Materials: the gantry's, then the arm's (an arm colour of the same name wins).
    """
    if arm_root not in {lk.name for lk in arm.links}:
        raise ValueError(f"arm spec {arm.name!r} has no link {arm_root!r}")
    hung = renamed_link(arm, arm_root, arm_base_link)
    g_links, g_joints = gantry_links_joints(arm_base_link, drop_m)
    return RobotSpec(name, [*g_links, *hung.links], [*g_joints, *hung.joints],
                     {**GANTRY_MATERIALS, **hung.materials})
