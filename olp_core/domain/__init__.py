"""Domain models shared by every stage.

Units at this surface: millimetres for lengths and positions, degrees for angles,
seconds for time. Every model is a pydantic v2 model so a stage's artifact can be
saved as JSON and loaded back (``olp run --from STAGE``).
"""

from olp_core.domain.block import Block, BlockGeometry, BlockMember, Joint, Mesh, Part, Segment, Weld, WeldingConditions
from olp_core.domain.cell import Cell, Floor, Gantry, KeepOut, Placement, RobotMount, Vision, Zone
from olp_core.domain.floor import BlockSet, FloorBlock
from olp_core.domain.plan import (GantryStation, MotionSettings, Plan, RobotPlan, SeamPlan, SkippedSeam,
                                  StationRule)
from olp_core.domain.program import NeutralProgram, ProgramPoint, ProgramSet, Step, WrittenProgram
from olp_core.domain.seam import GeometryClass, Seam, SeamSet, TeachingPoint
from olp_core.domain.sequence import RobotSequence, SeamVisit, Sequence

__all__ = [
    "Block",
    "BlockGeometry",
    "BlockMember",
    "BlockSet",
    "Cell",
    "Floor",
    "FloorBlock",
    "Gantry",
    "GantryStation",
    "GeometryClass",
    "Joint",
    "KeepOut",
    "Mesh",
    "MotionSettings",
    "NeutralProgram",
    "Part",
    "Placement",
    "Plan",
    "ProgramPoint",
    "ProgramSet",
    "RobotMount",
    "RobotPlan",
    "RobotSequence",
    "Seam",
    "SeamPlan",
    "SeamSet",
    "SeamVisit",
    "Segment",
    "Sequence",
    "SkippedSeam",
    "StationRule",
    "Step",
    "TeachingPoint",
    "Vision",
    "Weld",
    "WeldingConditions",
    "WrittenProgram",
    "Zone",
]
