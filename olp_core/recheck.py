"""Re-check one seam of a finished run, with or without operator edits, in seconds.

:func:`recheck_seam` loads a run's artifacts (``artifacts/*.json``) and its job (the path
``summary.json`` records), applies the edits (:class:`~olp_core.overrides.SeamEdit`) to one
seam, and verifies that seam's visit exactly as the verified planner does
(:mod:`olp_core.plan.repair`): the same teaching points turned by the attitude the plan kept
for the seam, the same simulator (5 ms interpolation, 16 ms samples, the simulator's ways to
weld the seam from one configuration, first the one a controller takes), the same sweep of
every sample with the plan stage's clearances and margin
(:func:`olp_core.check.sweep.sweep_issues`), the same tool-alone clearance test
(:mod:`olp_core.plan.tool_filter`). The sweep here reports every pair (not just the first),
with the bodies, the motion and where the TCP was.

What it does not replay: the robot's program before the seam. The visit is simulated as
the robot's first (from its home configuration through a via point to the approach), so
the joint moves from the previous seam are not re-checked; the approach, the touch moves,
the weld and the retreat are those of the run. :func:`save_override` (from
:mod:`olp_core.overrides`) writes an edit into the job's overrides file for the next
``olp run``, which re-plans everything.

Units: mm, degrees.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from olp_core.errors import UserInputError
from olp_core.overrides import SeamEdit, edited_seam, save_override

__all__ = ["Contact", "SeamRecheck", "job_of_run", "load_run", "recheck_seam", "save_override", "SeamEdit"]


@dataclass(frozen=True)
class Contact:
    """One pair nearer than its clearance on a run of samples: ``kind`` ``block`` (robot
    against a plate) or ``self``; ``body``/``other`` (``R1/torch_body``, ``plate WEB``);
    ``distance_mm`` the smallest distance measured (0: touching; None: not measured);
    ``required_mm`` the clearance; ``motion`` the program motion (``weld``, ``approach``, …);
    ``tcp_mm`` the TCP position in {W} at the run's first sample (None on joint moves);
    ``time_s`` from the visit's start."""

    kind: str
    body: str
    other: str
    distance_mm: float | None
    required_mm: float
    motion: str | None
    tcp_mm: tuple[float, float, float] | None
    time_s: float

    def describe(self) -> str:
        near = ("touches" if not self.distance_mm else f"is {self.distance_mm:.1f} mm from")
        where = f" during {self.motion}" if self.motion else ""
        at = "" if self.tcp_mm is None else " at TCP ({:.1f}, {:.1f}, {:.1f}) mm".format(*self.tcp_mm)
        return f"{self.body} {near} {self.other} (needs {self.required_mm:g} mm){where}{at}"


@dataclass
class SeamRecheck:
    """The result of :func:`recheck_seam`.

    - ``reachable``: some configuration welds the whole seam (the simulator's ways);
    - ``collisions``: the contacts of the way reported (none when a way is free);
    - ``min_tool_slack_mm``: the tool's (torch, nozzle, flange, last link) smallest distance
      to a plate minus its clearance over the weld's poses (negative: inside it; None without
      plates), with ``tool_body`` and ``tool_plate`` where it is smallest;
    - ``configuration``: the way reported: ``alternative`` (1: the controller's first),
      gantry ``mode``, ``approach_joints_deg`` (controller convention; the IK branch);
    - ``attitude``: the torch attitude the plan kept for the seam, which the edits add to;
    - ``reason``: why it is not ok (None when ok); ``seconds``: the re-check's wall time.
    """

    seam: str
    robot: str
    reachable: bool
    collisions: list[Contact] = field(default_factory=list)
    min_tool_slack_mm: float | None = None
    tool_body: str | None = None
    tool_plate: str | None = None
    tool_touches: bool = False
    """A tool body touches ``tool_plate`` (its slack is then not measured: fcl gives no depth)."""
    configuration: dict[str, Any] = field(default_factory=dict)
    attitude: str = "nominal"
    reason: str | None = None
    edits: list[dict[str, Any]] = field(default_factory=list)
    ways_tried: int = 0
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return (self.reachable and not self.collisions and not self.tool_touches
                and (self.min_tool_slack_mm is None or self.min_tool_slack_mm >= 0.0))

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["ok"] = self.ok
        return d

    def lines(self) -> list[str]:
        """The result as a few lines for a terminal."""
        out = [f"seam {self.seam} ({self.robot}), attitude {self.attitude}"
               + (f", edits: {'; '.join(e['describe'] for e in self.edits)}" if self.edits else "")
               + f": {'ok' if self.ok else 'NOT ok'} ({self.seconds:.2f} s)"]
        if self.configuration:
            c = self.configuration
            out.append(f"  configuration: way {c['alternative']} ({c['mode']}), approach joints "
                       + ", ".join(f"{q:.1f}" for q in c["approach_joints_deg"]))
        if self.tool_touches:
            out.append(f"  tool: {self.tool_body} touches {self.tool_plate}")
        elif self.min_tool_slack_mm is not None:
            out.append(f"  tool: smallest slack {self.min_tool_slack_mm:.1f} mm "
                       f"({self.tool_body} to {self.tool_plate})")
        out += [f"  collision: {c.describe()}" for c in self.collisions]
        if self.reason:
            out.append(f"  reason: {self.reason}")
        return out


def _read_json(path: Path, what: str) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UserInputError(f"no {what}: expected the output folder of an 'olp run'", path=path) from None
    except (OSError, ValueError) as exc:
        raise UserInputError(f"cannot read {what}: {exc}", path=path) from None


def _artifact(out_dir: Path, stage: str) -> Any:
    """The saved artifact of ``stage``, read as ``olp run --from`` reads it (size, UTF-8, JSON,
    finite numbers, the model: :func:`olp_core.artifacts.load_artifact`)."""
    from olp_core.artifacts import artifact_model, artifact_path, load_artifact

    p = artifact_path(out_dir, stage)
    if not p.exists():
        raise UserInputError(f"no artifact of the {stage!r} stage: expected the output folder of an 'olp run'", path=p)
    return load_artifact(p, artifact_model(stage))


def _as_edit(seam_id: str, e: SeamEdit | dict[str, Any]) -> SeamEdit:
    if isinstance(e, SeamEdit):
        if e.seam != seam_id:
            raise UserInputError(f"an edit of seam {e.seam!r} given to the re-check of seam {seam_id!r}")
        return e
    from pydantic import ValidationError

    try:
        return SeamEdit.model_validate({**e, "seam": seam_id})
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(x) for x in err.get("loc", ()))
        raise UserInputError(f"edit {loc or ''}: {err.get('msg', 'invalid').removeprefix('Value error, ')}"
                             .replace("edit : ", "edit: ")) from None


class _Run:
    """A finished run as the re-check needs it: job, plan options, artifacts."""

    def __init__(self, out_dir: Path, plugins: Any = None, job: str | Path | None = None) -> None:
        from olp_core.jobs import load_job
        from olp_core.plugins import load_plugins
        from olp_core.validate import validate_job

        self.out_dir = Path(out_dir)
        if job is None:
            job = job_of_run(self.out_dir)
        self.loaded = load_job(job)
        self.plugins = plugins or load_plugins()
        valid = validate_job(self.loaded, self.plugins)
        plan = [b for b in valid.stages if b.spec.stage == "plan"]
        if not plan:
            raise UserInputError("the job has no 'plan' stage: nothing to re-check", path=self.loaded.path)
        o = plan[0].options
        if not all(hasattr(o, k) for k in ("torch_window", "body_clearance_mm", "collision_margin_mm", "motion")):
            from olp_core.plan.standard import StandardPlanner

            o = StandardPlanner.Options()
        self.options = o
        from olp_core.pipeline import producer_of

        self.block = _artifact(self.out_dir, producer_of("block").name)  # the arrange stage's: the block as placed
        self.seams = _artifact(self.out_dir, "classify")
        self.sequence = _artifact(self.out_dir, "sequence")
        self.plan = _artifact(self.out_dir, "plan")


def _kept_attitude(plan: Any, seam_id: str) -> tuple[str, str | None]:
    """The attitude the plan kept for the seam (``nominal`` when not verified) and, for a
    seam the plan left out, why."""
    for r in plan.robots:
        for sp in r.seams:
            if sp.seam == seam_id:
                return sp.attitude or "nominal", None
    for s in plan.skipped:
        if s.seam == seam_id:
            return "nominal", s.reason
    return "nominal", None


def recheck_seam(out_dir: str | Path, seam_id: str, edits: list[SeamEdit | dict[str, Any]] | SeamEdit | dict | None
                 = None, *, plugins: Any = None, job: str | Path | None = None, run: Any = None) -> SeamRecheck:
    """Re-check seam ``seam_id`` of the run in ``out_dir`` with ``edits`` applied (module
    docstring). ``edits``: :class:`~olp_core.overrides.SeamEdit` or dicts of its fields
    (``point``, ``dx_mm`` … ``roll_deg``, ``note``; ``seam`` may be left out), applied in
    order to the seam as the run had it (its overrides included). ``job``: the job file
    (default: the one ``summary.json`` names); ``plugins``: loaded plugins (default: load
    them); ``run``: a value returned by :func:`load_run`, to re-check many edits quickly.

    :raises UserInputError: not a run's output folder, no such seam, an edit that does not
        validate or apply (exit 2)."""
    t0 = time.perf_counter()
    r = run if run is not None else load_run(out_dir, plugins=plugins, job=job)
    by_id = r.seams.by_id()
    if seam_id not in by_id:
        raise UserInputError(f"the run has no seam {seam_id!r}; seams: {', '.join(list(by_id)[:12])}"
                             f"{' …' if len(by_id) > 12 else ''}", path=r.out_dir)
    visit = [(rs.robot, v) for rs in r.sequence.robots for v in rs.visits if v.seam == seam_id]
    if not visit:
        raise UserInputError(f"seam {seam_id!r} is in no robot's sequence: no visit to re-check", path=r.out_dir)
    robot, v = visit[0]
    if edits is None:
        edits = []
    elif isinstance(edits, (SeamEdit, dict)):
        edits = [edits]
    seam = by_id[seam_id]
    applied = []
    for e in edits:
        edit = _as_edit(seam_id, e)
        try:
            seam, _ = edited_seam(seam, edit)
        except ValueError as exc:
            raise UserInputError(str(exc)) from None
        applied.append({**edit.model_dump(exclude_defaults=True), "describe": edit.describe()})
    attitude, left_out = _kept_attitude(r.plan, seam_id)
    result = _verify_visit(r, robot, seam, v.reversed, attitude)
    result.edits = applied
    if left_out and result.reason is None and not result.ok:
        result.reason = f"the run left it out: {left_out}"
    result.seconds = time.perf_counter() - t0
    return result


def job_of_run(out_dir: str | Path) -> Path:
    """The job file a run's ``summary.json`` names (what ``--save`` saves an edit for)."""
    summary = _read_json(Path(out_dir) / "summary.json", "summary.json")
    job = summary.get("job_file") if isinstance(summary, dict) else None
    if not job:
        raise UserInputError("summary.json names no job file", path=Path(out_dir) / "summary.json")
    if not Path(job).exists():
        raise UserInputError(f"the run's job file {job} (as 'olp run' was given it) is not found from here: "
                             "expected the job file (olp recheck --job JOB)", path=Path(out_dir) / "summary.json")
    return Path(job)


def load_run(out_dir: str | Path, *, plugins: Any = None, job: str | Path | None = None) -> Any:
    """A finished run loaded once for many :func:`recheck_seam` calls (``run=``)."""
    return _Run(Path(out_dir), plugins, job)


def _verify_visit(r: Any, robot: str, seam: Any, reversed_: bool, attitude: str) -> SeamRecheck:
    """The planner's verification of one visit (module docstring)."""
    import numpy as np

    from olp_core.check.program_motion import tcp_poses_of_samples
    from olp_core.check.sweep import sweep_issues
    from olp_core.context import StageContext
    from olp_core.plan.repair import VisitSweeper, _Builder, _unweldable
    from olp_core.plan.torch_variants import seam_with_variant, variant_from_description
    from olp_core.plan.verified import _world
    from olp_core.plan.vias import plate_boxes_from_block
    from olp_core.simulate import blocks_of_program, record_program, robot_simulator

    o, block = r.options, r.block
    cell = r.loaded.job.cell
    ctx = StageContext(cell=cell, out_dir=r.out_dir, job_dir=r.loaded.folder, plugins=r.plugins)
    mount = cell.robot(robot)
    model = ctx.robot_model(mount.model)
    by_id = {**r.seams.by_id(), seam.id: seam}
    boxes = plate_boxes_from_block(block, cell)
    rays = None
    if block.geometry.meshes and o.touch:
        from olp_core.geometry.raycast import BlockRays

        rays = BlockRays.from_block(block, cell.placement)
    if not hasattr(r, "world"):
        r.world = _world(block, ctx, o.body_clearance_mm)
    world = r.world
    sim = robot_simulator(model, mount, cell, o.motion, by_id)
    sweeper = None if world is None else VisitSweeper(world, robot, sim.solver.kin, mount.model,
                                                      o.collision_margin_mm)
    variant = variant_from_description(attitude)
    out = SeamRecheck(seam=seam.id, robot=robot, reachable=False, attitude=attitude)
    try:
        turned = seam_with_variant(seam, variant, reversed_)
    except ValueError as exc:
        out.reason = str(exc)
        return out
    if world is not None:
        _tool_slack(world, robot, turned, out)
    b = _Builder(robot, block.name, o, sim, sweeper, boxes, rays)
    snap = b.pts.mark()
    _, frag, _, touch_problem = b.visit_steps(seam, variant, reversed_)
    fprog = b.fragment(frag)
    b.pts.rollback(snap)
    seam_steps = next(val[1] for kind, val in blocks_of_program(fprog) if kind == "seam")
    state: dict = {}
    ways = sim.seam_alternatives(seam.id, seam_steps, fprog, b.q, state=state)
    first: tuple | None = None
    clean = False
    for alt in ways:
        if alt.alternative > max(1, o.torch_window.alternatives):
            break
        out.ways_tried += 1
        snap, mark = b.pts.mark(), b.rec.mark()
        _, frag, _, _ = b.visit_steps(seam, variant, reversed_)
        res = record_program(sim, b.fragment(frag), b.home, b.rec, choices={seam.id: alt}, q0=b.q, after_seam=False,
                             first_line=b.line)
        contacts: list[Contact] = []
        if world is not None:
            part = b.rec.sampled_since(mark, robot, mount.model, sim.solver.kin)
            if len(part.positions):
                tcp = tcp_poses_of_samples(part, res["moves"], first_sample=b.rec.samples_before(mark))
                records: list = []
                sweep_issues(world, part, res["labels"], res["contact_lines"], tcp_poses=tcp,
                             margin_mm=o.collision_margin_mm, records=records)
                contacts = [_contact(rec, part, tcp, res["labels"]) for rec in records]
        config = {"alternative": int(alt.alternative), "mode": alt.mode,
                  "approach_joints_deg": [round(float(q), 3) for q in np.asarray(alt.q_approach, float)]}
        b.rec.rollback(mark)
        b.pts.rollback(snap)
        if not contacts:
            out.reachable, out.configuration, out.collisions = True, config, []
            clean = True
            break
        if first is None:
            first = (config, contacts)
    if not clean and first is None:
        out.reason = _unweldable(state)
    elif not clean:
        out.reachable, (out.configuration, out.collisions) = True, first
        out.reason = (f"{len(first[1])} contact(s) on the controller's first way, none free among the "
                      f"{out.ways_tried} tried; first: {first[1][0].describe()}")
    if out.reason is None and out.tool_touches:
        out.reason = f"tool: {out.tool_body} touches {out.tool_plate} (the planner refuses this attitude)"
    if out.reason is None and out.min_tool_slack_mm is not None and out.min_tool_slack_mm < 0.0:
        out.reason = (f"tool: {out.tool_body} {-out.min_tool_slack_mm:.1f} mm inside its clearance from "
                      f"{out.tool_plate} (the planner refuses this attitude)")
    if touch_problem and out.reason is None and not out.ok:
        out.reason = touch_problem
    return out


def _contact(rec: tuple, part: Any, tcp: Any, labels: dict) -> Contact:
    import numpy as np

    k0, _k1, kind, a, b, line, dist, required = rec
    motion = labels.get(line, (None, None))[1] if line is not None else None
    pos = None
    if tcp is not None and 0 <= k0 < len(tcp) and np.all(np.isfinite(tcp[k0][:3, 3])):
        pos = tuple(round(float(x), 1) for x in tcp[k0][:3, 3])
    dt = float(getattr(part, "dt_s", 0.016))
    return Contact(kind=str(kind), body=str(a), other=str(b), distance_mm=None if dist is None else float(dist),
                   required_mm=float(required), motion=None if motion is None else str(motion), tcp_mm=pos,
                   time_s=round(k0 * dt, 3))


def _tool_slack(world: Any, robot: str, seam: Any, out: SeamRecheck) -> None:
    import numpy as np

    from olp_core.collision.tool_clearance import tool_slack_mm, worst_tool_body
    from olp_core.plan.tool_filter import weld_poses_mm

    poses = [p for _, p in weld_poses_mm(seam)]
    slack = tool_slack_mm(world, robot, poses)
    if not len(slack) or not np.isfinite(slack).any():
        return
    k = int(np.argmin(slack))
    label, s, plate = worst_tool_body(world, robot, poses[k])
    out.tool_body, out.tool_plate = label, plate
    if s < -900.0:  # touching: the clearance and 1 m (tool_slack_mm)
        out.tool_touches = True
    else:
        out.min_tool_slack_mm = round(float(s), 2)
