"""FCL collision geometry from Pinocchio (coal) shapes and from block meshes.

Everything here is in metres: the block's meshes (mm in {O}) are mapped to {W} and
divided by 1000 before they become FCL ``BVHModel`` s, the same unit Pinocchio's URDF
geometry uses.
"""

from __future__ import annotations

import numpy as np

from olp_core.errors import RobotModelError


def fcl_geometry_from_coal(shape, where: str = ""):
    """The python-fcl geometry equal to a coal primitive.

    Parameters
    ----------
    shape : coal.Box | coal.Cylinder | coal.Capsule | coal.Sphere | coal.Cone
        A shape of a Pinocchio ``GeometryObject`` (metres; centred on its frame, axis Z).
    where : str
        Names the geometry in error messages.

    Returns
    -------
    fcl.CollisionGeometry
        ``fcl.Box`` (full side lengths), ``fcl.Cylinder``/``fcl.Capsule``/``fcl.Cone``
        (radius, full length) or ``fcl.Sphere``; same frame convention as coal.

    Raises
    ------
    RobotModelError
        For shapes other than these primitives (meshes are not supported for links).
    """
    import fcl

    kind = type(shape).__name__
    if kind == "Box":
        return fcl.Box(*(2.0 * np.asarray(shape.halfSide, float)))
    if kind == "Cylinder":
        return fcl.Cylinder(float(shape.radius), 2.0 * float(shape.halfLength))
    if kind == "Capsule":
        return fcl.Capsule(float(shape.radius), 2.0 * float(shape.halfLength))
    if kind == "Sphere":
        return fcl.Sphere(float(shape.radius))
    if kind == "Cone":
        return fcl.Cone(float(shape.radius), 2.0 * float(shape.halfLength))
    raise RobotModelError(f"{where}: collision shape {kind} is not supported (use box, cylinder, sphere)")


def bounding_radius_m(shape) -> float:
    """Radius (m) of a sphere around a coal primitive's centre that holds the whole shape."""
    kind = type(shape).__name__
    if kind == "Box":
        return float(np.linalg.norm(shape.halfSide))
    if kind in ("Cylinder", "Cone"):
        return float(np.hypot(shape.radius, shape.halfLength))
    if kind == "Capsule":
        return float(shape.radius + shape.halfLength)
    if kind == "Sphere":
        return float(shape.radius)
    return float("inf")


def fcl_bvh_from_mesh(vertices_m: np.ndarray, faces: np.ndarray):
    """An FCL triangle-soup ``BVHModel`` (OBBRSS).

    Parameters
    ----------
    vertices_m : ndarray, shape (n, 3)
        Vertices in metres.
    faces : ndarray of int, shape (m, 3)
        Triangles indexing ``vertices_m``.
    """
    import fcl

    bvh = fcl.BVHModel()
    bvh.beginModel(len(vertices_m), len(faces))
    bvh.addSubModel(np.ascontiguousarray(vertices_m, float), np.ascontiguousarray(faces, np.int32))
    bvh.endModel()
    return bvh


def fcl_transform(matrix: np.ndarray):
    """``fcl.Transform`` from a homogeneous matrix, shape (4, 4), metres."""
    import fcl

    return fcl.Transform(np.ascontiguousarray(matrix[:3, :3]), np.ascontiguousarray(matrix[:3, 3]))


def world_vertices_m(vertices_mm, world_from_object: np.ndarray) -> np.ndarray:
    """Mesh vertices from {O} in mm to {W} in metres, shape (n, 3)."""
    v = np.asarray(vertices_mm, float).reshape(-1, 3) / 1000.0
    return v @ world_from_object[:3, :3].T + world_from_object[:3, 3]
