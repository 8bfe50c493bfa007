"""The tool's clearance from the plates at a TCP pose, without the arm.

Everything a robot carries beyond its last moving joint (the wrist's last link, the
flange, the torch body, neck and nozzle, and the core's torch capsules) is fixed to the
TCP, so where it is follows from the TCP pose alone: no inverse kinematics, no arm. The
planner uses it to tell, before it simulates anything, whether a torch attitude can be
welded at all: a pose at which the nozzle is closer to a plate than its clearance fails
whatever the arm does.

:func:`tool_slack_mm` gives, per TCP pose, the smallest ``distance − required
clearance`` over those geometries (mm; negative: the clearance is violated there), with
the same geometry and the same clearances per body as the check stage's sweep
(:meth:`~olp_core.collision.world.CollisionWorld.geometry_clearances_m`). The bare wire
(``torch_tip``) is left out: it is meant to touch at the seam.

Units: TCP poses in {W}, positions in mm; results in mm.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

from olp_core.collision.shapes import fcl_transform

if TYPE_CHECKING:
    from olp_core.collision.world import CollisionWorld


def _coaxial(go, rel: np.ndarray) -> bool:
    """Whether a geometry looks (nearly) the same after any turn about the TCP's z axis: a
    sphere on that axis, or a cylinder, capsule or cone whose own axis is it, within
    :data:`COAXIAL_MM` and :data:`COAXIAL_DEG` (a URDF's rounded angles). The planner only
    uses this to skip attitudes early; every attitude it keeps is swept in full."""
    g = go.geometry
    kind = type(g).__name__
    on_axis = float(np.hypot(rel[0, 3], rel[1, 3])) <= COAXIAL_MM / 1000.0
    if kind == "Sphere":
        return on_axis
    if kind in ("Cylinder", "Capsule", "Cone"):
        return on_axis and abs(float(rel[2, 2])) >= float(np.cos(np.radians(COAXIAL_DEG)))
    return False


COAXIAL_MM = 1.0
"""How far a geometry's axis may pass from the TCP's z axis and still count as coaxial, mm."""
COAXIAL_DEG = 0.5
"""How far a geometry's axis may turn from the TCP's z axis and still count as coaxial, deg."""


def _tool_geometries(world: "CollisionWorld", robot: str, sensing: bool):
    """(fcl object, TCP-from-geometry placement, clearance m, label, coaxial) of every
    geometry fixed to the TCP, the wire tip left out."""
    rg = world._robots[robot]
    inst = rg.inst
    pm = inst.pin_model
    flange = inst.flange_frame
    last = int(pm.frames[flange].parentJoint)
    tcp_in_joint = pm.frames[flange].placement.homogeneous @ inst.tcp_in_flange
    joint_from_tcp = np.linalg.inv(tcp_in_joint)
    need = world.geometry_clearances_m(robot, sensing)
    out = []
    for i, go in enumerate(inst.collision_model.geometryObjects):
        if i == rg.tip or int(go.parentJoint) != last:
            continue
        rel = joint_from_tcp @ go.placement.homogeneous
        out.append((rg.objects[i], rel, float(need[i]), rg.labels[i], _coaxial(go, rel)))
    return out


def _slacks_at(world: "CollisionWorld", tcp_pose_mm: np.ndarray, geoms: list):
    """(slack mm, label, fcl distance result) of each of ``geoms`` with the TCP at
    ``tcp_pose_mm`` ({W}, translation mm)."""
    import fcl

    t = np.asarray(tcp_pose_mm, float).copy()
    t[:3, 3] = t[:3, 3] / 1000.0
    for obj, rel, need_m, label, _ in geoms:
        obj.setTransform(fcl_transform(t @ rel))
        data = fcl.DistanceData(fcl.DistanceRequest())
        world._plate_manager.distance(obj, data, fcl.defaultDistanceCallback)
        yield (float(data.result.min_distance) - need_m) * 1000.0, label, data.result


def _put_back(world: "CollisionWorld", robot: str) -> None:
    """The tool objects are shared with the world's queries: put them back where the robot was placed."""
    placed = world._robots[robot].placed_q
    if placed is not None:
        world._place(world._robots[robot], placed)


def tool_slack_mm(world: "CollisionWorld", robot: str, tcp_poses_mm: Sequence[np.ndarray], *,
                  sensing: bool = False, coaxial: bool | None = None) -> np.ndarray:
    """The tool's smallest ``distance − clearance`` to the plates at each TCP pose (mm).

    ``tcp_poses_mm``: homogeneous TCP poses in {W}, shape (4, 4) each, translation in mm.
    ``sensing``: the clearances of a touch search. ``coaxial``: True, only the geometries
    a turn about the TCP's z axis leaves where they are (the nozzle: its slack holds for
    every roll of the torch); False, only the others; None, all. ``inf`` per pose without
    plates. A geometry touching a plate counts its clearance and 1 m (fcl gives no depth)."""
    poses = [np.asarray(p, float) for p in tcp_poses_mm]
    if not world._plates:
        return np.full(len(poses), np.inf)
    geoms = [g for g in _tool_geometries(world, robot, sensing) if coaxial is None or g[4] == coaxial]
    out = np.array([min((sl for sl, _, _ in _slacks_at(world, pose, geoms)), default=np.inf) for pose in poses],
                   float)
    _put_back(world, robot)
    return out


def worst_tool_body(world: "CollisionWorld", robot: str, tcp_pose_mm: np.ndarray, *, sensing: bool = False
                    ) -> tuple[str, float, str]:
    """The tool geometry nearest its clearance at one TCP pose: (``robot/link``, slack mm,
    ``plate NAME``)."""
    best = ("", float("inf"), "")
    for sl, label, res in _slacks_at(world, tcp_pose_mm, _tool_geometries(world, robot, sensing)):
        if sl < best[1] - 1e-9:
            k = world._plate_by_geom.get(id(res.o1), world._plate_by_geom.get(id(res.o2)))
            best = (label, sl, f"plate {world.plate_names[k]}" if k is not None else "a plate")
    _put_back(world, robot)
    return best
