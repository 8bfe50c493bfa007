"""The exact packer for small cases: OR-Tools CP-SAT on the heuristic's grid.

:func:`pack_floor_exact` models the same problem as :func:`olp_floor.packing.pack_floor`, on
the same grid (:class:`~olp_floor.grid.Grid`): per block and candidate rotation an optional
box (``NewOptionalFixedSizeIntervalVar`` in X and Y; ``AddNoOverlap2D`` with the keep-outs and
fixed blocks as fixed boxes); per block, rotation and zone the zone's weld as an
``AddElement`` of the box's X into the table of that work over every X
(:meth:`Grid.work_table`: the true weld pieces, whole mm), counted when that rotation is the
one chosen; the cycle as the maximum of the zones' work; and the objective of
:func:`~olp_floor.problem.score_tuple` as one weighted sum whose weights keep its order
strict (blocks placed ≫ weld reached ≫ cycle ≫ compactness). The solution is scored again
like the heuristic's, so the two are compared on one scale.
"""

from __future__ import annotations

import math
import time

from olp_floor.grid import Grid
from olp_floor.packing import unfit_reasons
from olp_floor.problem import FloorProblem, Layout


def pack_floor_exact(problem: FloorProblem, time_limit_s: float = 20.0, seed: int = 0,
                     hint: Layout | None = None) -> Layout:
    """The CP-SAT optimum (or the best found in ``time_limit_s`` of CP-SAT's deterministic
    time; ``status`` says which) of the
    problem, as a :class:`Layout` scored like the heuristic's. ``hint``: a layout to start from."""
    from ortools.sat.python import cp_model

    t0 = time.perf_counter()
    grid = Grid(problem)
    not_fit = unfit_reasons(grid)
    names = [b.name for b in grid.movable if b.name not in not_fit]
    g, m = grid.g, grid.m
    model = cp_model.CpModel()
    total = int(sum(round(w.length_mm) for b in grid.movable for w in b.welds)) + len(grid.movable) + 1
    wt = int((grid.W + grid.H) * g) + 1
    wr = wt * (total + int(grid.fixed_work.sum()) + 1)
    wnf = wr * (total + 1)
    xs_iv, ys_iv = [], []
    for o in grid.obstacles:
        xs_iv.append(model.NewFixedSizeIntervalVar(o.x, o.w, "ox"))
        ys_iv.append(model.NewFixedSizeIntervalVar(o.y, o.h, "oy"))
    zone_terms: list[list] = [[] for _ in grid.zones]
    reached_terms = []
    ex = model.NewIntVar(0, int((grid.W) * g), "ex")
    ey = model.NewIntVar(0, int((grid.H) * g), "ey")
    model.Add(ex >= math.ceil(grid.fixed_extent[0]))
    model.Add(ey >= math.ceil(grid.fixed_extent[1]))
    present, choice = {}, {}
    for n in names:
        lits = []
        for k, gs in enumerate(grid.shapes[n]):
            if gs.w > grid.W or gs.h > grid.H:
                continue
            r = model.NewBoolVar(f"r_{n}_{k}")
            x = model.NewIntVar(0, grid.W - gs.w, f"x_{n}_{k}")
            y = model.NewIntVar(0, grid.H - gs.h, f"y_{n}_{k}")
            xs_iv.append(model.NewOptionalFixedSizeIntervalVar(x, gs.w, r, f"ix_{n}_{k}"))
            ys_iv.append(model.NewOptionalFixedSizeIntervalVar(y, gs.h, r, f"iy_{n}_{k}"))
            model.Add(ex >= (x + gs.w - m) * int(g)).OnlyEnforceIf(r)
            model.Add(ey >= (y + gs.h - m) * int(g)).OnlyEnforceIf(r)
            table = grid.work_table(n, gs)
            for z in range(len(grid.zones)):
                column = [int(round(v)) for v in table[: grid.W - gs.w + 1, z]]
                if not any(column):
                    continue
                raw = model.NewIntVar(0, max(column), f"t_{n}_{k}_{z}")
                model.AddElement(x, column, raw)
                on = model.NewIntVar(0, max(column), f"w_{n}_{k}_{z}")
                model.Add(on == raw).OnlyEnforceIf(r)
                model.Add(on == 0).OnlyEnforceIf(r.Not())
                zone_terms[z].append(on)
                reached_terms.append(on)
            lits.append(r)
            choice[(n, k)] = (r, x, y)
        pres = model.NewBoolVar(f"p_{n}")
        model.Add(sum(lits) == pres)
        present[n] = pres
    model.AddNoOverlap2D(xs_iv, ys_iv)
    cycle = model.NewIntVar(0, total + int(grid.fixed_work.sum()) + 1, "cycle")
    for z, terms in enumerate(zone_terms):
        model.Add(cycle >= sum(terms) + int(round(grid.fixed_work[z])))
    model.Minimize(wnf * (len(names) - sum(present.values())) - wr * sum(reached_terms) + wt * cycle + ex + ey)
    if hint is not None:
        _add_hint(model, grid, choice, hint)
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 1  # one worker: the same problem and seed give the same layout
    solver.parameters.random_seed = seed
    # the limit in CP-SAT's deterministic time (work units of about a second), not wall time:
    # a run that stops at the limit stops at the same point on any machine
    solver.parameters.max_deterministic_time = float(time_limit_s)
    status = solver.Solve(model)
    placement = {}
    if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        for (n, k), (r, x, y) in choice.items():
            if solver.Value(r):
                placement[n] = (grid.shapes[n][k], int(solver.Value(x)), int(solver.Value(y)))
    for n in names:
        if n not in placement:
            not_fit[n] = "no room left on the floor (exact packer)"
    layout = grid.layout(placement, not_fit, "exact")
    layout.solve_s = round(time.perf_counter() - t0, 4)
    words = {cp_model.OPTIMAL: "optimal", cp_model.FEASIBLE: "feasible (time limit)"}
    word = words.get(status, solver.StatusName(status))
    layout.status = word
    return layout


def _add_hint(model, grid: Grid, choice: dict, hint: Layout) -> None:
    at = {p.name: p for p in hint.placed}
    for (n, k), (r, x, y) in choice.items():
        p = at.get(n)
        on = p is not None and abs(grid.shapes[n][k].shape.rz_deg - p.rz_deg) < 1e-9
        model.AddHint(r, 1 if on else 0)
        if on:
            model.AddHint(x, round((p.rx_mm - grid.x0_mm) / grid.g))
            model.AddHint(y, round((p.ry_mm - grid.y0_mm) / grid.g))
