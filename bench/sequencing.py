"""Side-by-side benchmark of the sequencers (issue 3).

Instances: seed 2's Table II (21 joint configurations, metric l1, open path), random
uniform points (50/100/150, closed tours, mm) and 150 random seams with direction
choice (open path, mm). Solvers: paper mode (seed 2's GA settings), SA (seed 2's
settings), default mode (memetic GA + exact where it runs), the exact solver alone
where it runs, and the peers fast-tsp (MIT) and elkai (LKH-3) when installed
(``pip install olp-ga[bench]``); their rows are skipped otherwise.

Peers get the same closed-tour node model as our solvers (dummy node for open paths,
forced seam edges, +M elsewhere) scaled to integers (fast-tsp: ≤ 65535; elkai: about
10⁶), and their tours are re-costed exactly in floating point.

Default mode's search is compiled by numba on first use and cached; the benchmark
compiles (or loads) it first and prints how long that took, so the table's times are
those of a warm process.

Run: ``python bench/sequencing.py [--quick] [--seed N] [--extra]``.
"""

from __future__ import annotations

import argparse
import time
from importlib import resources

import numpy as np


def _dist(p):
    return np.sqrt(((p[:, None] - p[None]) ** 2).sum(-1))


def instances(seed: int):
    from olp_ga.metrics import joint_l1_matrix
    from olp_ga.problem import TaskProblem

    path = resources.files("olp_ga") / "data" / "seed2_table2.csv"
    q = np.loadtxt(str(path), delimiter=",", comments="#", skiprows=2)[:, 1:]
    yield "table2-l1 (21, open, deg)", TaskProblem.from_points(joint_l1_matrix(q)), 98.751
    rng = np.random.default_rng(seed)
    for n in (50, 100, 150):
        yield (f"uniform-{n} (closed, mm)",
               TaskProblem.from_points(_dist(rng.uniform(0, 1000, (n, 2))), closed=True), None)
    yield "seams-150 (dir., open, mm)", TaskProblem.from_seams(_seam_ends(rng, 150)), None


def _seam_ends(rng, k):
    """Endpoint distances (2k, 2k) of k random seams (100–800 mm) in a 10 m square, mm."""
    ends = []
    for _ in range(k):
        a = rng.uniform(0, 10000, 2)
        d = rng.normal(size=2)
        ends += [a, a + d / np.linalg.norm(d) * rng.uniform(100, 800)]
    return _dist(np.asarray(ends))


def warm_up() -> float:
    """Compile (first run) or load (cached) default mode's search; returns the seconds taken."""
    from olp_ga.problem import TaskProblem
    from olp_ga.solve import solve_tasks

    t0 = time.perf_counter()
    rng = np.random.default_rng(99)
    solve_tasks(TaskProblem.from_seams(_seam_ends(rng, 20)), mode="default", exact_max_nodes=0,
                memetic_options={"max_generations": 1})
    return time.perf_counter() - t0


def extra_open_seams(con, count: int = 10) -> None:
    """Default mode on ``count`` more open 150-seam instances × seeds 0, 1 against LKH-3."""
    from rich.table import Table

    from olp_ga.problem import TaskProblem
    from olp_ga.solve import solve_tasks

    table = Table(title="default mode on open 150-seam instances (gap to elkai LKH-3)")
    for c in ("instance", "seed", "cost", "LKH-3", "gap %", "s"):
        table.add_column(c, justify="left" if c == "instance" else "right")
    gaps, secs = [], []
    for inst in range(1, count + 1):
        problem = TaskProblem.from_seams(_seam_ends(np.random.default_rng(inst), 150))
        peers = dict((n, c) for n, c, _ in peer_rows(problem))
        ref = peers.get("elkai LKH-3 (runs=10)", float("nan"))
        for seed in (0, 1):
            s = solve_tasks(problem, mode="default", seed=seed, exact_max_nodes=0)
            gap = 100.0 * (s.cost / ref - 1.0)
            gaps.append(gap)
            secs.append(s.seconds)
            table.add_row(f"seams-150 rng {inst}", str(seed), f"{s.cost:.3f}", f"{ref:.3f}", f"{gap:+.2f}",
                          f"{s.seconds:.2f}")
    table.caption = (f"gap mean {np.nanmean(gaps):+.3f} %, worst {np.nanmax(gaps):+.3f} %; "
                     f"time mean {np.mean(secs):.2f} s, worst {np.max(secs):.2f} s")
    con.print(table)


def peer_rows(problem):
    """(name, cost, seconds) for the installed peers."""
    from olp_ga.problem import node_model, tasks_from_tour, order_cost, tour_is_feasible

    nm = node_model(problem)
    rows = []
    try:
        import fast_tsp
    except ImportError:
        fast_tsp = None
    try:
        import elkai
    except ImportError:
        elkai = None
    if fast_tsp is not None:
        D = np.round(nm.CM * (65000.0 / nm.CM.max())).astype(int).tolist()
        t0 = time.perf_counter()
        tour = np.asarray(fast_tsp.find_tour(D, duration_seconds=1.0))
        dt = time.perf_counter() - t0
        ok = tour_is_feasible(nm, tour)
        rows.append(("fast-tsp (1 s)", order_cost(problem, *tasks_from_tour(nm, tour)) if ok else float("nan"), dt))
    if elkai is not None:
        D = np.round(nm.CM * (1e6 / nm.CM.max())).astype(int).tolist()
        t0 = time.perf_counter()
        tour = np.asarray(elkai.DistanceMatrix(D).solve_tsp(runs=10)[:-1])
        dt = time.perf_counter() - t0
        ok = tour_is_feasible(nm, tour)
        rows.append(("elkai LKH-3 (runs=10)",
                     order_cost(problem, *tasks_from_tour(nm, tour)) if ok else float("nan"), dt))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="paper GA with 100 generations, SA with 100 chains")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--extra", action="store_true", help="also default mode on 10 more open seam instances x 2 seeds")
    args = ap.parse_args()
    from rich.console import Console
    from rich.table import Table

    from olp_ga.anneal import AnnealSettings
    from olp_ga.paper import PaperSettings
    from olp_ga.problem import node_model
    from olp_ga.solve import solve_tasks

    con = Console()
    con.print(f"default mode's compiled search ready in {warm_up():.2f} s (compiled on the first run, then cached)")
    table = Table(title="olp-ga sequencing benchmark (cost, gap to best known, seconds)")
    for c in ("instance", "solver", "cost", "gap %", "s", "note"):
        table.add_column(c, justify="right" if c in ("cost", "gap %", "s") else "left")
    ps = PaperSettings(generations=100 if args.quick else 200)
    sa = AnnealSettings(max_chains=100 if args.quick else 400)
    for name, problem, paper_value in instances(args.seed):
        rows = []
        s = solve_tasks(problem, mode="paper", seed=args.seed, paper=ps)
        rows.append(("paper GA (500/0.8/0.2)", s.cost, s.seconds, f"{s.generations} gen"))
        s = solve_tasks(problem, mode="sa", seed=args.seed, anneal_settings=sa)
        rows.append(("SA (6000/4000/0.97)", s.cost, s.seconds, f"{s.generations} chains"))
        s = solve_tasks(problem, mode="default", seed=args.seed, exact_max_nodes=0)
        rows.append(("default: memetic GA", s.cost, s.seconds, f"{s.generations} gen"))
        s = solve_tasks(problem, mode="default", seed=args.seed)
        rows.append(("default (+exact)", s.cost, s.seconds, "certified optimum" if s.optimal else "not proven"))
        if node_model(problem).n <= 60:
            try:
                s = solve_tasks(problem, mode="exact", seed=args.seed)
                rows.append(("exact (ILP)", s.cost, s.seconds, "certified optimum"))
            except TimeoutError:
                rows.append(("exact (ILP)", float("nan"), 30.0, "time limit"))
        rows += [(n, c, t, "") for n, c, t in peer_rows(problem)]
        best = np.nanmin([r[1] for r in rows])
        if paper_value is not None:
            from olp_ga.metrics import joint_l2_matrix
            from olp_ga.problem import TaskProblem as _TP, order_cost as _oc

            q = np.loadtxt(str(resources.files("olp_ga") / "data" / "seed2_table2.csv"), delimiter=",",
                           comments="#", skiprows=2)[:, 1:]
            l2 = _oc(_TP.from_points(joint_l2_matrix(q)), range(len(q)))
            rows.append(("paper's own figure", paper_value, float("nan"),
                         f"Table I path 15 col. V; l2 of the paper's order = {l2:.3f}"))
        for solver, cost, secs, note in rows:
            gap = 100.0 * (cost / best - 1.0) if np.isfinite(cost) and best > 0 else float("nan")
            table.add_row(name, solver, f"{cost:.3f}", f"{gap:+.2f}", f"{secs:.2f}" if np.isfinite(secs) else "-",
                          note)
        table.add_section()
    con.print(table)
    if args.extra:
        extra_open_seams(con)


if __name__ == "__main__":
    main()
