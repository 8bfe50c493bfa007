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

    import time

    t0 = time.perf_counter()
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
    lib = _library(block, seams, ctx, o)
    lib_hints: dict = {} if lib is None else {k: v for x in lib[1] for k, v in x.hints.items()}
    leave: dict[str, str] = {} if lib is None else {k: v for x in lib[1] for k, v in x.leave.items()}
    if lib_hints:
        hints = {r: dict(lib_hints) for r, *_ in work}

    def plan_one(i: int, on_seam) -> "RobotRepair":
        robot, mount, model, visits = work[i]
        visits = [(s, rev) for s, rev in visits if s.id not in dropped[robot]]
        sim = robot_simulator(model, mount, cell, o.motion, by_id)
        sweeper = None if world is None else VisitSweeper(world, robot, sim.solver.kin, mount.model,
                                                          o.collision_margin_mm)
        return collision_free_program(robot, visits, o, sim, sweeper, variants, block.name, boxes=boxes, rays=rays,
                                      max_variants=w.max_variants, max_alternatives=w.alternatives,
                                      max_attempts=w.max_attempts, on_seam=on_seam, trims=trims,
                                      hints=hints.get(robot), leave=leave)

    order = [r for r, *_ in work]
    reps = dict(zip(order, run_per_robot(plan_one, order, o.workers, ctx)))
    first = {s: (rep.kept[s], sum(1 for a in rep.attempts.get(s, []) if a.simulated))
             for rep in reps.values() for s in rep.kept}
    kept_any = _kept_hints(reps.values(), {})
    if world is not None and world.options.robot_robot:
        from olp_core.plan.robot_conflicts import conflicting_seams

        for _ in range(ROBOT_CONFLICT_ROUNDS):
            conflicts = conflicting_seams(world, reps, o.collision_margin_mm)
            if not conflicts:
                break
            again = sorted(conflicts, key=order.index)
            for r in again:
                dropped[r].update(conflicts[r])
                hints[r] = {**lib_hints, **{s: v for s, v in reps[r].kept.items()
                                            if not (s in lib_hints and lib_hints[s].variant == v)}}
            idx = [order.index(r) for r in again]
            reps.update(zip(again, run_per_robot(lambda j, on_seam, idx=idx: plan_one(idx[j], on_seam), again,
                                                 o.workers, ctx)))
            kept_any = _kept_hints((reps[r] for r in again), kept_any)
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
    uses = None
    if lib is not None:
        kinds = {s.seam: (s.reason, "robots" if s.seam in dropped.get(s.robot, {}) else
                          "case3" if s.reason.startswith("case 3") else "search") for s in skipped}
        uses = _record(lib, kept_any, kinds, first, time.perf_counter() - t0, ctx)
    return Plan(planner="standard", block=block.name, robots=robots, skipped=skipped, untouched=untouched,
                motion=o.motion, library=uses)


def _kept_hints(reps, into: dict) -> dict:
    """Seam → :class:`~olp_core.plan.repair.SeamHint` of what ``reps`` kept (added to ``into``)."""
    from olp_core.plan.repair import SeamHint

    for rep in reps:
        for sp in rep.seams:
            if sp.seam in rep.kept:
                into[sp.seam] = SeamHint(rep.kept[sp.seam], sp.alternative, sp.trim_reason)
    return into


def _library(block: "Block", seams: "SeamSet", ctx: "StageContext", o: "StandardPlanner.Options"):
    """(library, per block its lookup, context hash), or None without the ``library`` option."""
    if not o.library:
        return None
    from olp_core.plan.library import context_hash, look_up
    from olp_core.plan.library_store import ProgramLibrary, library_url

    lib = ProgramLibrary(library_url(o.library, ctx.job_dir))
    models = sorted({r.model for r in ctx.cell.robots})
    ch = context_hash(ctx.cell, o, block, models)
    welds = sorted({s.id.split("/", 1)[0] for s in seams.seams})
    if block.members:  # a floor: each block is looked up (and stored) on its own, by its ids ``NAME.ID``
        from olp_core.floor.merge import member_id

        members = [(m.name, [w for w in welds if w.startswith(member_id(m.name, ""))]) for m in block.members]
    else:
        members = [(block.name, welds)]  # one member: the block
    looks = look_up(lib, members, seams.seams, ch)
    lib.engine.dispose()  # no connection is inherited by the planner's forked workers; the store opens its own
    for x in looks:
        if x.reuse != "new":
            ctx.progress(f"plan: library: {x.name} is {x.reuse} of {x.stored.name}: {len(x.hints)} seams hinted")
    return lib, looks, ch, models


def _record(lib, kept: dict, skipped: dict, first: dict, plan_s: float, ctx: "StageContext") -> list:
    """Store every block without an exact match (a database that fails now is warned
    about: the plan is kept); the plan's ``library`` entries."""
    import sqlalchemy as sa

    from olp_core.plan.library import library_uses, stored_seams

    library, looks, ch, models = lib
    ids = {}
    try:
        for x in looks:
            if x.reuse != "exact" and x.seams:
                ids[x.name] = library.store(x.name, x.sig, ch, plan_s * len(x.seams) / max(
                    1, sum(len(y.seams) for y in looks)), [r.name for r in ctx.cell.robots], models,
                    stored_seams(x, kept, skipped))
    except sa.exc.SQLAlchemyError as exc:
        ctx.warn(f"plan: library {library.shown!r}: the plan was not stored: {str(exc).splitlines()[0]}")
    finally:
        library.close()
    return library_uses(looks, first, plan_s, ids)
