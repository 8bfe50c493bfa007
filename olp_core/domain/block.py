"""The block as a CAD interface delivers it: joints, welds, segments, plates.

All positions are in the block's object frame {O} (seed 1, Fig. 4), in millimetres.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, computed_field, model_serializer, model_validator

from olp_core.domain.cell import Placement

Vec3 = tuple[float, float, float]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=False, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _drop_computed(cls, data):
        """Computed fields are written to JSON for readers of the artifacts; loading
        the JSON back ignores them (they are recomputed)."""
        if isinstance(data, dict) and cls.model_computed_fields:
            data = {k: v for k, v in data.items() if k not in cls.model_computed_fields}
        return data


class Segment(_Model):
    """One piece of a weld path in {O}, mm.

    A straight segment has ``mid = None`` (TRIBON writes ``0,0,0``); a circular arc
    passes through ``start``, ``mid`` and ``end`` in that order.
    """

    start: Vec3
    mid: Vec3 | None = None
    end: Vec3

    @computed_field  # type: ignore[prop-decorator]
    @property
    def kind(self) -> Literal["line", "arc"]:
        return "line" if self.mid is None else "arc"

    def length_mm(self) -> float:
        """Path length in mm: the chord for a line, the arc length for an arc."""
        if self.mid is None:
            import math

            return math.dist(self.start, self.end)
        from olp_core.geometry.arcs import arc_through_points

        return arc_through_points(self.start, self.mid, self.end).length_mm


class WeldingConditions(_Model):
    """Welding conditions of one pass: current in A, voltage in V, travel speed in mm/s,
    wire feed in m/min, weaving amplitude in mm (0 = none)."""

    current_a: float = Field(gt=0)
    voltage_v: float = Field(gt=0)
    speed_mm_s: float = Field(gt=0)
    wire_feed_m_min: float | None = Field(default=None, gt=0)
    weave_mm: float = Field(default=0.0, ge=0)
    source: str = ""
    """Where the conditions came from (``file`` or the database key)."""


class Weld(_Model):
    """One weld: an id, a position code, a torch direction and its segments.

    ``torch`` is the torch direction vector of the file (unitless, normalised by the
    reader; a zero vector is rejected). ``declared_length_mm`` is what the CAD file
    states; ``length_mm`` is computed from the segments.

    ``joints_deg`` is set by readers of point tasks defined in joint space (seed 2's
    spot configurations): the robot configuration of the weld, degrees (mm for
    prismatic joints) in the robot model's controller convention; such a weld has one
    zero-length segment (``start == end``) at the configuration's TCP position.
    ``None`` (the default) for welds given by their path.
    """

    id: str
    joint: str
    position: str = Field(description="Welding position code: H (horizontal), V (vertical), ...")
    torch: Vec3
    declared_length_mm: float | None = None
    segments: list[Segment] = Field(min_length=1)
    passes: int = Field(default=1, ge=1)
    leg_mm: float | None = Field(default=None, gt=0)
    conditions: WeldingConditions | None = None
    source_line: int | None = None
    joints_deg: list[float] | None = None

    @computed_field  # type: ignore[prop-decorator]
    @property
    def length_mm(self) -> float:
        return float(sum(s.length_mm() for s in self.segments))


class Part(_Model):
    """A plate or profile of the block, thickness in mm."""

    name: str
    thickness_mm: float = Field(gt=0)


class Joint(_Model):
    """A joint between two parts (seed 1 Fig. 10: ``J-1; part; part; t1; t2;``)."""

    id: str
    part_a: str
    part_b: str
    thickness_a_mm: float = Field(gt=0)
    thickness_b_mm: float = Field(gt=0)
    welds: list[Weld] = Field(default_factory=list)
    source_line: int | None = None

    @property
    def min_thickness_mm(self) -> float:
        return min(self.thickness_a_mm, self.thickness_b_mm)


class Mesh(_Model):
    """A triangle mesh in {O}, mm. ``faces`` index ``vertices``."""

    name: str
    vertices: list[Vec3]
    faces: list[tuple[int, int, int]]

    def to_trimesh(self):  # -> trimesh.Trimesh (lazy import: trimesh is heavy)
        import numpy as np
        import trimesh

        return trimesh.Trimesh(np.asarray(self.vertices, float), np.asarray(self.faces, int), process=False)


class BlockGeometry(_Model):
    """The block's plates as meshes, plus the file they came from."""

    source: str | None = None
    meshes: list[Mesh] = Field(default_factory=list)

    def bounds_mm(self) -> tuple[Vec3, Vec3] | None:
        pts = [v for m in self.meshes for v in m.vertices]
        if not pts:
            return None
        import numpy as np

        a = np.asarray(pts, float)
        lo, hi = a.min(axis=0), a.max(axis=0)
        return (tuple(map(float, lo)), tuple(map(float, hi)))  # type: ignore[return-value]


class BlockMember(_Model):
    """One block of a floor (:func:`olp_core.floor.merge.floor_block`): where it lies and
    what it carries.

    - ``name``: the block's name in the job (its ids are prefixed ``NAME.``);
    - ``source``: the CAD file it was read from;
    - ``placement``: the block's own {O} in the floor frame (the merged block's {O}), mm/deg;
    - ``pose_source``: where that pose came from: ``job`` (the job's ``placement``),
      ``arranged`` (an arranger chose it), ``markers`` (measured from its markers);
    - ``footprint_mm``: its footprint, a convex polygon in the floor frame (x, y mm);
    - ``welds`` / ``weld_length_mm``: how many welds it has and their length;
    - ``residuals_mm`` / ``calibration_ok``: the marker calibration's residual per marker
      and whether it passed (``None``: not calibrated);
    - ``reason``: why the block is left off the floor (empty when it is on it).
    """

    name: str
    source: str | None = None
    placement: Placement
    pose_source: Literal["job", "arranged", "markers"]
    footprint_mm: list[tuple[float, float]] = Field(default_factory=list)
    welds: int = 0
    weld_length_mm: float = 0.0
    residuals_mm: list[float] = Field(default_factory=list)
    calibration_ok: bool | None = None
    reason: str = ""


class Block(_Model):
    """A ship block (or subassembly) with its joints and welds, in {O}, mm.

    ``base`` is the base coordinate definition carried by the file (origin of {O}
    in the yard frame, mm, and rotation about Z, degrees) when the file has one.

    A floor of several blocks (the ``arrange`` stage's artifact) lists them in
    ``members`` (each with its pose in this block's {O}, the floor frame) and the blocks
    left off the floor in ``left_off`` (each with its ``reason``); a block as read has
    neither (and its JSON has neither key).
    """

    name: str
    source: str | None = None
    joints: list[Joint] = Field(default_factory=list)
    parts: list[Part] = Field(default_factory=list)
    geometry: BlockGeometry = Field(default_factory=BlockGeometry)
    base: tuple[float, float, float, float] | None = Field(
        default=None, description="x_mm, y_mm, z_mm, rz_deg of {O} in {W}, when the CAD file gives it"
    )
    info: dict[str, str] = Field(default_factory=dict)
    members: list[BlockMember] = Field(default_factory=list)
    left_off: list[BlockMember] = Field(default_factory=list)

    @model_serializer(mode="wrap")
    def _omit_empty_floor(self, handler):
        """A block that is no floor is saved without ``members`` and ``left_off``: the JSON
        of a block as read stays what it was before floors existed."""
        data = handler(self)
        if isinstance(data, dict):
            for key in ("members", "left_off"):
                if not data.get(key):
                    data.pop(key, None)
        return data

    def welds(self) -> list[Weld]:
        """All welds in file order."""
        return [w for j in self.joints for w in j.welds]

    def joint(self, joint_id: str) -> Joint:
        for j in self.joints:
            if j.id == joint_id:
                return j
        raise KeyError(joint_id)

