"""The blocks a job's ``read`` stage delivers: each in its own object frame {O}, with the
pose the job gives it (if any) and its marker observation file (if any).

Lengths in mm, angles in degrees. The ``arrange`` stage turns a :class:`BlockSet` into one
:class:`~olp_core.domain.Block`, the floor (:mod:`olp_core.floor`).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator

from olp_core.domain.block import Block
from olp_core.domain.cell import Placement

BLOCK_NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_-]{0,31}$"
"""A block's name in a job: no ``.`` (the floor's ids are ``NAME.ID``, split at the first dot)."""


class FloorBlock(BaseModel):
    """One block of a job.

    - ``name``: its name in the job (a job of one ``input`` file: the block's own name);
    - ``block``: the block as its reader read it, in its own {O}, mm;
    - ``placement``: its {O} in the floor frame as the job gives it (``None``: an arranger
      places it); ``placement.z_mm`` is the operator's height of the block (seed 1's d_z);
    - ``markers``: the marker observation file of the block (a path resolved against the
      job file), or ``None``.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    name: str
    block: Block
    placement: Placement | None = None
    markers: str | None = None


class BlockSet(BaseModel):
    """The ``read`` stage's artifact: the job's blocks in job order.

    ``single_input`` is true for a job of one ``input`` file (not ``blocks:``): that block
    keeps its own {O} and ``cell.placement`` puts it into {W}, as before floors existed.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    blocks: list[FloorBlock] = Field(min_length=1)
    single_input: bool = False

    @model_validator(mode="after")
    def _unique(self) -> "BlockSet":
        names = [b.name for b in self.blocks]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"block names must be unique, repeated: {', '.join(dup)}")
        if self.single_input and len(self.blocks) != 1:
            raise ValueError(f"single_input: expected one block, found {len(self.blocks)}")
        return self

    def names(self) -> list[str]:
        return [b.name for b in self.blocks]

    def get(self, name: str) -> FloorBlock:
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(name)
