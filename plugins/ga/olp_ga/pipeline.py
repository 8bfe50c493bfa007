"""The sequencers' work inside an olp run: seams → problems → solutions → :class:`Sequence`.

Units: positions mm, joints degrees, ``time`` seconds. See the README for the keys of
``Sequence.details``.
"""

from __future__ import annotations

import time

import numpy as np

from olp_core.domain import RobotSequence, Seam, SeamSet, SeamVisit, Sequence
from olp_core.errors import UserInputError
from olp_core.sequencing.costs import entry_exit, travel_mm, weld_mm
from olp_core.sequencing.zones import robot_for_seam, seam_x_mm
from olp_ga.allot import balanced_allotment
from olp_ga.metrics import JOINT_METRICS, UNITS, cost_matrix
from olp_ga.problem import TaskProblem, order_cost
from olp_ga.solve import Solution, solve_tasks


def _endpoints(seam: Seam) -> list:
    pts = [seam.points[0]]
    if len(seam.points) > 1 and tuple(seam.points[-1].position) != tuple(seam.points[0].position):
        pts.append(seam.points[-1])
    return pts


def build_problem(seams: list[Seam], options, ctx, robot: str | None = None) -> tuple[TaskProblem, bool]:
    """The ordering problem of ``seams`` for one robot.

    Returns the problem and whether its last task is the home position.
    """
    metric = options.metric
    coords, mu, entry, exit_ = [], [], [], []
    for s in seams:
        eps = _endpoints(s)
        for p in eps:
            if metric in JOINT_METRICS:
                if p.joints_deg is None:
                    raise UserInputError(
                        f"metric {metric} needs joint configurations: seam {s.id!r} has a teaching point without "
                        "joints_deg (give joint-space tasks, or use metric euclidean)")
                coords.append(list(p.joints_deg))
            else:
                coords.append(list(p.position))
            mu.append(options.regions.get(s.id, 0.0))
        entry.append(len(coords) - len(eps))
        exit_.append(len(coords) - 1)
    home = False
    if options.home_mm is not None:
        if metric in JOINT_METRICS:
            ctx.warn(f"home_mm is ignored by metric {metric} (it needs a joint configuration)")
        else:
            coords.append(list(options.home_mm))
            mu.append(0.0)
            entry.append(len(coords) - 1)
            exit_.append(len(coords) - 1)
            home = True
    if metric in JOINT_METRICS and len({len(c) for c in coords}) > 1:
        raise UserInputError(f"metric {metric}: the seams' joint configurations have different lengths")
    speeds = accels = None
    if metric == "time":
        mount = ctx.cell.robot(robot) if robot else ctx.cell.robots[0]
        try:
            model = ctx.robot_model(mount.model)
        except KeyError:
            raise UserInputError(f"metric time needs the robot model {mount.model!r}, "
                                 "which is not registered") from None
        speeds, accels = model.max_speed_deg_s, model.max_accel_deg_s2
        if coords and len(coords[0]) != len(speeds):
            raise UserInputError(f"metric time: joint configurations have {len(coords[0])} values but robot model "
                                 f"{model.name!r} has {len(speeds)} joints")
    E = cost_matrix(metric, np.asarray(coords, float), max_speed_deg_s=speeds, max_accel_deg_s2=accels,
                    region_mu=np.asarray(mu), weight_lambda=options.region_lambda)
    problem = TaskProblem(E, np.asarray(entry), np.asarray(exit_), closed=options.path == "closed",
                          start=len(entry) - 1 if home else None)
    return problem, home


def _solve(name: str, options, problem: TaskProblem, seed: int) -> Solution:
    if name == "sa":
        from olp_ga.anneal import AnnealSettings

        s = AnnealSettings(options.temperature, options.chain_length, options.alpha, options.repeat,
                           max_chains=options.max_chains)
        return solve_tasks(problem, mode="sa", seed=seed, anneal_settings=s)
    if options.mode == "paper":
        from olp_ga.paper import PaperSettings

        s = PaperSettings(options.population, options.crossover_rate, options.mutation_rate, options.generations,
                          options.repeat, options.bias)
        return solve_tasks(problem, mode="paper", seed=seed, paper=s)
    return solve_tasks(problem, mode="default", seed=seed, exact_max_nodes=options.exact_max_nodes,
                       exact_time_s=options.exact_time_s)


def _visits(seams: list[Seam], sol: Solution, home: bool) -> list[SeamVisit]:
    out = []
    for t, r in zip(sol.order, sol.reversed):
        if home and t == len(seams):
            continue
        out.append(SeamVisit(seam=seams[t].id, reversed=bool(r)))
    return out


def _gantry_u(x: float, zones: list[tuple[float, float]]) -> float:
    """Position along the gantry in zone units (zone r spans [r, r+1]) for eq. 14."""
    for r, (a, b) in enumerate(zones):
        if a <= x <= b:
            return r + (x - a) / (b - a)
        if x < a:
            return float(r)
    return float(len(zones))


def _paper_multi(options, seams: list[Seam], ctx) -> tuple[dict[str, list[Seam]], dict[str, Solution]]:
    """Seed 1's chromosome with cut points across all gantry robots (paper mode)."""
    from olp_ga.paper import MultiRobotSetup, PaperSettings, paper_ga

    zoned = sorted((r for r in ctx.cell.robots if r.zone is not None), key=lambda r: r.zone.x_min_mm)
    names = [r.name for r in zoned]
    if options.path == "closed" or options.home_mm is not None:
        ctx.warn("paper mode with several robots plans open paths per robot without a home position")
    opts = options.model_copy(update={"path": "open", "home_mm": None})
    problem, _ = build_problem(seams, opts, ctx, names[0])
    zones = [(r.zone.x_min_mm, r.zone.x_max_mm) for r in zoned]
    x = np.array([seam_x_mm(s) for s in seams])
    span = ctx.cell.gantry.span_x_mm if ctx.cell.gantry else (-np.inf, np.inf)
    initial = np.array([names.index(robot_for_seam(s, ctx.cell)) for s in seams])
    allowed = np.zeros((len(seams), len(zoned)), bool)
    for r, (a, b) in enumerate(zones):
        allowed[:, r] = (initial == r) | ((x >= a - options.transfer_mm) & (x <= b + options.transfer_mm)
                                          & (x >= span[0]) & (x <= span[1]))
    ext = [(min(p.position[0] for p in s.points), max(p.position[0] for p in s.points)) for s in seams]
    setup = MultiRobotSetup(np.array([_gantry_u(v, zones) for v in x]), allowed,
                            np.array([s.length_mm for s in seams]), np.array([e[0] for e in ext]),
                            np.array([e[1] for e in ext]), initial)
    st = PaperSettings(options.population, options.crossover_rate, options.mutation_rate, options.generations,
                       options.repeat, options.bias)
    t0 = time.perf_counter()
    res = paper_ga(problem, ctx.seed, st, setup)
    secs = time.perf_counter() - t0
    groups: dict[str, list[Seam]] = {r.name: [] for r in ctx.cell.robots}
    sols: dict[str, Solution] = {}
    for r, name in enumerate(names):
        a, b = int(res.cuts[r]), int(res.cuts[r + 1])
        part = res.order[a:b].tolist()
        rv = res.reversed[a:b].tolist()
        groups[name] = [seams[i] for i in part]
        sub = TaskProblem(problem.E, problem.entry[part], problem.exit[part]) if part else None
        c = order_cost(sub, list(range(len(part))), rv) if part else 0.0
        sols[name] = Solution(list(range(len(part))), [bool(v) for v in rv], c, False, secs, "paper-ga",
                              res.best, res.mean, res.generations)
    return groups, sols


def _sum_histories(hs: list[list[float]]) -> list[float]:
    hs = [h for h in hs if h]
    if not hs:
        return []
    n = max(len(h) for h in hs)
    return [float(sum(h[min(i, len(h) - 1)] for h in hs)) for i in range(n)]


def run_sequencer(name: str, options, seams: SeamSet, ctx) -> Sequence:
    """Sequence ``seams`` per robot of ``ctx.cell``; see the README for ``details``."""
    t0 = time.perf_counter()
    seq_name = name if name == "sa" else f"ga-{options.mode}"
    by_id = seams.by_id()
    all_seams = list(seams.seams)
    zoned = [r for r in ctx.cell.robots if r.zone is not None]
    multi = len(ctx.cell.robots) > 1
    paper_multi = name == "ga" and options.mode == "paper" and multi and len(zoned) == len(ctx.cell.robots)
    allot_info: dict = {}
    if paper_multi:
        groups, sols = _paper_multi(options, all_seams, ctx)
        homes = {r: False for r in groups}
        allot_info = {"balanced": True, "note": "paper GA: cut points and eq. 14 mutation move work across layers"}
    else:
        al = balanced_allotment(all_seams, ctx.cell, options.transfer_mm, options.balance)
        groups = al.groups
        allot_info = {"balanced": al.balanced, "moved": al.moved, "note": al.note}
        sols, homes = {}, {}
        for robot, owned in groups.items():
            if not owned:
                continue
            problem, home = build_problem(owned, options, ctx, robot)
            sols[robot] = _solve(name, options, problem, ctx.seed)
            homes[robot] = home
    robots_out, per_robot = [], {}
    total = 0.0
    for mount in ctx.cell.robots:
        robot = mount.name
        owned = groups.get(robot, [])
        if not owned:
            robots_out.append(RobotSequence(robot=robot))
            continue
        sol = sols[robot]
        visits = _visits(owned, sol, homes.get(robot, False))
        w, tr = weld_mm(visits, by_id), travel_mm(visits, by_id)
        total += sol.cost
        robots_out.append(RobotSequence(robot=robot, visits=visits, weld_mm=w, travel_mm=tr))
        per_robot[robot] = {"seams": len(visits), "cost": sol.cost, "optimal": sol.optimal, "method": sol.method,
                            "generations": sol.generations, "weld_mm": w, "travel_mm": tr,
                            "makespan_mm": w + tr}
    details: dict = {
        "mode": "sa" if name == "sa" else options.mode,
        "unit": UNITS[options.metric],
        "optimal": bool(per_robot) and all(v["optimal"] for v in per_robot.values()),
        "convergence": {"best": _sum_histories([s.best for s in sols.values()]),
                        "mean": _sum_histories([s.mean for s in sols.values()])},
        "robots": per_robot,
        "allotment": allot_info,
        "makespan_mm": max((v["makespan_mm"] for v in per_robot.values()), default=0.0),
        "travel_mm": sum(v["travel_mm"] for v in per_robot.values()),
    }
    if paper_multi:
        # one chromosome for all robots: its history is the fitness (makespan), not a sum
        first = next(iter(sols.values()), None)
        details["convergence"] = {"best": first.best if first else [], "mean": first.mean if first else []}
    used = [r for r in per_robot]
    if multi and len(used) > 1 and options.compare_single_robot:
        single_opts = options
        problem, home = build_problem(all_seams, single_opts, ctx, ctx.cell.robots[0].name)
        sol1 = _solve(name, options, problem, ctx.seed)
        v1 = _visits(all_seams, sol1, home)
        tr1 = travel_mm(v1, by_id)
        details.update({
            "single_robot_cost": sol1.cost,
            "single_robot_travel_mm": tr1,
            "single_robot_makespan_mm": weld_mm(v1, by_id) + tr1,
            "multi_robot_max_travel_mm": max(v["travel_mm"] for v in per_robot.values()),
            "single_robot_convergence": {"best": sol1.best, "mean": sol1.mean},
        })
    pictures = []
    if options.pictures and per_robot:
        from olp_ga.pictures import convergence_png, paths_png

        conv = details["convergence"]
        p = ctx.output_path("sequence", "convergence.png")
        convergence_png(p, conv["best"], conv["mean"], title=f"{seq_name}: best and mean per generation",
                        unit=details["unit"] if not paper_multi else "mm (makespan fitness)")
        pictures.append(ctx.relative(p))
        drawn = []
        for rs in robots_out:
            welds = []
            for v in rs.visits:
                a, b = entry_exit(by_id[v.seam], v.reversed)
                welds.append(((a[0], a[1]), (b[0], b[1])))
            if welds:
                drawn.append({"name": rs.robot, "welds": welds})
        zones = [(r.name, r.zone.x_min_mm, r.zone.x_max_mm) for r in ctx.cell.robots if r.zone is not None]
        p = ctx.output_path("sequence", "paths.png")
        paths_png(p, drawn, zones if multi else None, title=f"{seams.block}: weld order per robot (top view)")
        pictures.append(ctx.relative(p))
    details["pictures"] = pictures
    details["seconds"] = time.perf_counter() - t0
    return Sequence(sequencer=name, metric=options.metric, cost=total, robots=robots_out, optimal=details["optimal"],
                    files=pictures, details=details)
