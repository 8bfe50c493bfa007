"""One block from several: each block of a :class:`~olp_core.domain.BlockSet` moved to its
pose on the floor and merged, its ids prefixed with its name (``NAME.ID``) so two blocks
never collide. Lengths in mm, angles in degrees.

The floor frame is the merged block's object frame {O}; ``cell.placement`` maps it into
{W} as it does a single block (a job of several blocks keeps it 0, so the floor frame is {W}).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Mapping

from olp_core.domain.block import Block, BlockGeometry, BlockMember, Joint, Mesh, Part, Segment, Weld
from olp_core.errors import UserInputError
from olp_core.floor.layout import footprint_mm, placed_polygon

if TYPE_CHECKING:
    from olp_core.domain import BlockSet, Placement

ID_SEPARATOR = "."
"""Between a block's name and an id of the block in a floor: ``B1.W-4``, ``B1.J-2``
(block names have no ``.``, so the first one splits the two)."""


def member_id(block_name: str, item_id: str) -> str:
    """The id of ``item_id`` of block ``block_name`` in a floor: ``B1.W-4``."""
    return f"{block_name}{ID_SEPARATOR}{item_id}"


class _Move:
    """A placement as a rigid motion of points and directions (rotation about z, then
    translation), mm."""

    def __init__(self, p: "Placement") -> None:
        a = math.radians(p.rz_deg)
        self.c, self.s = math.cos(a), math.sin(a)
        self.t = (p.x_mm, p.y_mm, p.z_mm)

    def point(self, v) -> tuple[float, float, float]:
        x, y, z = v
        return (self.c * x - self.s * y + self.t[0], self.s * x + self.c * y + self.t[1], z + self.t[2])

    def direction(self, v) -> tuple[float, float, float]:
        x, y, z = v
        return (self.c * x - self.s * y, self.s * x + self.c * y, z)


def _moved_weld(w: Weld, name: str, move: _Move) -> Weld:
    if w.joints_deg is not None:
        raise UserInputError(f"block {name!r}: weld {w.id!r} is a robot configuration (joints_deg), which cannot be "
                             "moved onto a floor; a floor takes blocks whose welds are paths")
    segs = [Segment(start=move.point(s.start), mid=None if s.mid is None else move.point(s.mid),
                    end=move.point(s.end)) for s in w.segments]
    return w.model_copy(update={"id": member_id(name, w.id), "joint": member_id(name, w.joint),
                                "torch": move.direction(w.torch), "segments": segs})


def _moved_members(name: str, block: Block, move: _Move) -> tuple[list[Joint], list[Part], list[Mesh]]:
    joints = [j.model_copy(update={"id": member_id(name, j.id), "part_a": member_id(name, j.part_a),
                                   "part_b": member_id(name, j.part_b),
                                   "welds": [_moved_weld(w, name, move) for w in j.welds]}) for j in block.joints]
    parts = [p.model_copy(update={"name": member_id(name, p.name)}) for p in block.parts]
    meshes = [Mesh(name=member_id(name, m.name), vertices=[move.point(v) for v in m.vertices], faces=list(m.faces))
              for m in block.geometry.meshes]
    return joints, parts, meshes


def block_member(name: str, block: Block, pose: "Placement", pose_source: str = "job", reason: str = "") -> BlockMember:
    """The :class:`~olp_core.domain.BlockMember` of ``block`` (in its own {O}) at ``pose``:
    its footprint moved into the floor frame, its weld count and length."""
    welds = block.welds()
    poly = placed_polygon(footprint_mm(block), pose)
    return BlockMember(name=name, source=block.source, placement=pose, pose_source=pose_source,  # type: ignore[arg-type]
                       footprint_mm=[(round(float(x), 6), round(float(y), 6)) for x, y in poly],
                       welds=len(welds), weld_length_mm=float(sum(w.length_mm for w in welds)), reason=reason)


def floor_block(cad: "BlockSet", poses: Mapping[str, "Placement"], *, name: str = "floor",
                pose_sources: Mapping[str, str] | None = None,
                left_off: Mapping[str, str] | None = None) -> Block:
    """The floor: every block of ``cad`` named in ``poses`` moved to its pose (its {O} in
    the floor frame) and merged into one :class:`~olp_core.domain.Block` named ``name``.

    Joints, welds, parts and meshes keep their order (blocks in ``cad``'s order) and are
    renamed ``NAME.ID`` (:func:`member_id`); a joint's parts and a weld's joint follow.
    Segments and meshes are moved, torch directions rotated. ``members`` lists the placed
    blocks (:func:`block_member`; ``pose_source`` from ``pose_sources``, default ``job``
    where the pose is the job's placement, else ``arranged``), ``left_off`` the blocks of
    ``cad`` not in ``poses``, with their reason from ``left_off`` (default: "not placed").

    :raises KeyError: ``poses`` names a block that ``cad`` does not have.
    :raises UserInputError: a block's welds are robot configurations (``joints_deg``).
    """
    known = set(cad.names())
    for n in poses:
        if n not in known:
            raise KeyError(f"no block named {n!r} in the job's blocks ({', '.join(cad.names())})")
    joints: list[Joint] = []
    parts: list[Part] = []
    meshes: list[Mesh] = []
    members: list[BlockMember] = []
    out: list[BlockMember] = []
    for fb in cad.blocks:
        pose = poses.get(fb.name)
        if pose is None:
            reason = (left_off or {}).get(fb.name, "not placed")
            out.append(block_member(fb.name, fb.block, fb.placement or _origin(), "job", reason=reason))
            continue
        j, p, m = _moved_members(fb.name, fb.block, _Move(pose))
        joints += j
        parts += p
        meshes += m
        source = (pose_sources or {}).get(fb.name) or ("job" if pose == fb.placement else "arranged")
        members.append(block_member(fb.name, fb.block, pose, source))
    info = {member_id(fb.name, k): v for fb in cad.blocks if fb.name in poses for k, v in fb.block.info.items()}
    return Block(name=name, source=None, joints=joints, parts=parts, geometry=BlockGeometry(meshes=meshes),
                 base=None, info=info, members=members, left_off=out)


def _origin() -> "Placement":
    from olp_core.domain import Placement

    return Placement()
