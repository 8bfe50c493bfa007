"""The ``as-read`` sequencer: keep the CAD file's order (seed 2's user-designated order)."""

from __future__ import annotations

from olp_core.domain import RobotSequence, SeamVisit, Sequence
from olp_core.sequencing.costs import travel_mm, weld_mm
from olp_core.sequencing.zones import seams_by_robot
from olp_core.stages import Sequencer, SequenceInputs


class AsReadSequencer(Sequencer):
    """Welds the seams in the order the CAD file lists them, each in its own direction.

    With several robots each seam goes to the robot whose zone holds it; the order
    within a robot is still the file's.
    """

    def run(self, inputs: SequenceInputs, ctx) -> Sequence:
        seams = inputs.seams
        by_id = seams.by_id()
        robots = []
        total = 0.0
        for robot, owned in seams_by_robot(seams.seams, ctx.cell).items():
            visits = [SeamVisit(seam=s.id) for s in owned]
            t = travel_mm(visits, by_id)
            total += t
            robots.append(RobotSequence(robot=robot, visits=visits, weld_mm=weld_mm(visits, by_id), travel_mm=t))
        return Sequence(sequencer="as-read", metric="euclidean", cost=total, robots=robots)
