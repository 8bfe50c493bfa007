"""URDF text from a list of links and joints made of simple solids (pure Python).

Robot-model factories of the plugins build their URDF with this module at plugin-load
time, so it imports nothing heavy. Lengths are in **metres** and angles in **radians**,
as URDF requires; the factories convert from the mm/deg of their documented dimensions.

Every link carries the same solid as visual and collision geometry (a box or a
cylinder, placed by ``origin``), and an inertia computed from that solid and the
link's mass (uniform density), so the model is dynamically plausible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal
from xml.sax.saxutils import quoteattr

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Box:
    """A box of full edge lengths ``size`` (m) centred at ``xyz`` (m), rotated by ``rpy`` (rad)."""

    size: Vec3
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)

    def principal_inertia(self, mass: float) -> Vec3:
        """(Ixx, Iyy, Izz) of a solid box about its centre, kg·m²."""
        a, b, c = self.size
        return (mass * (b * b + c * c) / 12.0, mass * (a * a + c * c) / 12.0, mass * (a * a + b * b) / 12.0)

    def xml(self) -> str:
        return f'<box size="{_f(self.size)}"/>'


@dataclass(frozen=True)
class Cylinder:
    """A solid cylinder of ``radius`` and ``length`` (m) along its local z, centred at ``xyz``."""

    radius: float
    length: float
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)

    def principal_inertia(self, mass: float) -> Vec3:
        """(Ixx, Iyy, Izz) of a solid cylinder about its centre (axis z), kg·m²."""
        r, h = self.radius, self.length
        ixx = mass * (3.0 * r * r + h * h) / 12.0
        return (ixx, ixx, mass * r * r / 2.0)

    def xml(self) -> str:
        return f'<cylinder radius="{_g(self.radius)}" length="{_g(self.length)}"/>'


Solid = Box | Cylinder


@dataclass(frozen=True)
class LinkSpec:
    """A link: its name, mass (kg) and solids (visual = collision). A link without
    solids is a pure frame (flange, tcp); it gets a tiny mass so parsers accept it."""

    name: str
    mass: float = 0.0
    solids: tuple[Solid, ...] = ()
    material: str = "grey"


@dataclass(frozen=True)
class JointSpec:
    """A joint from ``parent`` to ``child``.

    ``kind`` is ``revolute``, ``prismatic`` or ``fixed``; ``xyz`` (m) / ``rpy`` (rad) place
    the child frame in the parent's at joint value 0; ``axis`` is a unit vector in the
    child frame; ``lower``/``upper`` are rad (m), ``velocity`` rad/s (m/s), ``effort`` N·m (N).
    """

    name: str
    kind: Literal["revolute", "prismatic", "fixed"]
    parent: str
    child: str
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)
    axis: Vec3 = (0.0, 0.0, 1.0)
    lower: float = 0.0
    upper: float = 0.0
    velocity: float = 1.0
    effort: float = 100.0


@dataclass
class RobotSpec:
    """A whole robot: name, links, joints (URDF order), material colours (r, g, b, a)."""

    name: str
    links: list[LinkSpec] = field(default_factory=list)
    joints: list[JointSpec] = field(default_factory=list)
    materials: dict[str, tuple[float, float, float, float]] = field(
        default_factory=lambda: {"grey": (0.6, 0.6, 0.62, 1.0)}
    )


def _g(x: float) -> str:
    """A float as the shortest text that reads back exactly (repr), '-0' normalised."""
    x = float(x)
    if x == 0.0:
        return "0"
    s = repr(x)
    return s[:-2] if s.endswith(".0") else s


def _f(v) -> str:
    return " ".join(_g(float(x)) for x in v)


def _inertia_xml(link: LinkSpec) -> str:
    """The link's inertial block: mass and the inertia of its solids about the link's
    centre of mass (parallel-axis theorem, masses shared by volume)."""
    mass = link.mass if link.mass > 0 else 1e-3
    if not link.solids:
        i = 1e-6
        return (f'    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{_g(mass)}"/>'
                f'<inertia ixx="{_g(i)}" ixy="0" ixz="0" iyy="{_g(i)}" iyz="0" izz="{_g(i)}"/></inertial>\n')
    vols = [_volume(s) for s in link.solids]
    vt = sum(vols)
    masses = [mass * v / vt for v in vols]
    com = tuple(sum(m * s.xyz[k] for m, s in zip(masses, link.solids)) / mass for k in range(3))
    ixx = iyy = izz = ixy = ixz = iyz = 0.0
    for m, s in zip(masses, link.solids):
        local = s.principal_inertia(m)
        r = _rot_rpy(s.rpy)
        # R diag(local) R^T
        i_rot = [[sum(r[a][k] * local[k] * r[b][k] for k in range(3)) for b in range(3)] for a in range(3)]
        d = [s.xyz[k] - com[k] for k in range(3)]
        dd = d[0] ** 2 + d[1] ** 2 + d[2] ** 2
        ixx += i_rot[0][0] + m * (dd - d[0] * d[0])
        iyy += i_rot[1][1] + m * (dd - d[1] * d[1])
        izz += i_rot[2][2] + m * (dd - d[2] * d[2])
        ixy += i_rot[0][1] - m * d[0] * d[1]
        ixz += i_rot[0][2] - m * d[0] * d[2]
        iyz += i_rot[1][2] - m * d[1] * d[2]
    return (f'    <inertial><origin xyz="{_f(com)}" rpy="0 0 0"/><mass value="{_g(mass)}"/>'
            f'<inertia ixx="{_g(ixx)}" ixy="{_g(ixy)}" ixz="{_g(ixz)}" iyy="{_g(iyy)}" iyz="{_g(iyz)}" '
            f'izz="{_g(izz)}"/></inertial>\n')


def _volume(s: Solid) -> float:
    if isinstance(s, Box):
        return s.size[0] * s.size[1] * s.size[2]
    return math.pi * s.radius ** 2 * s.length


def _rot_rpy(rpy: Vec3) -> list[list[float]]:
    """URDF rpy (fixed X-Y-Z): R = Rz(y) Ry(p) Rx(r)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]


def urdf_from_spec(spec: RobotSpec) -> str:
    """The URDF XML text of ``spec`` (deterministic: same spec, same bytes)."""
    out = ['<?xml version="1.0"?>\n', f"<robot name={quoteattr(spec.name)}>\n"]
    for mname, rgba in spec.materials.items():
        out.append(f'  <material name={quoteattr(mname)}><color rgba="{_f(rgba)}"/></material>\n')
    for link in spec.links:
        out.append(f"  <link name={quoteattr(link.name)}>\n")
        out.append(_inertia_xml(link))
        for s in link.solids:
            origin = f'<origin xyz="{_f(s.xyz)}" rpy="{_f(s.rpy)}"/>'
            out.append(f"    <visual>{origin}<geometry>{s.xml()}</geometry>"
                       f"<material name={quoteattr(link.material)}/></visual>\n")
            out.append(f"    <collision>{origin}<geometry>{s.xml()}</geometry></collision>\n")
        out.append("  </link>\n")
    for j in spec.joints:
        out.append(f"  <joint name={quoteattr(j.name)} type={quoteattr(j.kind)}>\n")
        out.append(f'    <parent link={quoteattr(j.parent)}/><child link={quoteattr(j.child)}/>\n')
        out.append(f'    <origin xyz="{_f(j.xyz)}" rpy="{_f(j.rpy)}"/>\n')
        if j.kind != "fixed":
            out.append(f'    <axis xyz="{_f(j.axis)}"/>\n')
            out.append(f'    <limit lower="{_g(j.lower)}" upper="{_g(j.upper)}" '
                       f'velocity="{_g(j.velocity)}" effort="{_g(j.effort)}"/>\n')
        out.append("  </joint>\n")
    out.append("</robot>\n")
    return "".join(out)


def cylinder_between(p0: Vec3, p1: Vec3, radius: float) -> Cylinder:
    """A cylinder of ``radius`` (m) whose axis runs from ``p0`` to ``p1`` (m, link frame)."""
    d = [p1[k] - p0[k] for k in range(3)]
    length = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    if length <= 0.0:
        raise ValueError("cylinder_between needs two distinct points")
    mid = tuple((p0[k] + p1[k]) / 2.0 for k in range(3))
    ux, uy, uz = (c / length for c in d)
    # rotate local z onto u: rpy with roll about x then pitch about y (yaw free)
    pitch = math.atan2(math.hypot(ux, uy), uz)
    yaw = math.atan2(uy, ux) if math.hypot(ux, uy) > 1e-12 else 0.0
    # R = Rz(yaw) Ry(pitch) maps z to (cos(yaw) sin(pitch), sin(yaw) sin(pitch), cos(pitch))
    return Cylinder(radius, length, mid, (0.0, pitch, yaw))  # type: ignore[arg-type]
