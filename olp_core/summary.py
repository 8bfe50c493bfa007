"""``summary.json``: what a run did, in a stable, documented shape.

Keys (later stages add theirs; these stay): ``job``, ``seed``, ``stages`` (each
``stage``, ``use``, ``plugin``, ``seconds``, ``rerun``, ``implied``), ``block``, ``floor``
(a job of several blocks: ``members``, the blocks on the floor with their poses, and
``left_off``, each with its ``reason``), ``seams`` (``count``,
``by_class``, ``by_case``), ``robots`` (per robot: ``seams``, ``weld_mm``,
``travel_mm``, ``cycle_time_s`` (the controller's when it executed the program, else the
check stage's simulation), ``joint_travel_deg``, reachability), ``sequence``,
``plan`` (per robot the seams programmed, the seams left out and why), ``programs``
(paths relative to the output folder), ``files``, ``sections`` (each implementation's own
figures, by the section's key: :mod:`olp_core.sections`), ``warnings``.

With a plan: ``manual_welding`` (the seams no robot program welds, with their reasons:
:mod:`olp_core.manual_list`), ``manual_welding_frame``, ``robot_welded_share`` (0–1 of the
weld length), ``seams_achieved``, ``seams_total``, ``weld_mm_robot``, ``weld_mm_manual``.
Always: the run's status (:func:`olp_core.run_status.run_status`): ``ok``, ``exit_code``,
``allow_issues``, ``checked``, ``controller_ran``, ``problems``.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

from olp_core.context import StageContext
from olp_core.jobs import LoadedJob


def _r(x: float | None, nd: int = 1) -> float | None:
    return None if x is None else round(float(x), nd)


def build_summary(loaded: LoadedJob, ctx: StageContext, st: Any, timings: list,
                  sections: list | None = None, *, manual: Any = None, allow_issues: bool = False) -> dict[str, Any]:
    """``summary.json`` of a run: ``st`` is the run's PipelineState, ``sections`` the
    implementations' report sections, ``manual`` the run's
    :class:`~olp_core.manual_list.ManualList` (``None`` without a plan), ``allow_issues``
    whether problems still exit 0."""
    from olp_core.run_status import run_status

    out: dict[str, Any] = {
        "job": loaded.job.name,
        "job_file": str(loaded.path),
        "seed": ctx.seed,
        "stages": [
            {"stage": t.stage, "use": t.use, "plugin": t.plugin, "seconds": round(t.seconds, 4), "rerun": t.rerun,
             "implied": t.implied}
            for t in timings
        ],
    }
    if st.block is not None:
        b = st.block
        out["block"] = {"name": b.name, "joints": len(b.joints), "welds": len(b.welds()),
                        "weld_length_mm": _r(sum(w.length_mm for w in b.welds())),
                        "plates": len(b.geometry.meshes)}
        if b.members or b.left_off:
            out["floor"] = {"members": [m.model_dump(mode="json") for m in b.members],
                            "left_off": [m.model_dump(mode="json") for m in b.left_off]}
    if st.seams is not None:
        seams = st.seams.seams
        out["seams"] = {
            "count": len(seams),
            "by_class": dict(sorted(Counter(s.geometry_class.value for s in seams).items())),
            "by_case": dict(sorted(Counter(str(s.torch_case) if s.torch_case else "none" for s in seams).items())),
            "length_mm": _r(sum(s.length_mm for s in seams)),
        }
    robots: dict[str, dict[str, Any]] = {r.name: {"robot": r.name, "model": r.model} for r in ctx.cell.robots}
    if st.sequence is not None:
        seq = st.sequence
        out["sequence"] = {"sequencer": seq.sequencer, "metric": seq.metric, "cost": _r(seq.cost, 3),
                           "optimal": seq.optimal}
        for r in seq.robots:
            robots.setdefault(r.robot, {"robot": r.robot}).update(
                seams=len(r.visits), weld_mm=_r(r.weld_mm), travel_mm=_r(r.travel_mm))
    if st.plan is not None:
        plan = st.plan
        out["plan"] = {"planner": plan.planner,
                       "robots": {r.robot: {"seams": len(r.seams), "steps": len(r.program.steps)} for r in plan.robots},
                       "skipped": [x.model_dump() for x in plan.skipped],
                       "untouched": [x.model_dump() for x in plan.untouched]}
    if st.check is not None:
        for r in st.check.robots:
            robots.setdefault(r.robot, {"robot": r.robot}).update(
                points=r.points, reachable=r.reachable, unreachable=len(r.unreachable),
                collisions=len(r.collisions), cycle_time_s=_r(r.cycle_time_s, 2),
                joint_travel_deg=_r(r.joint_travel_deg))
    if st.link is not None:
        for r in st.link.robots:
            d = robots.setdefault(r.robot, {"robot": r.robot})
            d.update(executed=r.executed, lines_executed=r.lines_executed, controller_errors=r.errors,
                     executed_cycle_time_s=_r(r.cycle_time_s, 2))
            if r.executed and r.cycle_time_s is not None:
                d["cycle_time_s"] = _r(r.cycle_time_s, 2)  # what the controller measured wins
    out["robots"] = list(robots.values())
    files: list[str] = []
    if st.programs is not None:
        out["programs"] = [f for w in st.programs.written for f in w.files]
        files += out["programs"]
    else:
        out["programs"] = []
    if st.sequence is not None:
        files += list(st.sequence.files)
    for art in (st.check, st.scene):
        if art is not None:
            files += list(art.files)
    if st.link is not None:
        files += [r.trace_file for r in st.link.robots if r.trace_file]
    if manual is not None:
        from olp_core.manual_list import CSV_FILE, MARKDOWN_FILE

        out.update(manual.summary_fields())
        files += [CSV_FILE, MARKDOWN_FILE]
    out["files"] = files
    out["sections"] = {x.key: x.data for x in sections or []}
    out["warnings"] = list(ctx.warnings)
    out.update(run_status(st.check, st.link, allow_issues=allow_issues))
    return out
