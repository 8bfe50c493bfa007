"""The ``standard`` planner (stage ``plan``): seed 1's program pattern per seam, via points
over the plates, touch sensing, and per seam visit the gantry station and IK branch.

1. :func:`olp_core.plan.steps.plan_programs` — the steps of every robot's program;
2. :func:`olp_core.plan.seam_choice.seam_plans_of_program` — per seam visit the gantry
   mode, station and approach configuration, found by simulating the program in order
   (``choose_configurations``; off, the check stage has nothing to verify against and a
   gantry robot's program is left to the controller's own rule).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pydantic import Field

from olp_core.domain.plan import Plan, RobotPlan
from olp_core.plan.options import PlanOptions
from olp_core.stages import Planner

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.sections import ReportSection
    from olp_core.stages import PlanInputs


class StandardPlanner(Planner):
    """Seed 1's step pattern per seam, via points, touch sensing; gantry station and IK branch per seam."""

    class Options(PlanOptions):
        choose_configurations: bool = Field(True, description="simulate each robot's program to fix every seam's "
                                            "gantry station and IK branch in the plan")

    def run(self, inputs: "PlanInputs", ctx: "StageContext") -> Plan:
        from olp_core.check.program_motion import without_final_home
        from olp_core.plan.seam_choice import seam_plans_of_program
        from olp_core.plan.steps import plan_programs

        o = self.options
        block, seams, sequence = inputs.block, inputs.seams, inputs.sequence
        steps = plan_programs(seams, sequence, ctx.cell, block.name, o, block=block)
        for s in steps.skipped:
            ctx.warn(f"seam {s.seam} ({s.robot}): not programmed: {s.reason}")
        for s in steps.untouched:
            ctx.warn(f"seam {s.seam} ({s.robot}): welded without touch sensing: {s.reason}")
        by_id = seams.by_id()
        reversed_ = {v.seam: v.reversed for r in sequence.robots for v in r.visits}
        robots: list[RobotPlan] = []
        for program in steps.programs:
            if not o.motion.home_at_end:
                program = without_final_home(program)
            seam_plans = []
            if o.choose_configurations:
                mount = ctx.cell.robot(program.robot)
                seam_plans = seam_plans_of_program(
                    program, by_id, reversed_, ctx.robot_model(mount.model), mount, ctx.cell, o.motion,
                    on_seam=lambda done, total, r=program.robot: ctx.progress(f"{r}: seams", done, total))
                for sp in seam_plans:
                    if sp.mode in ("fallback", "unreachable"):
                        ctx.warn(f"seam {sp.seam} ({program.robot}): no configuration welds the whole seam "
                                 f"({sp.mode}): {sp.issues[0] if sp.issues else 'no reason given'}")
            robots.append(RobotPlan(robot=program.robot, program=program, seams=seam_plans))
        return Plan(planner="standard", block=block.name, robots=robots, skipped=steps.skipped,
                    untouched=steps.untouched, motion=o.motion)

    def report_sections(self, artifact: Plan) -> list["ReportSection"]:
        from olp_core.plan.report import plan_sections

        return plan_sections(artifact)
