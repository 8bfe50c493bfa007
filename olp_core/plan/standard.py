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
from olp_core.collision.clearance import Clearances
from olp_core.plan.options import PlanOptions, TorchWindow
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
        verify: bool = Field(False, description="plan, verify and repair each seam visit: keep the first torch "
                             "attitude whose visit is reachable and free of collisions with the block and the "
                             "robot itself on every 16 ms sample; seams no attitude makes safe go on the "
                             "manual-welding list (off: the nominal attitude; the check stage reports what collides)")
        collision_margin_mm: float = Field(1.0, ge=0, description="distance kept in reserve by the sweep while "
                                           "verifying, mm (as the check stage's)")
        body_clearance_mm: Clearances = Field(default_factory=Clearances, description="minimum clearance per "
                                              "body while verifying (arm, gantry, torch_body, gas_nozzle, wire_tip, "
                                              "links; as the check stage's clearance_mm), mm")
        torch_window: TorchWindow = Field(default_factory=TorchWindow, description="the freedoms tried where "
                                          "the nominal attitude collides")
        library: str | None = Field(None, description="the program library (with verify): a SQLite file "
                                    "(relative to the job file) or a SQLAlchemy URL (e.g. postgresql+psycopg://…); "
                                    "a block equal to a stored one up to a rigid motion, or of the same shape with "
                                    "other sizes, tries the stored torch attitudes first; new blocks are stored")
        workers: int = Field(0, ge=0, le=64, description="robots planned side by side in worker processes "
                             "(0: one per core; 1: in turn, in this process); the plan is the same")

    def run(self, inputs: "PlanInputs", ctx: "StageContext") -> Plan:
        from olp_core.check.program_motion import without_final_home
        from olp_core.plan.seam_choice import seam_plans_of_program
        from olp_core.plan.steps import plan_programs

        o = self.options
        block, seams, sequence = inputs.block, inputs.seams, inputs.sequence
        if o.verify and o.choose_configurations:
            from olp_core.plan.verified import verified_plan

            return verified_plan(block, seams, sequence, ctx, o)
        if o.library:
            ctx.warn("plan: the program library is used only with verify: true (it stores the attitudes found)")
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
