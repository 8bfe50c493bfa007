"""Triangle meshes (trimesh, metres) for what the scene shows: robot links from the URDF
visual geometry, the torch capsules, plates in {W}, seams as thin tubes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from olp_core.collision.robot_instance import TORCH_NECK, TORCH_TIP, RobotInstance
from olp_core.collision.shapes import world_vertices_m

PLATE_RGB = (0.62, 0.66, 0.72)
TORCH_RGB = (0.85, 0.45, 0.1)
SEAM_RGB = {
    "horizontal_line": (0.9, 0.1, 0.1),
    "horizontal_curve": (0.95, 0.5, 0.0),
    "vertical_line": (0.1, 0.35, 0.95),
    "scallop": (0.6, 0.1, 0.8),
    "hole": (0.1, 0.7, 0.2),
    "spot": (0.0, 0.0, 0.0),
}


@dataclass
class Part:
    """A named mesh with a colour: ``mesh`` vertices in metres (frame said by the caller)."""

    name: str
    mesh: trimesh.Trimesh
    rgb: tuple[float, float, float]


def trimesh_from_coal(shape) -> trimesh.Trimesh | None:
    """A triangle mesh (m, centred, axis Z) of a coal primitive; None for other shapes."""
    kind = type(shape).__name__
    if kind == "Box":
        return trimesh.creation.box(extents=2.0 * np.asarray(shape.halfSide, float))
    if kind == "Cylinder":
        return trimesh.creation.cylinder(radius=float(shape.radius), height=2.0 * float(shape.halfLength), sections=24)
    if kind == "Capsule":
        return trimesh.creation.capsule(height=2.0 * float(shape.halfLength), radius=float(shape.radius),
                                        count=[12, 12])
    if kind == "Sphere":
        return trimesh.creation.icosphere(subdivisions=2, radius=float(shape.radius))
    if kind == "Cone":
        m = trimesh.creation.cone(radius=float(shape.radius), height=2.0 * float(shape.halfLength), sections=24)
        m.apply_translation([0.0, 0.0, -float(shape.halfLength)])
        return m
    return None


def link_parts(inst: RobotInstance) -> tuple[dict[int, list[Part]], list[str]]:
    """Visual meshes per link, in the link's frame (m).

    Returns
    -------
    parts : dict of int to list of Part
        Index into ``inst.links`` → that link's meshes (URDF visuals; the torch capsules
        of the collision model go to the flange link).
    skipped : list of str
        Visual geometries that are not primitives (meshes from files are not loaded).
    """
    frame_to_link = {ln.frame_id: i for i, ln in enumerate(inst.links)}
    out: dict[int, list[Part]] = {}
    skipped: list[str] = []
    frames = inst.pin_model.frames
    sources = [(go, False) for go in inst.visual_model.geometryObjects]
    sources += [(go, True) for go in inst.collision_model.geometryObjects if go.name in (TORCH_NECK, TORCH_TIP)]
    for go, torch in sources:
        mesh = trimesh_from_coal(go.geometry)
        if mesh is None:
            skipped.append(go.name)
            continue
        link = frame_to_link.get(go.parentFrame)
        if link is None:  # geometry on a non-BODY frame: attach to its joint's body
            link = next(i for i, ln in enumerate(inst.links) if frames[ln.frame_id].parentJoint == go.parentJoint)
        link_from_joint = np.linalg.inv(frames[inst.links[link].frame_id].placement.homogeneous)
        mesh.apply_transform(link_from_joint @ go.placement.homogeneous)
        rgb = TORCH_RGB if torch else tuple(float(c) for c in np.asarray(go.meshColor)[:3])
        out.setdefault(link, []).append(Part(go.name, mesh, rgb))  # type: ignore[arg-type]
    return out, skipped


def plate_parts(block, world_from_object: np.ndarray) -> list[Part]:
    """The block's plates as meshes in {W}, metres."""
    out = []
    for m in (block.geometry.meshes if block is not None else []):
        if not m.faces:
            continue
        v = world_vertices_m(m.vertices, world_from_object)
        out.append(Part(f"plate_{m.name}", trimesh.Trimesh(v, np.asarray(m.faces, int), process=False), PLATE_RGB))
    return out


def seam_polyline_m(seam) -> np.ndarray:
    """The seam's weld path through its teaching points in {W}, metres, shape (n, 3).

    A one-point seam (a spot) becomes a 10 mm stub from the point back along the torch.
    """
    pts = np.array([tp.position for tp in seam.points], float) / 1000.0
    if len(pts) == 1:
        pts = np.vstack([pts[0] - np.asarray(seam.torch, float) * 0.010, pts[0]])
    return pts


def tube_along(points_m: np.ndarray, radius_m: float) -> trimesh.Trimesh | None:
    """A thin tube (cylinders joined end to end) along a polyline, metres."""
    pieces = []
    for a, b in zip(points_m[:-1], points_m[1:]):
        if np.linalg.norm(b - a) < 1e-9:
            continue
        pieces.append(trimesh.creation.cylinder(radius=radius_m, segment=np.array([a, b]), sections=8))
    return trimesh.util.concatenate(pieces) if pieces else None


def robot_parts_at(inst: RobotInstance, q: np.ndarray, parts: dict[int, list[Part]]) -> list[Part]:
    """The robot's meshes placed in {W} at configuration ``q`` (rad / m), metres."""
    poses = inst.world_link_poses(q)
    out = []
    for i, plist in sorted(parts.items()):
        for p in plist:
            m = p.mesh.copy()
            m.apply_transform(poses[i])
            out.append(Part(f"{inst.name}_{inst.links[i].name}_{p.name}", m, p.rgb))
    return out
