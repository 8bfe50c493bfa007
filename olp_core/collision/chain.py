"""A robot's collision geometry as plain arrays, posed by a compiled forward kinematics.

The collision sweep (:mod:`olp_core.check.sweep`) needs the pose of every collision
geometry at many samples; going through Pinocchio and python-fcl for each costs about
100 µs. :class:`GeometryChain` holds the same kinematic tree as numpy arrays (joint
placements, axes, which trajectory column drives each joint, the home value of the
others) and :meth:`GeometryChain.poses` evaluates it with numba in about a microsecond.

The poses agree with Pinocchio's ``updateGeometryPlacements`` to rounding (about 1e-15 m);
they feed only the lower bounds of :mod:`olp_core.collision.bounds`, which keep a safety
band far above that. Exact fcl queries are still posed through Pinocchio.

Units: joint values as a trajectory gives them (degrees, mm; URDF convention); poses in
metres, {W}.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

from olp_core.errors import RobotModelError

if TYPE_CHECKING:
    from olp_core.collision.robot_instance import RobotInstance

REVOLUTE, PRISMATIC = 0, 1

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class GeometryChain:
    """The kinematic tree of one robot down to its collision geometries.

    Attributes (``nj`` Pinocchio joints, index 0 the universe; ``G`` geometries)
    ----------
    parent : int64 (nj,)         parent joint.
    placement : float (nj, 4, 4) joint placement in its parent (Pinocchio ``jointPlacements``).
    kind : int64 (nj,)           :data:`REVOLUTE` or :data:`PRISMATIC` (ignored for joint 0).
    axis : float (nj, 3)         unit axis in the joint frame.
    column : int64 (nj,)         column of the trajectory's values driving the joint, -1: at home.
    scale : float (nj,)          factor from that column's unit (deg, mm) to rad / m.
    home : float (nj,)           the joint's home value (rad / m), used when ``column`` is -1.
    world : float (4, 4)         {W} from the URDF root (the robot's mount).
    geom_joint : int64 (G,)      joint carrying each geometry.
    geom_placement : float (G, 4, 4) geometry frame in its joint frame.
    """

    parent: np.ndarray
    placement: np.ndarray
    kind: np.ndarray
    axis: np.ndarray
    column: np.ndarray
    scale: np.ndarray
    home: np.ndarray
    world: np.ndarray
    geom_joint: np.ndarray
    geom_placement: np.ndarray

    def poses(self, values: np.ndarray) -> np.ndarray:
        """World poses (G, 4, 4), metres, of the geometries at one row of joint ``values``
        (the trajectory's columns, deg / mm)."""
        out = np.empty((len(self.geom_joint), 4, 4))
        _poses(np.ascontiguousarray(values, float), self.parent, self.placement, self.kind, self.axis,
               self.column, self.scale, self.home, self.world, self.geom_joint, self.geom_placement, out)
        return out


def _joint_axis(joint_model) -> tuple[int, np.ndarray]:
    """(kind, unit axis) of a Pinocchio joint model; raises for joints the chain cannot pose."""
    sn = joint_model.shortname()
    tail = sn.removeprefix("JointModel")
    if tail in ("RX", "RY", "RZ", "RUBX", "RUBY", "RUBZ"):
        return REVOLUTE, np.array(_AXES[tail[-1]])
    if tail in ("PX", "PY", "PZ"):
        return PRISMATIC, np.array(_AXES[tail[-1]])
    if tail in ("RevoluteUnaligned", "RevoluteUnboundedUnaligned"):
        return REVOLUTE, np.asarray(joint_model.extract().axis, float)
    if tail == "PrismaticUnaligned":
        return PRISMATIC, np.asarray(joint_model.extract().axis, float)
    raise RobotModelError(f"joint type {sn} is not supported by the collision sweep's kinematics")


def geometry_chain(inst: "RobotInstance", joint_names: Sequence[str]) -> GeometryChain:
    """The :class:`GeometryChain` of ``inst`` driven by a trajectory whose columns are
    ``joint_names`` (other joints stay at the model's home).

    Raises
    ------
    RobotModelError
        A joint name the model does not have, or a joint type other than revolute /
        prismatic (fixed, aligned or unaligned, bounded or not).
    """
    pm = inst.pin_model
    nj = pm.njoints
    cols = {n: c for c, n in enumerate(joint_names)}
    for n in joint_names:
        if not pm.existJointName(n):
            raise RobotModelError(f"robot {inst.name}: model {inst.model.name} has no joint {n!r}")
    parent = np.zeros(nj, np.int64)
    placement = np.tile(np.eye(4), (nj, 1, 1))
    kind = np.zeros(nj, np.int64)
    axis = np.zeros((nj, 3))
    column = np.full(nj, -1, np.int64)
    scale = np.ones(nj)
    home = np.zeros(nj)
    q_home = inst.home_q
    for j in range(1, nj):
        jm = pm.joints[j]
        kind[j], axis[j] = _joint_axis(jm)
        parent[j] = pm.parents[j]
        placement[j] = pm.jointPlacements[j].homogeneous
        iq, nq = jm.idx_q, jm.nq
        home[j] = float(np.arctan2(q_home[iq + 1], q_home[iq])) if nq == 2 else float(q_home[iq])
        name = pm.names[j]
        if name in cols:
            column[j] = cols[name]
            scale[j] = 1e-3 if kind[j] == PRISMATIC else np.pi / 180.0
    gos = inst.collision_model.geometryObjects
    geom_joint = np.array([int(go.parentJoint) for go in gos], np.int64)
    geom_placement = np.array([go.placement.homogeneous for go in gos]).reshape(-1, 4, 4)
    return GeometryChain(parent, placement, kind, axis, column, scale, home,
                         np.asarray(inst.world_from_root, float), geom_joint, geom_placement)


def _jit(fn):
    from numba import njit

    return njit(cache=True, nogil=True)(fn)


def _mul_py(a, b, out):
    """out = a · b for homogeneous (4, 4) matrices whose last row is (0, 0, 0, 1)."""
    for r in range(3):
        a0, a1, a2, a3 = a[r, 0], a[r, 1], a[r, 2], a[r, 3]
        for c in range(4):
            out[r, c] = a0 * b[0, c] + a1 * b[1, c] + a2 * b[2, c]
        out[r, 3] += a3
    out[3, 0] = 0.0
    out[3, 1] = 0.0
    out[3, 2] = 0.0
    out[3, 3] = 1.0


_mul = _jit(_mul_py)


def _poses_py(values, parent, placement, kind, axis, column, scale, home, world, geom_joint, geom_placement, out):
    """World poses of the geometries (out, (G, 4, 4)) at one row of joint values."""
    nj = parent.shape[0]
    m = np.empty((nj, 4, 4))
    m[0] = world
    t = np.eye(4)
    tmp = np.empty((4, 4))
    for j in range(1, nj):
        x = home[j] if column[j] < 0 else values[column[j]] * scale[j]
        for a in range(4):
            for b in range(4):
                t[a, b] = 1.0 if a == b else 0.0
        ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
        if kind[j] == PRISMATIC:
            t[0, 3] = ax * x
            t[1, 3] = ay * x
            t[2, 3] = az * x
        else:  # Rodrigues
            c, s = np.cos(x), np.sin(x)
            v = 1.0 - c
            t[0, 0] = c + ax * ax * v
            t[0, 1] = ax * ay * v - az * s
            t[0, 2] = ax * az * v + ay * s
            t[1, 0] = ay * ax * v + az * s
            t[1, 1] = c + ay * ay * v
            t[1, 2] = ay * az * v - ax * s
            t[2, 0] = az * ax * v - ay * s
            t[2, 1] = az * ay * v + ax * s
            t[2, 2] = c + az * az * v
        _mul(m[parent[j]], placement[j], tmp)
        _mul(tmp, t, m[j])
    for g in range(geom_joint.shape[0]):
        _mul(m[geom_joint[g]], geom_placement[g], out[g])


_poses = _jit(_poses_py)
