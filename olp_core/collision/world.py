"""The collision world: the block's plates and the cell's robots as python-fcl objects.

Units: FCL works in metres ({W}); block meshes arrive in mm in {O} and are mapped to
{W} with the cell's placement, then divided by 1000. Joint values at this surface are
degrees / mm in the URDF convention (as in a Trajectory); results are in mm.

What is checked
---------------
- **robot–block** (reason ``collision``): every collision geometry of the robot (URDF
  links and the torch) against every plate.
- **torch-tip allowance**: the torch's last ``tip_length_mm`` (the ``torch_tip``
  capsule: the bare wire between the nozzle and the TCP, see
  :mod:`olp_core.collision.robot_instance`) may touch plates *at the seam*: when the
  caller says the torch is at the seam (``at_seam=True``: a weld teaching point, or a
  trajectory sample with the arc on) **and** the TCP lies within
  ``tip_tolerance_mm`` of a plate surface. Such contacts are returned with
  ``accepted=True`` and never reported. Anywhere else a tip contact is a collision.
- **self-collision** (reason ``self_collision``) between the robot's own geometries,
  except the allowed pairs: (1) geometries on the same rigid body (same Pinocchio
  joint), (2) adjacent bodies: one body's joint is the nearest geometry-carrying
  ancestor of the other's (parent/child in the URDF tree once links without geometry are
  skipped), (3) with ``ignore_home_contacts`` (default), pairs already touching at the
  model's home configuration (bounding shapes that overlap by design, as MoveIt's
  "default" collisions), (4) ``allowed_pairs`` given by the user. The allowed pairs are
  listed by :meth:`CollisionWorld.allowed_self_pairs`.
- **robot–robot** (reason ``robot_collision``): every geometry of one robot against
  every geometry of another, for robots checked together (robots on a shared gantry,
  or any robots passed together in ``others``), except pairs of geometries that are
  both fixed to {W} (Pinocchio joint 0: robot feet, or the gantry bridge that each
  gantry-robot model carries): they never move, so they are a matter of cell layout.

Broad phase: a python-fcl ``DynamicAABBTreeCollisionManager`` per robot and one for
the plates; narrow phase: ``fcl.collide`` / ``fcl.distance``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from olp_core.collision.clearance import Clearances, geometry_clearances_m
from olp_core.collision.robot_instance import (
    TORCH_NECK,
    TORCH_NOZZLE,
    TORCH_TIP,
    RobotInstance,
    robot_instance_from_model,
    world_from_mount,
    world_from_object,
)
from olp_core.collision.shapes import fcl_bvh_from_mesh, fcl_geometry_from_coal, fcl_transform, world_vertices_m
from olp_core.stages import PointIssue

if TYPE_CHECKING:
    from olp_core.domain.block import Block
    from olp_core.domain.cell import Placement

REASONS = {"block": "collision", "self": "self_collision", "robot": "robot_collision"}
"""PointIssue.reason per contact kind."""


class CollisionOptions(BaseModel):
    """Collision settings (mm). Embeddable in a checker's ``Options``."""

    model_config = ConfigDict(extra="forbid")

    torch_radius_mm: float = Field(default=12.0, gt=0, description="radius of the torch neck capsule")
    tip_radius_mm: float = Field(default=1.0, gt=0, description="radius of the torch tip capsule (the bare wire)")
    tip_length_mm: float = Field(default=15.0, ge=0, description="length of the torch tip (wire stick-out, "
                                 "contact tip to work) allowed to touch at the seam")
    nozzle_radius_mm: float = Field(default=9.0, gt=0, description="radius of the gas nozzle capsule")
    nozzle_length_mm: float = Field(default=60.0, ge=0, description="length of the gas nozzle")
    tip_tolerance_mm: float = Field(default=2.0, ge=0,
                                    description="the tip allowance holds while the TCP is this close to a plate")
    self_collision: bool = True
    robot_robot: bool = True
    ignore_home_contacts: bool = True
    allowed_pairs: list[tuple[str, str]] = Field(
        default_factory=list, description="extra self-collision pairs to ignore, link names, e.g. [link1, link3]")
    clearance_mm: Clearances = Field(
        default_factory=Clearances, description="minimum clearances per body, mm (olp_core.collision.clearance); "
        "0 for contacts only")


@dataclass(frozen=True)
class Contact:
    """One touching pair: ``kind`` is ``block``, ``self`` or ``robot``; ``a`` and ``b``
    name the objects (``R1/link3``, ``R1/torch_tip``, ``plate P12``); ``accepted`` marks
    a torch-tip contact covered by the allowance."""

    kind: str
    a: str
    b: str
    accepted: bool = False


@dataclass(frozen=True)
class Clearance:
    """The smallest distance between a robot and the plates, mm.

    ``distance_mm`` is 0 when they touch; ``point_a_mm``/``point_b_mm`` are the nearest
    points in {W} (mm) on ``a`` (the robot's geometry) and ``b`` (the plate).
    """

    distance_mm: float
    a: str
    b: str
    point_a_mm: tuple[float, float, float]
    point_b_mm: tuple[float, float, float]


@dataclass
class _RobotGeoms:
    inst: RobotInstance
    objects: list  # fcl.CollisionObject per geometry (collision_model order)
    labels: list[str]
    joints: list[int]
    tip: int | None
    body_manager: object
    by_geom: dict[int, int]
    allowed: set[tuple[int, int]] = field(default_factory=set)
    allowed_why: dict[tuple[int, int], str] = field(default_factory=dict)
    placed_q: np.ndarray | None = None
    clearances_m: dict[bool, np.ndarray] | None = None  # by "during a touch search"


def _unique(contacts: list[Contact]) -> list[Contact]:
    """Contacts with repeated (kind, a, b) removed (a link may carry several solids)."""
    seen: dict[tuple[str, str, str], Contact] = {}
    for c in contacts:
        seen.setdefault((c.kind, c.a, c.b), c)
    return list(seen.values())


_REQUEST: list = []


def _pairs_callback(o1, o2, sink) -> bool:
    """Broad-phase callback: narrow-phase test of one candidate pair; records the pair's
    geometry ids in ``sink`` and never stops the traversal."""
    import fcl

    if not _REQUEST:
        _REQUEST.append(fcl.CollisionRequest())
    res = fcl.CollisionResult()
    if fcl.collide(o1, o2, _REQUEST[0], res) and res.contacts:
        c = res.contacts[0]
        sink.append((id(c.o1), id(c.o2)))
    return False


class CollisionWorld:
    """Plates of one block and the robots of one cell, ready for collision queries.

    Parameters
    ----------
    block : Block or None
        The block; its ``geometry.meshes`` (mm, {O}) become one FCL object per plate.
    robots : sequence of RobotInstance
        The robots (already placed in {W}).
    placement : Placement, optional
        {O} → {W} (seed 1 eq. 13); identity when None.
    options : CollisionOptions, optional
        Torch-tip allowance and self-collision rules.
    """

    def __init__(self, block: "Block | None", robots: Sequence[RobotInstance],
                 placement: "Placement | None" = None, options: CollisionOptions | None = None) -> None:
        import fcl

        self.options = options or CollisionOptions()
        self.world_from_object = world_from_object(placement)
        self.plate_names: list[str] = []
        self._plates: list = []
        self._plate_by_geom: dict[int, int] = {}
        self._plate_meshes_m: list[tuple[np.ndarray, np.ndarray]] = []
        self._plate_boxes = None
        for mesh in (block.geometry.meshes if block is not None else []):
            if not mesh.faces:
                continue
            verts, faces = world_vertices_m(mesh.vertices, self.world_from_object), np.asarray(mesh.faces)
            self._plate_meshes_m.append((verts, faces))
            bvh = fcl_bvh_from_mesh(verts, faces)
            self._plate_by_geom[id(bvh)] = len(self._plates)
            self._plates.append(fcl.CollisionObject(bvh, fcl.Transform()))
            self.plate_names.append(mesh.name)
        self._plate_manager = fcl.DynamicAABBTreeCollisionManager()
        if self._plates:
            self._plate_manager.registerObjects(self._plates)
        self._plate_manager.setup()
        self._robots: dict[str, _RobotGeoms] = {}
        for inst in robots:
            self._robots[inst.name] = self._robot_geoms(inst)

    # ------------------------------------------------------------------ construction

    @classmethod
    def for_cell(cls, block, cell, robot_model, options: CollisionOptions | None = None) -> "CollisionWorld":
        """The world of a run: ``block`` (plates in {O}) at ``cell.placement`` and the
        cell's robots, their models from ``robot_model(name)`` (e.g. ``ctx.robot_model``)."""
        opts = options or CollisionOptions()
        robots = [robot_instance_from_model(m.name, robot_model(m.model), world_from_mount(m),
                                            torch_radius_mm=opts.torch_radius_mm, tip_radius_mm=opts.tip_radius_mm,
                                            tip_length_mm=opts.tip_length_mm, nozzle_radius_mm=opts.nozzle_radius_mm,
                                            nozzle_length_mm=opts.nozzle_length_mm) for m in cell.robots]
        return cls(block, robots, cell.placement, opts)

    def _robot_geoms(self, inst: RobotInstance) -> _RobotGeoms:
        import fcl

        cm = inst.collision_model
        objects, labels, joints, by_geom, tip = [], [], [], {}, None
        for i, go in enumerate(cm.geometryObjects):
            geom = fcl_geometry_from_coal(go.geometry, f"robot {inst.name} geometry {go.name}")
            by_geom[id(geom)] = i
            objects.append(fcl.CollisionObject(geom, fcl.Transform()))
            link = go.name if go.name in (TORCH_NECK, TORCH_NOZZLE, TORCH_TIP) else \
                inst.pin_model.frames[go.parentFrame].name
            labels.append(f"{inst.name}/{link}")
            joints.append(int(go.parentJoint))
            if go.name == TORCH_TIP:
                tip = i
        manager = fcl.DynamicAABBTreeCollisionManager()
        body = [o for i, o in enumerate(objects) if i != tip]
        if body:
            manager.registerObjects(body)
        manager.setup()
        rg = _RobotGeoms(inst, objects, labels, joints, tip, manager, by_geom)
        self._allow_structural_pairs(rg)
        if self.options.ignore_home_contacts:
            self._place(rg, inst.home_q)
            for i, j in self._raw_self_pairs(rg):
                if (i, j) not in rg.allowed:
                    rg.allowed.add((i, j))
                    rg.allowed_why[(i, j)] = "touching at home"
        return rg

    def _allow_structural_pairs(self, rg: _RobotGeoms) -> None:
        parents = list(rg.inst.pin_model.parents)
        carrying = set(rg.joints)

        def geometric_parent(j: int) -> int | None:
            p = parents[j] if j > 0 else None
            while p is not None and p not in carrying:
                p = parents[p] if p > 0 else None
            return p

        user = {tuple(sorted(p)) for p in self.options.allowed_pairs}
        n = len(rg.objects)
        for i in range(n):
            for j in range(i + 1, n):
                ji, jj = rg.joints[i], rg.joints[j]
                why = None
                if ji == jj:
                    why = "same body"
                elif geometric_parent(ji) == jj or geometric_parent(jj) == ji:
                    why = "adjacent links"
                elif tuple(sorted((rg.labels[i].split("/", 1)[1], rg.labels[j].split("/", 1)[1]))) in user:
                    why = "allowed by the user"
                if why:
                    rg.allowed.add((i, j))
                    rg.allowed_why[(i, j)] = why

    # ------------------------------------------------------------------ placement

    def robot(self, name: str) -> RobotInstance:
        """The robot instance named ``name``."""
        return self._robots[name].inst

    @property
    def robot_names(self) -> list[str]:
        return list(self._robots)

    @property
    def plate_boxes(self):
        """The plates' and their triangles' axis-aligned boxes in {W}, metres
        (:class:`~olp_core.collision.bounds.PlateBoxes`), in the order of ``plate_names``."""
        if self._plate_boxes is None:
            from olp_core.collision.bounds import PlateBoxes

            self._plate_boxes = PlateBoxes(self._plate_meshes_m)
        return self._plate_boxes

    def _place(self, rg: _RobotGeoms, q: np.ndarray) -> None:
        rg.inst.update_collision_placements(q)
        w = rg.inst.world_from_root
        for obj, m in zip(rg.objects, rg.inst.collision_data.oMg):
            obj.setTransform(fcl_transform(w @ m.homogeneous))
        rg.body_manager.update()
        rg.placed_q = q

    def place(self, robot: str, values: Sequence[float], joint_names: Sequence[str] | None = None) -> np.ndarray:
        """Move ``robot`` to joint ``values`` (deg / mm, URDF convention); returns the
        Pinocchio configuration (rad / m)."""
        rg = self._robots[robot]
        q = rg.inst.q_from_values(values, joint_names)
        self._place(rg, q)
        return q

    # ------------------------------------------------------------------ queries

    def _raw_self_pairs(self, rg: _RobotGeoms) -> list[tuple[int, int]]:
        """Index pairs (i < j) of the robot's geometries that touch, allowed or not."""
        sink: list[tuple[int, int]] = []
        rg.body_manager.collide(sink, _pairs_callback)
        if rg.tip is not None:
            rg.body_manager.collide(rg.objects[rg.tip], sink, _pairs_callback)
        pairs = set()
        for a, b in sink:
            ia, ib = rg.by_geom.get(a), rg.by_geom.get(b)
            if ia is not None and ib is not None and ia != ib:
                pairs.add((min(ia, ib), max(ia, ib)))
        return sorted(pairs)

    def self_contacts(self, robot: str) -> list[Contact]:
        """Self-collisions of ``robot`` at its last placement (allowed pairs excluded)."""
        rg = self._robots[robot]
        return _unique([Contact("self", rg.labels[i], rg.labels[j]) for i, j in self._raw_self_pairs(rg)
                        if (i, j) not in rg.allowed])

    def block_contacts(self, robot: str, at_seam: bool = False) -> list[Contact]:
        """Contacts of ``robot`` (at its last placement) with the plates."""
        rg = self._robots[robot]
        if not self._plates:
            return []
        sink: list[tuple[int, int]] = []
        rg.body_manager.collide(self._plate_manager, sink, _pairs_callback)
        hits: set[tuple[int, int]] = set()
        for a, b in sink:
            if a in rg.by_geom and b in self._plate_by_geom:
                hits.add((rg.by_geom[a], self._plate_by_geom[b]))
            elif b in rg.by_geom and a in self._plate_by_geom:
                hits.add((rg.by_geom[b], self._plate_by_geom[a]))
        tip_hits: list[int] = []
        if rg.tip is not None:
            sink = []
            self._plate_manager.collide(rg.objects[rg.tip], sink, _pairs_callback)
            tip_hits = sorted({self._plate_by_geom[g] for pair in sink for g in pair if g in self._plate_by_geom})
        out = [Contact("block", rg.labels[i], f"plate {self.plate_names[p]}") for i, p in sorted(hits)]
        if tip_hits:
            accepted = at_seam and self.tcp_plate_distance_mm(robot) <= self.options.tip_tolerance_mm
            out += [Contact("block", rg.labels[rg.tip], f"plate {self.plate_names[p]}", accepted) for p in tip_hits]
        return _unique(out)

    def robot_contacts(self, a: str, b: str) -> list[Contact]:
        """Contacts between robots ``a`` and ``b`` at their last placements."""
        import fcl

        ra, rb = self._robots[a], self._robots[b]
        sink: list[tuple[int, int]] = []
        ra.body_manager.collide(rb.body_manager, sink, _pairs_callback)
        if ra.tip is not None:
            rb.body_manager.collide(ra.objects[ra.tip], sink, _pairs_callback)
        if rb.tip is not None:
            ra.body_manager.collide(rb.objects[rb.tip], sink, _pairs_callback)
        out = set()
        for g1, g2 in sink:
            if g1 in rb.by_geom and g2 in ra.by_geom:
                g1, g2 = g2, g1
            if g1 in ra.by_geom and g2 in rb.by_geom:
                i, j = ra.by_geom[g1], rb.by_geom[g2]
                if ra.joints[i] != 0 or rb.joints[j] != 0:  # both fixed to {W}: layout, not motion
                    out.add((i, j))
        if ra.tip is not None and rb.tip is not None and fcl.collide(
                ra.objects[ra.tip], rb.objects[rb.tip], fcl.CollisionRequest(), fcl.CollisionResult()):
            out.add((ra.tip, rb.tip))
        return _unique([Contact("robot", ra.labels[i], rb.labels[j]) for i, j in sorted(out)])

    def tcp_plate_distance_mm(self, robot: str) -> float:
        """Distance (mm) from the TCP point of ``robot`` (last placement) to the nearest
        plate surface; ``inf`` without plates."""
        if not self._plates:
            return float("inf")
        rg = self._robots[robot]
        return self._point_plate_distance_mm(rg.inst.world_tcp(rg.placed_q))

    def tcp_plate_distance_at_mm(self, robot: str, values: Sequence[float],
                                 joint_names: Sequence[str] | None = None) -> float:
        """:meth:`tcp_plate_distance_mm` with ``robot`` at joint ``values`` (deg / mm, URDF
        convention), without placing its collision geometry (the same TCP, the same query)."""
        if not self._plates:
            return float("inf")
        inst = self._robots[robot].inst
        return self._point_plate_distance_mm(inst.world_tcp(inst.q_from_values(values, joint_names)))

    def _point_plate_distance_mm(self, tcp: np.ndarray) -> float:
        """Distance (mm) from the origin of pose ``tcp`` ({W}, metres) to the nearest plate surface."""
        import fcl

        probe = fcl.CollisionObject(fcl.Sphere(1e-9), fcl_transform(tcp))
        data = fcl.DistanceData(fcl.DistanceRequest())
        self._plate_manager.distance(probe, data, fcl.defaultDistanceCallback)
        return max(0.0, float(data.result.min_distance)) * 1000.0

    def contacts_at(self, robot: str, values: Sequence[float], joint_names: Sequence[str] | None = None, *,
                    at_seam: bool = False, others: Mapping[str, Sequence[float]] | None = None) -> list[Contact]:
        """All contacts of ``robot`` at joint ``values`` (deg / mm): with the plates, with
        itself, and with each robot of ``others`` (name → its joint values, in its
        model's joint order). Accepted torch-tip contacts are included, flagged."""
        self.place(robot, values, joint_names)
        out = self.block_contacts(robot, at_seam)
        if self.options.self_collision:
            out += self.self_contacts(robot)
        if self.options.robot_robot and others:
            for other, ov in others.items():
                if other == robot:
                    continue
                self.place(other, ov)
                out += self.robot_contacts(robot, other)
        return out

    def issues_at(self, robot: str, values: Sequence[float], joint_names: Sequence[str] | None = None, *,
                  at_seam: bool = False, seam: str | None = None, point: str | None = None,
                  others: Mapping[str, Sequence[float]] | None = None) -> list[PointIssue]:
        """The collisions of ``robot`` at joint ``values`` as report items (one per
        touching pair; accepted torch-tip contacts left out)."""
        return [PointIssue(seam=seam, point=point, reason=REASONS[c.kind], detail=f"{c.a} touches {c.b}")
                for c in self.contacts_at(robot, values, joint_names, at_seam=at_seam, others=others)
                if not c.accepted]

    def clearance(self, robot: str, values: Sequence[float] | None = None,
                  joint_names: Sequence[str] | None = None, include_tip: bool = False) -> Clearance | None:
        """Smallest distance between ``robot`` (at ``values``, or its last placement) and
        the plates, mm; the torch tip is left out unless ``include_tip``. None without
        plates."""
        import fcl

        if not self._plates:
            return None
        rg = self._robots[robot]
        if values is not None:
            self.place(robot, values, joint_names)
        best = None
        for i, obj in enumerate(rg.objects):
            if i == rg.tip and not include_tip:
                continue
            data = fcl.DistanceData(fcl.DistanceRequest(enable_nearest_points=True))
            self._plate_manager.distance(obj, data, fcl.defaultDistanceCallback)
            res = data.result
            d = float(res.min_distance)
            if best is None or d < best[0]:
                plate = self._plate_by_geom.get(id(res.o1), self._plate_by_geom.get(id(res.o2)))
                pts = [np.asarray(p, float) for p in res.nearest_points]
                if id(res.o1) in self._plate_by_geom:
                    pts = pts[::-1]
                best = (d, i, plate, pts)
        assert best is not None
        d, i, plate, pts = best
        name = self.plate_names[plate] if plate is not None else "?"
        return Clearance(max(d, 0.0) * 1000.0, rg.labels[i], f"plate {name}",
                         tuple(map(float, pts[0] * 1000.0)), tuple(map(float, pts[1] * 1000.0)))  # type: ignore[arg-type]

    def geometry_clearances_m(self, robot: str, sensing: bool = False) -> np.ndarray:
        """The required clearance to the plates (m) of each geometry of ``robot``
        (collision-model order), from ``options.clearance_mm``; ``sensing``: during a
        touch search."""
        rg = self._robots[robot]
        if rg.clearances_m is None:
            o = self.options
            reach = o.tip_length_mm + o.nozzle_length_mm + o.nozzle_radius_mm
            rg.clearances_m = {s: geometry_clearances_m(rg.inst, rg.labels, rg.joints, o.clearance_mm, reach, s)
                               for s in (False, True)}
        return rg.clearances_m[bool(sensing)]

    def allowed_self_pairs(self, robot: str) -> list[tuple[str, str, str]]:
        """The self-collision pairs not checked for ``robot``: (a, b, why)."""
        rg = self._robots[robot]
        seen: dict[tuple[str, str], str] = {}
        for i, j in sorted(rg.allowed):
            seen.setdefault((rg.labels[i], rg.labels[j]), rg.allowed_why[(i, j)])
        return [(a, b, why) for (a, b), why in seen.items()]
