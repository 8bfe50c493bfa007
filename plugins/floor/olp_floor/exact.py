"""The exact packer for small cases: OR-Tools CP-SAT on the heuristic's grid.

:func:`pack_floor_exact` models the same problem as :func:`olp_floor.packing.pack_floor`, on
the same grid (:class:`~olp_floor.grid.Grid`): per block and candidate rotation an optional
box (``NewOptionalFixedSizeIntervalVar`` in X and Y; ``AddNoOverlap2D`` with the keep-outs and
fixed blocks as fixed boxes), per weld piece a literal for the zone that holds its world X
(half-open [x_min, x_max) in integer mm, as :meth:`Grid.zone_work`), the cycle as the maximum
of the zones' work, and the objective of :func:`~olp_floor.problem.score_tuple` as one weighted
sum whose weights keep its order strict (blocks placed ≫ weld reached ≫ cycle ≫ compactness).
The solution is scored again with the true weld pieces, so the two packers are compared on one
scale. Weld pieces are rounded to whole mm; a block with more than ``max_pieces`` is reduced
to length-weighted cell centroids first (said in the status).
"""

from __future__ import annotations

import math
import time

from olp_floor.grid import Grid
from olp_floor.packing import unfit_reasons
from olp_floor.problem import FloorProblem, Layout


def pack_floor_exact(problem: FloorProblem, time_limit_s: float = 20.0, seed: int = 0, max_pieces: int = 40,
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
    total = int(sum(round(w.length_mm) for b in grid.movable for w in b.welds)) + 1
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
    merged_any = False
    for n in names:
        pieces, merged = _pieces(grid.blocks[n], max_pieces)
        merged_any |= merged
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
            for p, (px, py, length) in enumerate(pieces):
                c, s = math.cos(math.radians(gs.shape.rz_deg)), math.sin(math.radians(gs.shape.rz_deg))
                dx = round(grid.x0_mm + c * px - s * py + gs.shape.origin_dx_mm)
                held = []
                for z, zone in enumerate(grid.zones):
                    a = model.NewBoolVar(f"a_{n}_{k}_{p}_{z}")
                    last = z == len(grid.zones) - 1
                    model.Add(x * int(g) + dx >= math.ceil(zone.x_min_mm)).OnlyEnforceIf(a)
                    model.Add(x * int(g) + dx <= math.ceil(zone.x_max_mm) - (0 if last else 1)).OnlyEnforceIf(a)
                    zone_terms[z].append(length * a)
                    reached_terms.append(length * a)
                    held.append(a)
                model.Add(sum(held) <= r)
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
    layout.status = word + (" on merged weld pieces" if merged_any else "")
    return layout


def _pieces(block, max_pieces: int) -> tuple[list[tuple[float, float, int]], bool]:
    """The block's weld pieces as (x_mm, y_mm, whole mm) in {O}; more than ``max_pieces`` are
    merged into length-weighted centroids of square cells, the cell doubled until few enough."""
    raw = [(w.x_mm, w.y_mm, w.length_mm) for w in block.welds if w.length_mm > 0]
    if len(raw) <= max_pieces:
        return [(x, y, int(round(v))) for x, y, v in raw], False
    cell = 250.0
    while True:
        cells: dict[tuple[int, int], list[float]] = {}
        for x, y, v in raw:
            acc = cells.setdefault((math.floor(x / cell), math.floor(y / cell)), [0.0, 0.0, 0.0])
            acc[0] += x * v
            acc[1] += y * v
            acc[2] += v
        if len(cells) <= max_pieces:
            return [(a / v, b / v, int(round(v))) for (a, b, v) in (cells[k] for k in sorted(cells))], True
        cell *= 2.0


def _add_hint(model, grid: Grid, choice: dict, hint: Layout) -> None:
    at = {p.name: p for p in hint.placed}
    for (n, k), (r, x, y) in choice.items():
        p = at.get(n)
        on = p is not None and abs(grid.shapes[n][k].shape.rz_deg - p.rz_deg) < 1e-9
        model.AddHint(r, 1 if on else 0)
        if on:
            model.AddHint(x, round((p.rx_mm - grid.x0_mm) / grid.g))
            model.AddHint(y, round((p.ry_mm - grid.y0_mm) / grid.g))
