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

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from olp_core.domain import NeutralProgram, Step
from olp_core.domain.plan import SeamPlan, SkippedSeam
from olp_core.plan.torch_variants import TorchVariant, seam_with_variant

if TYPE_CHECKING:
    from olp_core.domain import Seam
    from olp_core.domain.seam import TeachingPoint
    from olp_core.plan.options import PlanOptions
    from olp_core.plan.steps import ProgramPoints
    from olp_core.simulate import ProgramSimulator

OK_MODES = ("hold", "track", "floor")


@dataclass
class VisitAttempt:
    """One attempt at a visit: a torch variant and the simulator's ``alternative``-th way
    to weld it (0: none welds the whole seam); ``problem`` None when it passed."""

    variant: TorchVariant
    alternative: int
    problem: str | None


@dataclass
class RobotRepair:
    """What :func:`collision_free_program` returns for one robot."""

    program: NeutralProgram | None
    seams: list[SeamPlan] = field(default_factory=list)
    skipped: list[SkippedSeam] = field(default_factory=list)
    untouched: list[SkippedSeam] = field(default_factory=list)
    attempts: dict[str, list[VisitAttempt]] = field(default_factory=dict)
    closing_problem: str | None = None


class VisitSweeper:
    """Collisions of one robot's newest samples with the block and itself.

    A variant that collides usually does so on many samples, so every ``stride``-th
    sample is first tested for contact (python-fcl collide, the torch tip left out on
    the lines where it may touch): the first contact rejects the variant at once. Only a
    variant that passes is swept on every sample (:func:`olp_core.check.sweep.sweep_issues`,
    the check stage's sweep)."""

    def __init__(self, world: Any, robot: str, kin: Any, model: str, margin_mm: float, stride: int = 8) -> None:
        self.world, self.robot, self.kin, self.model, self.margin_mm = world, robot, kin, model, margin_mm
        self.stride = stride
        self.tip = f"{robot}/torch_tip"

    def _first_contact(self, part: Any, out: dict) -> str | None:
        names = list(part.joint_names)
        contact = out["contact_lines"]
        for k in range(0, len(part.positions), self.stride):
            line = int(part.line[k])
            tip_free = line in contact
            for c in self.world.contacts_at(self.robot, part.positions[k], names, at_seam=tip_free):
                if c.accepted or (tip_free and self.tip in (c.a, c.b)):
                    continue
                seam, label = out["labels"].get(line, (None, "?"))
                return f"{c.a} touches {c.b} ({label}{'' if seam is None else ' of ' + seam}, line {line})"
        return None

    def problems(self, rec: Any, mark: tuple, out: dict) -> list[str]:
        """The collisions (one line each) on the samples ``rec`` recorded since ``mark``."""
        from olp_core.check.program_motion import tcp_poses_of_samples
        from olp_core.check.sweep import sweep_issues

        part = rec.sampled_since(mark, self.robot, self.model, self.kin)
        if len(part.positions) == 0:
            return []
        first = self._first_contact(part, out)
        if first is not None:
            return [first]
        tcp = tcp_poses_of_samples(part, out["moves"], first_sample=rec.samples_before(mark))
        issues = sweep_issues(self.world, part, out["labels"], out["contact_lines"], tcp_poses=tcp,
                              margin_mm=self.margin_mm)
        return [i.detail or i.reason for i in issues]


def _fragment(name: str, robot: str, block: str, pts: "ProgramPoints", steps: list[Step]) -> NeutralProgram:
    return NeutralProgram.model_construct(name=name, robot=robot, block=block, points=list(pts.points), steps=steps)


def _snapshot(pts: "ProgramPoints") -> tuple[int, dict]:
    return len(pts.points), dict(pts._index)


def _restore(pts: "ProgramPoints", snap: tuple[int, dict]) -> None:
    n, index = snap
    del pts.points[n:]
    pts._index = index


def _unweldable(state: dict) -> str:
    """Why no configuration welds the whole seam, from the attempt that got farthest."""
    best = state.get("best")
    if best is None:
        return "no configuration at the approach point can start the seam"
    done, err, mode, _ = best
    a, b = getattr(err, "names", ("?", "?"))
    return f"{'not every point is reachable' if done < 0 else 'the path breaks off'} ({mode}): path:{a}-{b}: {err}"


def collision_free_program(
    robot: str, visits: list[tuple["Seam", bool]], o: "PlanOptions", sim: "ProgramSimulator",
    sweeper: VisitSweeper | None, variants: list[TorchVariant], block_name: str, *, boxes=(), rays=None,
    max_alternatives: int = 4, max_attempts: int = 48, on_seam: Callable[[int, int], None] | None = None,
) -> RobotRepair:
    """The program of ``robot`` for ``visits`` (seam, reversed) in order, each visit with
    the first of ``variants`` and of the simulator's ways to weld it from one
    configuration (:meth:`~olp_core.simulate.ProgramSimulator.seam_alternatives`: station
    rule, gantry mode, IK branch; at most ``max_alternatives`` per variant) that
    ``sweeper`` finds free of collisions (``sweeper`` None: reachability only); at most
    ``max_attempts`` per visit.

    ``boxes``/``rays``: the plates for the via heights and touch pairs
    (:func:`olp_core.plan.steps.plan_visit`). Case-3 seams (seed 1) are skipped untried."""
    from olp_core.motion.planner import TrajectoryRecorder
    from olp_core.plan.seam_choice import seam_plan_of_result
    from olp_core.plan.steps import ProgramPoints, plan_visit
    from olp_core.plan.vias import seam_top_mm
    from olp_core.simulate import blocks_of_program, record_program

    name = f"{block_name}_{robot}"
    out = RobotRepair(program=None)
    pts, steps = ProgramPoints(), [Step(kind="home", speed_pct=o.travel_speed_pct)]
    home = np.asarray(sim.solver.home(), float)
    rec = TrajectoryRecorder(home)
    first = record_program(sim, _fragment(name, robot, block_name, pts, list(steps)), home, rec)
    line = max(first["labels"], default=0)
    q = first["q"]
    prev: tuple["Seam", "TeachingPoint"] | None = None
    report = on_seam or (lambda done, total: None)
    report(0, len(visits))
    for done, (seam, reversed_) in enumerate(visits, start=1):
        if seam.torch_case == 3:
            out.skipped.append(SkippedSeam(seam=seam.id, robot=robot,
                                           reason="case 3: concave and unavailable part (seed 1 Fig. 11c)"))
            report(done, len(visits))
            continue
        tries: list[VisitAttempt] = []
        kept = None
        # first every attitude with the simulator's first way to weld it (what a controller
        # choosing by the same rule would do), then the attitudes again with its next ways
        for ways in (range(1, 2), range(2, max_alternatives + 1)):
            for v in variants:
                if kept is not None or len(tries) >= max_attempts or not ways:
                    break
                sv = seam_with_variant(seam, v, reversed_)
                ov = o if not v.lift_mm else o.model_copy(update={"clearance_mm": o.clearance_mm + v.lift_mm})
                snap = _snapshot(pts)
                frag: list[Step] = []
                retreat, touch_problem = plan_visit(sv, reversed_, prev, pts, frag, ov, boxes, rays)
                fprog = _fragment(name, robot, block_name, pts, frag)
                seam_steps = next(val[1] for kind, val in blocks_of_program(fprog) if kind == "seam")
                state: dict = {}
                n_alt = 0
                for alt in sim.seam_alternatives(seam.id, seam_steps, fprog, q, state=state):
                    n_alt += 1
                    if alt.alternative < ways.start:
                        continue
                    if alt.alternative >= ways.stop or len(tries) >= max_attempts:
                        break
                    mark = rec.mark()
                    res_out = record_program(sim, fprog, home, rec, choices={seam.id: alt}, q0=q,
                                             after_seam=prev is not None, first_line=line)
                    problem = None
                    if sweeper is not None:
                        hits = sweeper.problems(rec, mark, res_out)
                        if hits:
                            problem = f"{len(hits)} collision(s), first: {hits[0]}"
                    tries.append(VisitAttempt(v, alt.alternative, problem))
                    if problem is None:
                        kept = (v, sv, frag, retreat, touch_problem, alt, res_out)
                        break
                    rec.rollback(mark)
                if kept is not None:
                    break
                if n_alt == 0 and ways.start == 1:
                    tries.append(VisitAttempt(v, 0, _unweldable(state)))
                _restore(pts, snap)
        out.attempts[seam.id] = tries
        if kept is None:
            nominal = tries[0].problem if tries else "no variant tried"
            out.skipped.append(SkippedSeam(seam=seam.id, robot=robot, reason=(
                f"no collision-free, reachable way among {len(tries)} tried (torch roll, work and travel angle, "
                f"via height, gantry station, IK branch); nominal: {nominal}")))
            report(done, len(visits))
            continue
        v, sv, frag, retreat, touch_problem, res, res_out = kept
        steps.extend(frag)
        if touch_problem is not None:
            out.untouched.append(SkippedSeam(seam=seam.id, robot=robot, reason=touch_problem))
        touched = any(st.kind == "touch" for st in frag)
        sp = seam_plan_of_result(res, reversed_, touched)
        out.seams.append(sp.model_copy(update={"attitude": v.describe(), "attempts": len(tries),
                                               "alternative": res.alternative}))
        line = max(res_out["labels"], default=line)
        q = res_out["q"]
        prev = (sv, retreat)
        report(done, len(visits))
    if prev is None:
        return out
    if o.motion.home_at_end:
        r = prev[1]
        lifts = [0.0, *sorted({float(x) for x in o.via_lifts_mm if x > 0})]
        for lift in lifts:
            snap, mark = _snapshot(pts), rec.mark()
            top = (r.position[0], r.position[1], seam_top_mm(prev[0]) + o.clearance_mm + lift)
            via = pts.name(top, r.rpy_deg, "via", None)
            closing = [Step(kind="move_joint", point=via, speed_pct=o.travel_speed_pct),
                       Step(kind="home", speed_pct=o.travel_speed_pct)]
            res_out = record_program(sim, _fragment(name, robot, block_name, pts, closing), home, rec, q0=q,
                                     after_seam=True, first_line=line)
            hits = sweeper.problems(rec, mark, res_out) if sweeper is not None else []
            if not hits or lift == lifts[-1]:
                steps.extend(closing)
                out.closing_problem = f"{len(hits)} collision(s) on the way home, first: {hits[0]}" if hits else None
                break
            rec.rollback(mark)
            _restore(pts, snap)
    out.program = NeutralProgram(name=name, robot=robot, block=block_name, points=pts.points, steps=steps)
    return out
