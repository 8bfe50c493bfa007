"""The program library's saving on a verified plan (not a test).

Runs a job's ``read``, ``classify`` and ``sequence`` stages, then its ``plan`` stage (the
``standard`` planner, verified) for one robot's visits (the first ``--visits`` of them)
three times: without a library, with a fresh library (the block is stored), and with
that library again (the block is found: every stored attitude tried first). Prints per
run the reuse, seams hinted and kept at the first simulated attempt, seams left as
stored, attempts, the plan seconds, and whether the programs equal the first run's.

Usage: python bench/library.py [JOB] [--robot R1] [--visits N]   (default: jobs/fr65.yaml, R1, all)
Heavy on fr65: run it under the machine's lock (flock /work/heavy.lock nice -n 5 …).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _stage(plugins, spec, kind: str):
    cls = plugins.registry.get(kind, spec.use).impl
    return cls(cls.Options(**(spec.options or {})))


def bench(job_path: Path, robot: str, visits: int | None) -> list[list[str]]:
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
        rs = next(r for r in sequence.robots if r.robot == robot)
        rs = rs.model_copy(update={"visits": rs.visits[:visits] if visits else rs.visits})
        one = sequence.model_copy(update={"robots": [rs]})
        mine = {v.seam for v in rs.visits}
        seams = seams.model_copy(update={"seams": [s for s in seams.seams if s.id in mine]})
        options = _stage(plugins, stages["plan"], "planner").options
        lib = str(Path(tmp) / "library.sqlite")
        first_programs = None
        for run, where in (("without library", None), ("library, first run", lib), ("library, second run", lib)):
            o = options.model_copy(update={"library": where, "workers": 1})
            t0 = time.perf_counter()
            plan = verified_plan(block, seams, one, ctx, o)
            seconds = time.perf_counter() - t0
            progs = [p.model_dump_json() for p in plan.programs]
            first_programs = progs if first_programs is None else first_programs
            kept = [s for r in plan.robots for s in r.seams]
            u = plan.library[0] if plan.library else None
            rows.append([run, "—" if u is None else u.reuse, str(len(rs.visits)), str(len(kept)),
                         str(len(plan.skipped)), "—" if u is None else str(u.hinted),
                         "—" if u is None else str(u.kept_first), "—" if u is None else str(u.left_from_library),
                         str(sum(s.attempts for s in kept)), f"{seconds:.1f}",
                         "yes" if progs == first_programs else "NO"])
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("job", nargs="?", default=str(ROOT / "jobs" / "fr65.yaml"))
    ap.add_argument("--robot", default="R1")
    ap.add_argument("--visits", type=int, default=None)
    a = ap.parse_args()
    head = ["run", "reuse", "visits", "kept", "manual", "hinted", "kept at first attempt", "left as stored",
            "attempts (kept)", "plan s", "programs = run 1"]
    rows = bench(Path(a.job).resolve(), a.robot, a.visits)
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
    print("  ".join(h.rjust(w) for h, w in zip(head, widths)))
    for r in rows:
        print("  ".join(c.rjust(w) for c, w in zip(r, widths)))


if __name__ == "__main__":
    main()
