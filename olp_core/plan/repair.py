"""Plan → verify → repair, one seam visit at a time: programs that are collision-free and
reachable by construction.

For each robot the program is built in sequence order. A seam visit (the via moves from
the previous seam, the approach, touch sensing, the weld and the retreat) is planned with
the nominal torch attitude, simulated exactly as the check stage simulates it (same
motion library, same 5 ms / 16 ms clocks, continuing the robot's recording so the samples
fall where the check's fall) and swept for collisions with the block and the robot
itself on every 16 ms sample (:func:`olp_core.check.sweep.sweep_issues`). When the visit
cannot be welded from any gantry station and IK branch, or touches anything, the next
:class:`~olp_core.plan.torch_variants.TorchVariant` is tried (roll about the wire axis,
work and travel angle inside the procedure's window, higher via points), cheapest
first. The first variant that passes is kept; when none does, the seam goes on the
manual-welding list (:attr:`~olp_core.domain.Plan.skipped`) with the reason of its
nominal attempt, and the program goes on from the previous seam as if it were not there.

The choices of a visit are carried by its teaching points (their orientations) and via
points, so a controller that chooses gantry station and IK branch by the same rule
(:class:`~olp_core.simulate.ProgramSimulator`) moves exactly as planned.

Units: mm, degrees; collision margins mm.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from olp_core.domain import NeutralProgram, Step
from olp_core.domain.plan import SeamPlan, SkippedSeam
from olp_core.plan.torch_variants import TorchVariant, seam_with_variant, travel_leans_deg

if TYPE_CHECKING:
    from olp_core.domain import Seam
    from olp_core.domain.seam import TeachingPoint
    from olp_core.plan.options import PlanOptions
    from olp_core.simulate import ProgramSimulator

@dataclass(frozen=True)
class SeamHint:
    """An attitude to try first for a seam (:mod:`olp_core.plan.library`): the variant,
    the simulator's way to weld it (``alternative``, 1 = the first) and, for a trimmed
    variant, why the ends were left to the welders when it was first found."""

    variant: TorchVariant
    alternative: int = 1
    trim_reason: str | None = None


@dataclass
class VisitAttempt:
    """One attempt at a visit: a torch variant and the simulator's ``alternative``-th way
    to weld it (0: none welds the whole seam); ``problem`` None when it passed."""

    variant: TorchVariant
    alternative: int
    problem: str | None
    simulated: bool = True
    """False: refused by the tool filter (:mod:`olp_core.plan.tool_filter`) without a simulation."""
    any_roll: bool = False
    """A refusal that holds for every roll of the torch (the nozzle itself is too near)."""


@dataclass
class RobotRepair:
    """What :func:`collision_free_program` returns for one robot."""

    program: NeutralProgram | None
    seams: list[SeamPlan] = field(default_factory=list)
    skipped: list[SkippedSeam] = field(default_factory=list)
    untouched: list[SkippedSeam] = field(default_factory=list)
    attempts: dict[str, list[VisitAttempt]] = field(default_factory=dict)
    closing_problem: str | None = None
    trajectory: Any = None
    """The program's 16 ms samples as the check stage records them (a SampledTrajectory), or None."""
    labels: dict[int, tuple] = field(default_factory=dict)
    """Program line → (seam, motion), as the check stage labels its samples."""
    kept: dict[str, TorchVariant] = field(default_factory=dict)
    """Seam → the attitude its visit was kept with."""


class VisitSweeper:
    """Collisions and clearance violations of one robot's newest samples with the block and
    itself: the check stage's sweep (:func:`olp_core.check.sweep.sweep_issues`, every sample
    tested or proven free, the world's clearances per body)."""

    def __init__(self, world: Any, robot: str, kin: Any, model: str, margin_mm: float) -> None:
        self.world, self.robot, self.kin, self.model, self.margin_mm = world, robot, kin, model, margin_mm

    def problems(self, rec: Any, mark: tuple, out: dict) -> list[str]:
        """The violations (one line each) on the samples ``rec`` recorded since ``mark``."""
        from olp_core.check.program_motion import tcp_poses_of_samples
        from olp_core.check.sweep import sweep_issues

        part = rec.sampled_since(mark, self.robot, self.model, self.kin)
        if len(part.positions) == 0:
            return []
        tcp = tcp_poses_of_samples(part, out["moves"], first_sample=rec.samples_before(mark))
        issues = sweep_issues(self.world, part, out["labels"], out["contact_lines"], tcp_poses=tcp,
                              margin_mm=self.margin_mm, stop_at_first=True)
        return [f"{i.detail or i.reason} ({i.point or '?'}{'' if i.seam is None else ' of ' + i.seam})"
                for i in issues]


def _torch_problem(attempt: VisitAttempt, robot: str) -> bool:
    """Whether an attempt failed on the torch's own (body, neck, nozzle) near a plate in
    a way a roll about the wire axis cannot mend."""
    problem = attempt.problem
    if not attempt.simulated:
        return attempt.any_roll
    if not problem or "first: " not in problem:
        return False
    first = problem.split("first: ", 1)[1]
    return first.startswith(f"{robot}/torch") and "plate" in first.split(" (")[0]


def _failing_ends(tries: list[VisitAttempt], n_points: int) -> set[str]:
    """The seam ends (``start``/``end``, forward) where the tool alone failed on untrimmed
    attitudes (:mod:`olp_core.plan.tool_filter`'s "at the …"): a trim can only help there."""
    out: set[str] = set()
    for t in tries:
        if t.simulated or t.variant.trims or not t.problem or " at the " not in t.problem:
            continue
        where = t.problem.rsplit(" at the ", 1)[1].split(" (", 1)[0]
        if where in ("approach", "weld point 1") or (n_points > 2 and where == "weld 1-2"):
            out.add("start")
        elif where in ("retreat", f"weld point {n_points}") or (n_points > 2 and where == f"weld {n_points - 1}-"
                                                                 f"{n_points}"):
            out.add("end")
    return out


def _unweldable(state: dict) -> str:
    """Why no configuration welds the whole seam, from the attempt that got farthest."""
    best = state.get("best")
    if best is None:
        return "no configuration at the approach point can start the seam"
    done, err, mode, _ = best
    a, b = getattr(err, "names", ("?", "?"))
    return f"{'not every point is reachable' if done < 0 else 'the path breaks off'} ({mode}): path:{a}-{b}: {err}"


class _Builder:
    """One robot's program as it is built: points, steps, recording and where it stands."""

    def __init__(self, robot: str, block_name: str, o: "PlanOptions", sim: "ProgramSimulator",
                 sweeper: VisitSweeper | None, boxes, rays) -> None:
        from olp_core.motion.planner import TrajectoryRecorder
        from olp_core.plan.steps import ProgramPoints
        from olp_core.simulate import record_program

        self.robot, self.block_name, self.o, self.sim, self.sweeper = robot, block_name, o, sim, sweeper
        self.boxes, self.rays = boxes, rays
        self.name = f"{block_name}_{robot}"
        self.pts, self.steps = ProgramPoints(), [Step(kind="home", speed_pct=o.travel_speed_pct)]
        self.home = np.asarray(sim.solver.home(), float)
        self.rec = TrajectoryRecorder(self.home)
        first = record_program(sim, self.fragment(list(self.steps)), self.home, self.rec)
        self.labels: dict[int, tuple] = dict(first["labels"])
        self.line = max(first["labels"], default=0)
        self.q = first["q"]
        self.prev: tuple["Seam", "TeachingPoint"] | None = None

    def fragment(self, steps: list[Step]) -> NeutralProgram:
        return NeutralProgram.model_construct(name=self.name, robot=self.robot, block=self.block_name,
                                              points=list(self.pts.points), steps=steps)

    def visit_steps(self, seam: "Seam", v: TorchVariant, reversed_: bool):
        """The visit's steps with attitude ``v``, its points named in ``pts``."""
        from olp_core.plan.steps import plan_visit

        sv = seam_with_variant(seam, v, reversed_)
        o = self.o if not v.lift_mm else self.o.model_copy(update={"clearance_mm": self.o.clearance_mm + v.lift_mm})
        frag: list[Step] = []
        retreat, touch_problem = plan_visit(sv, reversed_, self.prev, self.pts, frag, o, self.boxes, self.rays)
        return sv, frag, retreat, touch_problem

    def attempt(self, seam: "Seam", v: TorchVariant, reversed_: bool, alt: Any, tries: list[VisitAttempt]):
        """Record way ``alt`` of attitude ``v`` and sweep it: what to keep when free, else None."""
        from olp_core.simulate import record_program

        snap = self.pts.mark()
        sv, frag, retreat, touch_problem = self.visit_steps(seam, v, reversed_)
        mark = self.rec.mark()
        out = record_program(self.sim, self.fragment(frag), self.home, self.rec, choices={seam.id: alt}, q0=self.q,
                             after_seam=self.prev is not None, first_line=self.line)
        hits = self.sweeper.problems(self.rec, mark, out) if self.sweeper is not None else []
        problem = f"{len(hits)} collision(s), first: {hits[0]}" if hits else None
        tries.append(VisitAttempt(v, alt.alternative, problem))
        if problem is None:
            return v, sv, frag, retreat, touch_problem, alt, out
        self.rec.rollback(mark)
        self.pts.rollback(snap)
        return None

    def search(self, seam: "Seam", reversed_: bool, variants: list[TorchVariant], max_variants: int,
               max_alternatives: int, max_attempts: int, trims: list[tuple[float, float]] = (),
               hint: TorchVariant | None = None, hint_alternative: int = 1) -> tuple[Any, list[VisitAttempt]]:
        """First at most ``max_variants`` attitudes with the simulator's first way to weld
        them (what a controller choosing by the same rule does), then the attitudes again
        with their next ways. When the nominal attempt fails on the torch itself (its
        nozzle or body near a plate: a roll about the wire axis cannot help) the attitudes
        that tilt the torch go first. An attitude the tool alone cannot weld (its tilt at
        roll 0, then the roll itself: :mod:`olp_core.plan.tool_filter`) is refused without
        a simulation. When no whole-seam attitude passes, the same again with the seam's
        ends left to the welders, ``trims`` (start mm, end mm) in turn. ``hint``: an
        attitude to try first (the one an earlier plan of the same robot kept);
        ``hint_alternative`` > 1: its way to try first (the simulator's ways before it are
        enumerated, not simulated), then the search as usual."""
        from olp_core.plan.tool_filter import tool_problem
        from olp_core.simulate import blocks_of_program

        tries: list[VisitAttempt] = []
        later: list[tuple[TorchVariant, Any]] = []
        n_var = 0
        verdicts: dict[TorchVariant, tuple[str | None, bool]] = {}
        resorted = False

        def simulated() -> int:
            return sum(1 for t in tries if t.simulated)

        def refused(v: TorchVariant) -> str | None:
            """The tool's verdict on ``v``: its tilt at roll 0 first (a failure of the
            nozzle, coaxial with the torch, holds for every roll), then ``v`` itself.
            Each verdict asked is recorded once."""
            if self.sweeper is None:
                return None
            for key in dict.fromkeys((replace(v, roll_deg=0.0, lift_mm=0.0), replace(v, lift_mm=0.0))):
                if key not in verdicts:
                    try:
                        verdicts[key] = tool_problem(self.sweeper.world, self.robot,
                                                     seam_with_variant(seam, key, reversed_))
                    except ValueError as exc:
                        verdicts[key] = (str(exc), True)
                    why = verdicts[key][0]
                    if why is not None:
                        tries.append(VisitAttempt(key, 0, why, simulated=False, any_roll=verdicts[key][1]))
                why, any_roll = verdicts[key]
                if why is not None and (any_roll or key.roll_deg == v.roll_deg):
                    return why
            return None

        if hint is not None and hint_alternative > 1 and refused(hint) is None:
            snap = self.pts.mark()
            _, frag, _, _ = self.visit_steps(seam, hint, reversed_)
            fprog = self.fragment(frag)
            self.pts.rollback(snap)
            seam_steps = next(val[1] for kind, val in blocks_of_program(fprog) if kind == "seam")
            way = next((a for a in self.sim.seam_alternatives(seam.id, seam_steps, fprog, self.q)
                        if a.alternative >= hint_alternative), None)
            if way is not None and way.alternative == hint_alternative:
                kept = self.attempt(seam, hint, reversed_, way, tries)
                if kept is not None:
                    return kept, tries
        lean = max((abs(a) for a in travel_leans_deg(seam)), default=0.0)
        ease_step = min((v.ease_deg for v in variants if v.ease_deg > 0), default=0.0)
        levels = [(0.0, 0.0), *trims]
        if hint is not None:
            levels = [(hint.trim_start_mm, hint.trim_end_mm)] + [t for t in levels if t != (hint.trim_start_mm,
                                                                                           hint.trim_end_mm)]
        for trim in levels:
            if trim != (0.0, 0.0) and hint is None:
                ends = _failing_ends(tries, len(seam.points))
                if not ((trim[0] > 0 and "start" in ends) or (trim[1] > 0 and "end" in ends)):
                    continue  # the tool failed elsewhere (or not at all): leaving these ends does not help
            queue = [replace(v, trim_start_mm=trim[0], trim_end_mm=trim[1]) for v in variants]
            if hint is not None and trim == levels[0]:
                queue = [hint, *[v for v in queue if v != hint]]
            if resorted:
                queue.sort(key=lambda x: not x.tilts)
            while queue and n_var < max_variants:
                v = queue.pop(0)
                if v.ease_deg and v.ease_deg - ease_step >= lean - 0.01:
                    continue  # a smaller ease already brings every point's travel angle to 0
                if simulated() >= max_attempts:
                    return None, tries
                if not resorted and tries and _torch_problem(tries[0], self.robot):
                    queue.sort(key=lambda x: not x.tilts)  # stable: each group by cost
                    resorted = True
                if refused(v) is not None:
                    continue
                n_var += 1
                snap = self.pts.mark()
                _, frag, _, _ = self.visit_steps(seam, v, reversed_)
                fprog = self.fragment(frag)
                self.pts.rollback(snap)
                seam_steps = next(val[1] for kind, val in blocks_of_program(fprog) if kind == "seam")
                state: dict = {}
                ways = self.sim.seam_alternatives(seam.id, seam_steps, fprog, self.q, state=state)
                first = next(ways, None)
                if first is None:
                    tries.append(VisitAttempt(v, 0, _unweldable(state)))
                    continue
                kept = self.attempt(seam, v, reversed_, first, tries)
                if kept is not None:
                    return kept, tries
                later.append((v, ways))
        for v, ways in later:
            for alt in ways:
                if alt.alternative > max_alternatives or simulated() >= max_attempts:
                    break
                kept = self.attempt(seam, v, reversed_, alt, tries)
                if kept is not None:
                    return kept, tries
        return None, tries


def collision_free_program(
    robot: str, visits: list[tuple["Seam", bool]], o: "PlanOptions", sim: "ProgramSimulator",
    sweeper: VisitSweeper | None, variants: list[TorchVariant], block_name: str, *, boxes=(), rays=None,
    max_variants: int = 24, max_alternatives: int = 4, max_attempts: int = 48,
    on_seam: Callable[[int, int], None] | None = None, trims: list[tuple[float, float]] = (),
    hints: dict[str, TorchVariant | SeamHint] | None = None, leave: dict[str, str] | None = None,
) -> RobotRepair:
    """The program of ``robot`` for ``visits`` (seam, reversed) in order, each visit with
    the first of ``variants`` (at most ``max_variants`` of them) and of the simulator's ways to weld it from one
    configuration (:meth:`~olp_core.simulate.ProgramSimulator.seam_alternatives`: station
    rule, gantry mode, IK branch; at most ``max_alternatives`` per variant) that
    ``sweeper`` finds free of collisions (``sweeper`` None: reachability only); at most
    ``max_attempts`` per visit. ``trims``: the (start, end) mm of a seam that may be left
    to the welders, in turn, where no attitude welds it whole (:attr:`SeamPlan.trim_mm`).
    ``hints``: seam → the attitude to try first (an earlier plan's, when a robot is planned
    again without some seams: the visits before the first one left out then replay at once;
    a :class:`SeamHint` also names the way to weld it and the reason of its trims).
    ``leave``: seam → why, seams left to the welders without a search (the program
    library's verdict on the very same block, cell and options: :mod:`olp_core.plan.library`).

    ``boxes``/``rays``: the plates for the via heights and touch pairs
    (:func:`olp_core.plan.steps.plan_visit`). Case-3 seams (seed 1) are skipped untried."""
    from olp_core.plan.seam_choice import seam_plan_of_result
    from olp_core.plan.vias import obstacle_top_mm, seam_top_mm
    from olp_core.simulate import record_program

    b = _Builder(robot, block_name, o, sim, sweeper, boxes, rays)
    out = RobotRepair(program=None)
    report = on_seam or (lambda done, total: None)
    report(0, len(visits))
    for done, (seam, reversed_) in enumerate(visits, start=1):
        if seam.torch_case == 3:
            out.skipped.append(SkippedSeam(seam=seam.id, robot=robot,
                                           reason="case 3: concave and unavailable part (seed 1 Fig. 11c)"))
            report(done, len(visits))
            continue
        if leave and seam.id in leave:
            out.skipped.append(SkippedSeam(seam=seam.id, robot=robot, reason=leave[seam.id]))
            report(done, len(visits))
            continue
        hint = (hints or {}).get(seam.id)
        if isinstance(hint, TorchVariant):
            hint = SeamHint(hint)
        kept, tries = b.search(seam, reversed_, variants, max_variants, max_alternatives, max_attempts, trims,
                               None if hint is None else hint.variant, 1 if hint is None else hint.alternative)
        out.attempts[seam.id] = tries
        if kept is None:
            nominal = tries[0].problem if tries else "no variant tried"
            out.skipped.append(SkippedSeam(seam=seam.id, robot=robot, reason=(
                f"no collision-free, reachable way among {len(tries)} tried "
                f"({sum(1 for t in tries if not t.simulated)} refused by the tool's clearance alone; torch roll, "
                f"work and travel angle, via height, gantry station, IK branch); nominal: {nominal}")))
            report(done, len(visits))
            continue
        v, sv, frag, retreat, touch_problem, res, res_out = kept
        b.steps.extend(frag)
        if touch_problem is not None:
            out.untouched.append(SkippedSeam(seam=seam.id, robot=robot, reason=touch_problem))
        touched = any(st.kind == "touch" for st in frag)
        sp = seam_plan_of_result(res, reversed_, touched)
        out.kept[seam.id] = v
        update: dict[str, Any] = {"attitude": v.describe(), "attempts": len(tries), "alternative": res.alternative}
        if v.trims:
            update["trim_mm"] = (v.trim_start_mm, v.trim_end_mm)
            update["trim_reason"] = tries[0].problem if tries else None
            if hint is not None and hint.trim_reason and v == hint.variant and sum(t.simulated for t in tries) == 1:
                update["trim_reason"] = hint.trim_reason  # kept at once: the reason found when it was searched
        out.seams.append(sp.model_copy(update=update))
        b.line = max(res_out["labels"], default=b.line)
        b.labels.update(res_out["labels"])
        b.q = res_out["q"]
        b.prev = (sv, retreat)
        report(done, len(visits))
    if b.prev is None:
        return out
    if o.motion.home_at_end:
        r = b.prev[1]
        lifts = [0.0, *sorted({float(x) for x in o.via_lifts_mm if x > 0})]
        # up to the via in one joint move, else in joint moves of at most 100 mm straight up
        # (one long joint move from a corner can swing the torch through a wall), each at
        # the via heights in turn
        ways = [(lift, steps_up) for lift in lifts for steps_up in (False, True)]
        for lift, steps_up in ways:
            snap, mark = b.pts.mark(), b.rec.mark()
            over = max(seam_top_mm(b.prev[0]), obstacle_top_mm(boxes, r.position, r.position, o.via_corridor_mm))
            z_top = over + o.clearance_mm + lift
            heights = [z_top]
            if steps_up:
                n = max(1, int(np.ceil((z_top - r.position[2]) / 100.0)))
                heights = [r.position[2] + (z_top - r.position[2]) * (k + 1) / n for k in range(n)]
            up = [Step(kind="move_joint", point=b.pts.name((r.position[0], r.position[1], round(z, 3) + 0.0),
                                                            r.rpy_deg, "via", None), speed_pct=o.travel_speed_pct)
                  for z in heights]
            closing = [*up, Step(kind="home", speed_pct=o.travel_speed_pct)]
            res_out = record_program(sim, b.fragment(closing), b.home, b.rec, q0=b.q, after_seam=True,
                                     first_line=b.line)
            hits = sweeper.problems(b.rec, mark, res_out) if sweeper is not None else []
            if not hits or (lift, steps_up) == ways[-1]:
                b.steps.extend(closing)
                b.labels.update(res_out["labels"])
                out.closing_problem = f"{len(hits)} collision(s) on the way home, first: {hits[0]}" if hits else None
                break
            b.rec.rollback(mark)
            b.pts.rollback(snap)
    out.program = NeutralProgram(name=b.name, robot=robot, block=block_name, points=b.pts.points, steps=b.steps)
    if sweeper is not None:
        out.trajectory = b.rec.sampled(robot, sweeper.model, sim.solver.kin)
        out.labels = dict(b.labels)
    return out
