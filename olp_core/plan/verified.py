"""The standard planner's verified plan: every robot's program built visit by visit with
:func:`olp_core.plan.repair.collision_free_program`, seams no attitude makes safe on the
manual-welding list (:attr:`~olp_core.domain.Plan.skipped`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from olp_core.domain.plan import Plan, RobotPlan, SkippedSeam

ROBOT_CONFLICT_ROUNDS = 3
"""How often robots are planned again without the seams where they would meet."""

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.plan.repair import RobotRepair
    from olp_core.domain import Block, SeamSet, Sequence
    from olp_core.plan.standard import StandardPlanner


def _world(block: "Block", ctx: "StageContext", clearances):
    """The collision world of the cell and block with ``clearances`` per body, or None
    without python-fcl."""
    if not block.geometry.meshes:
        return None
    try:
        from olp_core.collision import CollisionWorld
        from olp_core.collision.world import CollisionOptions
    except ImportError:
        return None
    return CollisionWorld.for_cell(block, ctx.cell, ctx.robot_model, CollisionOptions(clearance_mm=clearances))


def verified_plan(block: "Block", seams: "SeamSet", sequence: "Sequence", ctx: "StageContext",
                  o: "StandardPlanner.Options") -> Plan:
    """The plan of ``sequence`` on ``ctx.cell`` with every visit verified and repaired."""
    from olp_core.plan.parallel import run_per_robot
    from olp_core.plan.repair import VisitSweeper, collision_free_program
    from olp_core.plan.steps import robot_visits
    from olp_core.plan.torch_variants import torch_variants
    from olp_core.plan.vias import plate_boxes_from_block
    from olp_core.simulate import robot_simulator

    cell = ctx.cell
    by_id = seams.by_id()
    names = {r.name for r in cell.robots}
    boxes = plate_boxes_from_block(block, cell)
    rays = None
    if block.geometry.meshes and o.touch:
        from olp_core.geometry.raycast import BlockRays

        rays = BlockRays.from_block(block, cell.placement)
    world = _world(block, ctx, o.body_clearance_mm)
    if world is None:
        ctx.warn("plan: visits verified for reachability only (no block geometry, or python-fcl missing): "
                 "collisions are not avoided")
    w = o.torch_window
    variants = torch_variants(roll_step_deg=w.roll_step_deg, roll_limit_deg=w.roll_limit_deg,
                              work_window_deg=w.work_window_deg, work_step_deg=w.work_step_deg,
                              travel_window_deg=w.travel_window_deg, travel_step_deg=w.travel_step_deg,
                              lifts_mm=o.via_lifts_mm, max_variants=100_000,  # each visit takes its share
                              eases_deg=w.travel_ease_deg)
    trims = [pair for t in sorted({float(x) for x in w.trim_mm if x > 0}) for pair in ((t, 0.0), (0.0, t), (t, t))]
    work = []
    for rs in sequence.robots:
        visits = robot_visits(rs, by_id, names, seams.block)
        mount = cell.robot(rs.robot)
        work.append((rs.robot, mount, ctx.robot_model(mount.model), visits))

    dropped: dict[str, dict[str, str]] = {r: {} for r, *_ in work}  # robot → seam → why (robot–robot)
    hints: dict[str, dict] = {}  # robot → seam → the attitude an earlier round kept

    def plan_one(i: int, on_seam) -> "RobotRepair":
        robot, mount, model, visits = work[i]
        visits = [(s, rev) for s, rev in visits if s.id not in dropped[robot]]
        sim = robot_simulator(model, mount, cell, o.motion, by_id)
        sweeper = None if world is None else VisitSweeper(world, robot, sim.solver.kin, mount.model,
                                                          o.collision_margin_mm)
        return collision_free_program(robot, visits, o, sim, sweeper, variants, block.name, boxes=boxes, rays=rays,
                                      max_variants=w.max_variants, max_alternatives=w.alternatives,
                                      max_attempts=w.max_attempts, on_seam=on_seam, trims=trims,
                                      hints=hints.get(robot))

    order = [r for r, *_ in work]
    reps = dict(zip(order, run_per_robot(plan_one, order, o.workers, ctx)))
    if world is not None and world.options.robot_robot:
        from olp_core.plan.robot_conflicts import conflicting_seams

        for _ in range(ROBOT_CONFLICT_ROUNDS):
            conflicts = conflicting_seams(world, reps, o.collision_margin_mm)
            if not conflicts:
                break
            again = sorted(conflicts, key=order.index)
            for r in again:
                dropped[r].update(conflicts[r])
                hints[r] = dict(reps[r].kept)
            idx = [order.index(r) for r in again]
            reps.update(zip(again, run_per_robot(lambda j, on_seam, idx=idx: plan_one(idx[j], on_seam), again,
                                                 o.workers, ctx)))
        else:
            if conflicting_seams(world, reps, o.collision_margin_mm):
                ctx.warn(f"plan: robots still come nearer each other than their clearance after "
                         f"{ROBOT_CONFLICT_ROUNDS} rounds of leaving seams out; the check stage reports where")
    for r in order:
        for seam, why in dropped[r].items():
            reps[r].skipped.append(SkippedSeam(seam=seam, robot=r, reason=why))
    reps = [reps[r] for r in order]
    robots, skipped, untouched = [], [], []
    for (robot, *_), rep in zip(work, reps):
        for s in rep.skipped:
            ctx.warn(f"seam {s.seam} ({s.robot}): on the manual-welding list: {s.reason}")
        for s in rep.untouched:
            ctx.warn(f"seam {s.seam} ({s.robot}): welded without touch sensing: {s.reason}")
        if rep.closing_problem:
            ctx.warn(f"{robot}: {rep.closing_problem}")
        skipped += rep.skipped
        untouched += rep.untouched
        if rep.program is not None:
            robots.append(RobotPlan(robot=robot, program=rep.program, seams=rep.seams))
    return Plan(planner="standard", block=block.name, robots=robots, skipped=skipped, untouched=untouched,
                motion=o.motion)
