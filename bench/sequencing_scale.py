"""Default mode at scale (issue 12): fr65's sequence stage, open seam instances, 1,000 seams, 3,000 points.

Prints one table: instance, n (tasks), wall and CPU seconds of default mode, its cost,
the reference cost and the gap to it. References:

- fr65's robots: the optimum proven by the integer programme (``--prove``; 8–25 s a
  robot), else LKH-3;
- every other instance: LKH-3 through elkai (``pip install olp-ga[bench]``), on the
  same closed-tour node model as our solver (dummy node for the open path, forced seam
  edges, +M elsewhere) scaled to integers, its tour re-costed in floating point;
  ``runs=10`` up to 150 seams, ``runs=1`` beyond (LKH-3 needs about 60 s on 1,000
  seams and 900 s on 3,000 points here). The large instances' LKH-3 costs are kept in
  ``bench/sequencing_reference.json``, written by ``--refresh`` (instances are drawn
  from fixed seeds, so the file holds what LKH-3 returned for them, and the commands).

fr65's stage runs as in ``jobs/fr65.yaml`` (three robots, the single-robot
comparison, the two pictures); its time is the stage's ``details.seconds``.

Wall time counts what other processes on the machine take from us; CPU time
(``time.process_time``) does not. Default mode's compiled search is loaded (or
compiled) first, so the times are those of a warm process.

Run: ``python bench/sequencing_scale.py [--quick] [--prove] [--refresh]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent
REFERENCE = ROOT / "sequencing_reference.json"
sys.path.insert(0, str(ROOT))

from sequencing import _dist, _seam_ends, warm_up  # noqa: E402


def lkh3(problem, runs: int) -> tuple[float, float]:
    """(cost, seconds) of LKH-3 (elkai) on the node model of ``problem``."""
    import elkai

    from olp_ga.problem import node_model, order_cost, tasks_from_tour, tour_is_feasible

    nm = node_model(problem)
    D = np.round(nm.CM * (1e6 / nm.CM.max())).astype(int).tolist()
    t0 = time.perf_counter()
    tour = np.asarray(elkai.DistanceMatrix(D).solve_tsp(runs=runs)[:-1])
    dt = time.perf_counter() - t0
    if not tour_is_feasible(nm, tour):
        return float("nan"), dt
    return order_cost(problem, *tasks_from_tour(nm, tour)), dt


def large_instances():
    """(name, problem): 1,000 random open seams (10 m square) and 3,000 random open points."""
    from olp_ga.problem import TaskProblem

    yield "seams-1000 (dir., open, mm)", TaskProblem.from_seams(_seam_ends(np.random.default_rng(1), 1000))
    pts = np.random.default_rng(1).uniform(0, 10000, (3000, 2))
    yield "points-3000 (open, mm)", TaskProblem.from_points(_dist(pts))


def open_seam_instances(count: int):
    from olp_ga.problem import TaskProblem

    for inst in range(1, count + 1):
        yield f"seams-150 rng {inst} (dir., open, mm)", TaskProblem.from_seams(
            _seam_ends(np.random.default_rng(inst), 150))


def timed_default(problem, seed: int = 0):
    from olp_ga.solve import solve_tasks

    c0 = time.process_time()
    s = solve_tasks(problem, mode="default", seed=seed, exact_max_nodes=0)
    return s, time.process_time() - c0


def fr65_seams_context(tmp: Path):
    """A stage context of ``jobs/fr65.yaml`` with its block read and its seams classified."""
    from olp_core.context import StageContext
    from olp_core.jobs import load_job
    from olp_core.plugins import load_plugins

    job = load_job(ROOT.parent / "jobs" / "fr65.yaml")
    plugins = load_plugins()
    ctx = StageContext(cell=job.job.cell, out_dir=tmp, job_dir=ROOT.parent / "jobs", plugins=plugins,
                       job_name="fr65", seed=job.job.seed)
    stages = {s.stage: s for s in job.job.stages}
    read = stages["read"]
    reader_cls = plugins.registry.get("cad_reader", read.use).impl
    ctx.state.read = reader_cls(reader_cls.Options(**(read.options or {}))).read(ctx.resolve(read.input), ctx)
    cls_ = plugins.registry.get("geometry_classifier", stages["classify"].use).impl
    ctx.state.classify = cls_(cls_.Options()).classify(ctx.state.read, ctx)
    return ctx


def fr65_rows(prove: bool):
    """Rows for fr65: the whole sequence stage, then each robot's order against its reference."""
    from olp_ga.allot import balanced_allotment
    from olp_ga.exact import ilp_tour
    from olp_ga.pipeline import build_problem
    from olp_ga.problem import node_model
    from olp_ga.sequencers import GaSequencer

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        ctx = fr65_seams_context(Path(tmp))
        seams = ctx.state.classify
        opts = GaSequencer.Options()
        c0 = time.process_time()
        seq = GaSequencer(opts).sequence(seams, ctx)
        cpu = time.process_time() - c0
        d = seq.details
        rows.append(("fr65 sequence stage (3 robots, 1-robot comparison, pictures)", len(seams.seams),
                     d["seconds"], cpu, seq.cost, float("nan"), "", ""))
        al = balanced_allotment(list(seams.seams), ctx.cell, opts.transfer_mm, opts.balance)
        for robot, owned in al.groups.items():
            if not owned:
                continue
            problem, _ = build_problem(owned, opts, ctx, robot)
            got = d["robots"][robot]["cost"]
            if prove:
                _, ref, proven = ilp_tour(node_model(problem), time_limit_s=120.0)
                src = "proven optimum (ILP)" if proven else "ILP (not proven)"
            else:
                ref, _ = lkh3(problem, 10)
                src = "LKH-3 runs=10"
            rows.append((f"fr65 {robot}", len(owned), float("nan"), float("nan"), got, ref, src,
                         d["robots"][robot]["method"]))
        problem, _ = build_problem(list(seams.seams), opts, ctx, ctx.cell.robots[0].name)
        ref, _ = lkh3(problem, 10)
        rows.append(("fr65 one robot (comparison)", len(seams.seams), float("nan"), float("nan"),
                     d["single_robot_cost"], ref, "LKH-3 runs=10", ""))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fr65 and three 150-seam instances only")
    ap.add_argument("--prove", action="store_true", help="prove fr65's per-robot optima by the ILP")
    ap.add_argument("--refresh", action="store_true", help="recompute the large instances' LKH-3 costs (≈ 20 min)")
    args = ap.parse_args()
    from rich.console import Console
    from rich.table import Table

    con = Console(width=160)
    con.print(f"default mode's compiled search ready in {warm_up():.2f} s")
    rows = fr65_rows(args.prove)
    for name, problem in open_seam_instances(3 if args.quick else 10):
        ref, _ = lkh3(problem, 10)
        s, cpu = timed_default(problem)
        rows.append((name, problem.k, s.seconds, cpu, s.cost, ref, "LKH-3 runs=10", s.method))
    if not args.quick:
        refs = json.loads(REFERENCE.read_text()) if REFERENCE.is_file() and not args.refresh else {}
        for name, problem in large_instances():
            if name not in refs:
                cost, secs = lkh3(problem, 1)
                refs[name] = {"lkh3_runs1": cost, "seconds": round(secs, 1),
                              "command": "python bench/sequencing_scale.py --refresh"}
                REFERENCE.write_text(json.dumps(refs, indent=2) + "\n")
            s, cpu = timed_default(problem)
            rows.append((name, problem.k, s.seconds, cpu, s.cost, refs[name]["lkh3_runs1"], "LKH-3 runs=1",
                         s.method))
    table = Table(title="default mode at scale (gap to the reference)")
    for c in ("instance", "n", "wall s", "cpu s", "cost", "reference", "gap %", "reference is", "method"):
        table.add_column(c, justify="left" if c in ("instance", "reference is", "method") else "right")
    for name, n, wall, cpu, cost, ref, src, method in rows:
        gap = 100.0 * (cost / ref - 1.0) if np.isfinite(ref) and ref > 0 else float("nan")
        table.add_row(name, str(n), "-" if not np.isfinite(wall) else f"{wall:.2f}",
                      "-" if not np.isfinite(cpu) else f"{cpu:.2f}", f"{cost:.3f}",
                      "-" if not np.isfinite(ref) else f"{ref:.3f}", "-" if not np.isfinite(gap) else f"{gap:+.3f}",
                      src, method)
    con.print(table)


if __name__ == "__main__":
    main()
