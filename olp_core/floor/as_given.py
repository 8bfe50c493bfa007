"""The built-in arranger ``as-given``: every block where the job puts it."""

from __future__ import annotations

from typing import TYPE_CHECKING

from olp_core.errors import UserInputError
from olp_core.stages import Arranger

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.domain import Block
    from olp_core.stages import ArrangeInputs


class AsGivenArranger(Arranger):
    """Blocks where the job puts them: one input file as read, several at their placements."""

    def run(self, inputs: "ArrangeInputs", ctx: "StageContext") -> "Block":
        """A job of one ``input`` file: that block exactly as read (its own {O};
        ``cell.placement`` puts it into {W} downstream). A job of ``blocks:``: each at its
        job placement, measured from its markers where it has a marker file
        (:func:`olp_core.floor.place.placed_floor`).

        :raises UserInputError: a block has no placement (naming it).
        """
        cad = inputs.cad
        if cad.single_input:
            return cad.blocks[0].block
        for b in cad.blocks:
            if b.placement is None:
                raise UserInputError(f"block {b.name!r} has no placement: the as-given arranger puts each block where "
                                     "the job's placement says; give it 'placement: {x_mm, y_mm, z_mm, rz_deg}' or "
                                     "use an arranger that places blocks")
        from olp_core.floor.place import placed_floor

        return placed_floor(cad, {b.name: b.placement for b in cad.blocks if b.placement is not None}, ctx)
