"""One robot against three on fr65 (seed 1 Fig. 18): the cell's cycle time (not a test).

Runs a job's read, classify, sequence, plan and check stages twice: with the job's own cell,
and with the same gantry carrying one robot whose zone is the gantry's whole X span. Prints
per robot the seams, the weld length and the check stage's cycle time, and the cell's cycle
time (the longest robot's), s.

Usage: python bench/cell_robots.py [JOB] [--verify]
       (default: jobs/fr65.yaml; --verify plans with the plan stage's verify on, which takes
       minutes per robot; without it the plan is the nominal one, the same for both cells)
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _stage(plugins, spec, kind: str, **extra):
    cls = plugins.registry.get(kind, spec.use).impl
    return cls(cls.Options(**{**(spec.options or {}), **extra}))


def run_cell(job, cell, verify: bool) -> list[list[str]]:
    from olp_core.context import StageContext
    from olp_core.plugins import load_plugins
    from olp_core.stages import CheckInputs, ClassifyInputs, PlanInputs, ReadInputs, SequenceInputs

    plugins = load_plugins()
    st = {s.stage: s for s in job.job.stages}
    with tempfile.TemporaryDirectory() as tmp:
        ctx = StageContext(cell=cell, out_dir=Path(tmp), job_dir=job.path.parent, plugins=plugins,
                           job_name=job.job.name, seed=job.job.seed)
        t0 = time.perf_counter()
        block = _stage(plugins, st["read"], "cad_reader").run(ReadInputs(ctx.resolve(st["read"].input)), ctx)
        seams = _stage(plugins, st["classify"], "geometry_classifier").run(ClassifyInputs(block), ctx)
        seq = _stage(plugins, st["sequence"], "sequencer").run(SequenceInputs(seams), ctx)
        plan = _stage(plugins, st["plan"], "planner", verify=verify).run(PlanInputs(block, seams, seq), ctx)
        check = _stage(plugins, st["check"], "checker", trajectory="none").run(
            CheckInputs(block, seams, seq, plan), ctx)
        wall = time.perf_counter() - t0
    length = {s.id: s.length_mm for s in seams.seams}
    kept = {r.robot: [s.seam for s in r.seams] for r in plan.robots}
    rows = []
    for r in check.robots:
        mine = kept.get(r.robot, [])
        rows.append([r.robot, str(len(mine)), f"{sum(length[s] for s in mine):,.0f}", f"{r.cycle_time_s:,.1f}",
                     str(len(r.collisions)), str(len(r.unreachable))])
    cell_s = max(r.cycle_time_s for r in check.robots)
    rows.append(["cell", str(sum(len(v) for v in kept.values())), "", f"{cell_s:,.1f}", "", f"({wall:.0f} s wall)"])
    return rows


def main(argv: list[str]) -> None:
    from olp_core.jobs import load_job

    verify = "--verify" in argv
    args = [a for a in argv if not a.startswith("--")]
    job = load_job(Path(args[0]) if args else ROOT / "jobs" / "fr65.yaml")
    cell3 = job.job.cell
    first = cell3.robots[0]
    span = cell3.gantry.span_x_mm if cell3.gantry is not None else None
    zone = None if span is None else first.zone.model_copy(update={"x_min_mm": span[0], "x_max_mm": span[1]})
    cell1 = cell3.model_copy(update={"robots": [first.model_copy(update={"zone": zone})]})
    print(f"{job.job.name}: plan {'verified' if verify else 'nominal (verify off)'}")
    print(f"{'cell':<10} {'robot':<6} {'seams':>6} {'weld mm':>10} {'cycle s':>10} {'collisions':>11} {'unreach.':>9}")
    for label, cell in ((f"{len(cell3.robots)} robots", cell3), ("1 robot", cell1)):
        for row in run_cell(job, cell, verify):
            print(f"{label:<10} {row[0]:<6} {row[1]:>6} {row[2]:>10} {row[3]:>10} {row[4]:>11} {row[5]:>9}")


if __name__ == "__main__":
    main(sys.argv[1:])
