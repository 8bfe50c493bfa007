"""Domain models shared by every stage.

Units at this surface: millimetres for lengths and positions, degrees for angles,
seconds for time. Every model is a pydantic v2 model so a stage's artifact can be
saved as JSON and loaded back (``olp run --from STAGE``).
"""

from olp_core.domain.block import Block, BlockGeometry, Joint, Mesh, Part, Segment, Weld, WeldingConditions
from olp_core.domain.cell import Cell, Gantry, Placement, RobotMount, Zone
from olp_core.domain.plan import (GantryStation, MotionSettings, Plan, RobotPlan, SeamPlan, SkippedSeam,
                                  StationRule)
from olp_core.domain.program import NeutralProgram, ProgramPoint, ProgramSet, Step, WrittenProgram
from olp_core.domain.seam import GeometryClass, Seam, SeamSet, TeachingPoint
from olp_core.domain.sequence import RobotSequence, SeamVisit, Sequence

__all__ = [
    "Block",
    "BlockGeometry",
    "Cell",
    "Gantry",
    "GantryStation",
    "GeometryClass",
    "Joint",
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
    "Weld",
    "WeldingConditions",
    "WrittenProgram",
    "Zone",
]
