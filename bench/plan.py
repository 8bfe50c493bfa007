"""Planning time of the verified plan stage per seam visit and per block (not a test).

Runs a job's ``read``, ``classify`` and ``sequence`` stages, then its ``plan`` stage (the
``standard`` planner: plan → verify → repair per seam visit) robot by robot, timing every
visit from the planner's progress callback, and prints per robot: seams, kept (nominal /
repaired), on the manual list, attitudes tried, the robot-welded share of weld length,
and the planning seconds per visit (mean, worst) and in all.

Usage: python bench/plan.py [JOB ...]   (default: jobs/fr65.yaml)
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _stage(plugins, spec, kind: str):
    cls = plugins.registry.get(kind, spec.use).impl
    return cls(cls.Options(**(spec.options or {})))


def bench_job(job_path: Path) -> list[list[str]]:
    from olp_core.context import StageContext
    from olp_core.jobs import load_job
    from olp_core.plan.verified import verified_plan
    from olp_core.plugins import load_plugins
    from olp_core.stages import ClassifyInputs, ReadInputs, SequenceInputs

    job = load_job(job_path)
    plugins = load_plugins()
    stages = {s.stage: s for s in job.job.stages}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        ctx = StageContext(cell=job.job.cell, out_dir=Path(tmp), job_dir=job_path.parent, plugins=plugins,
                           job_name=job.job.name, seed=job.job.seed)
        block = _stage(plugins, stages["read"], "cad_reader").run(ReadInputs(ctx.resolve(stages["read"].input)), ctx)
        seams = _stage(plugins, stages["classify"], "geometry_classifier").run(ClassifyInputs(block), ctx)
        sequence = _stage(plugins, stages["sequence"], "sequencer").run(SequenceInputs(seams), ctx)
        planner = _stage(plugins, stages["plan"], "planner")
        length = {s.id: s.length_mm for s in seams.seams}
        for rs in sequence.robots:
            ticks: list[float] = []
            ctx.progress = lambda desc, done=None, total=None, t=ticks: t.append(time.perf_counter())  # type: ignore
            one = sequence.model_copy(update={"robots": [rs]})
            t0 = time.perf_counter()
            plan = verified_plan(block, seams, one, ctx, planner.options)
            total = time.perf_counter() - t0
            per = [b - a for a, b in zip(ticks, ticks[1:])]
            kept = [s for r in plan.robots for s in r.seams]
            repaired = sum(1 for s in kept if s.attitude not in (None, "nominal"))
            all_mm = sum(length[v.seam] for v in rs.visits)
            manual_mm = sum(length[s.seam] for s in plan.skipped)
            share = 1.0 - manual_mm / all_mm if all_mm else 1.0
            rows.append([job.job.name, rs.robot, str(len(rs.visits)), str(len(kept) - repaired), str(repaired),
                         str(len(plan.skipped)), str(sum(s.attempts for s in kept)), f"{share:.3f}",
                         f"{sum(per) / len(per):.2f}" if per else "—", f"{max(per):.2f}" if per else "—",
                         f"{total:.1f}"])
    return rows


def main(argv: list[str]) -> None:
    jobs = [Path(a) for a in argv] or [ROOT / "jobs" / "fr65.yaml"]
    head = ["job", "robot", "seams", "nominal", "repaired", "manual", "tried", "robot-welded share",
            "s/visit mean", "s/visit worst", "s total"]
    rows = [r for j in jobs for r in bench_job(j.resolve())]
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
    print("  ".join(h.rjust(w) for h, w in zip(head, widths)))
    for r in rows:
        print("  ".join(c.rjust(w) for c, w in zip(r, widths)))


if __name__ == "__main__":
    main(sys.argv[1:])
