"""The heuristic packer: rectpack's maximal-rectangles packing of the rotated bounding boxes
gives candidate layouts, a local search balances the robots' work on each.

:func:`pack_floor` receives a :class:`~olp_floor.problem.FloorProblem` (plain types) and
returns the best :class:`~olp_floor.problem.Layout` by the objective of
:func:`~olp_floor.problem.score_tuple`: as many blocks as fit, then the most
weld length within the robots' reach, then the cycle (the most loaded robot's weld length:
the robots weld at one speed, so this is the cycle time), then compactness — not area alone.

Candidate layouts: each trial packs the boxes with one of rectpack's MaxRects variants (Bl,
Bssf, Baf, Blsf) in one order (by area, by weld length, by longest side, then seeded random
orders with seeded base rotations); rectpack may turn a box by a quarter. Keep-outs and fixed
blocks are carved out of rectpack's free rectangles before packing, with its own split
(``MaxRects._split``, private in rectpack 0.2.2, which ``pyproject.toml`` pins exactly).
The local search then, block by block until nothing improves, moves a block to its best
place with the others fixed — any rotation, any row starting on an edge of the floor, of a
box or of an obstacle, the best free grid X on it (that is where the balance comes from: the
zones run along X) — and swaps blocks whose boxes are the same size; a block left off is put
in where it then fits, or in place of a placed one when that scores better.
"""

from __future__ import annotations

import random
import time

from olp_floor.grid import Box, Grid, GridShape
from olp_floor.problem import FloorProblem, Layout

Placement = dict[str, tuple[GridShape, int, int]]
_ALGOS = ("MaxRectsBl", "MaxRectsBssf", "MaxRectsBaf", "MaxRectsBlsf")


def pack_floor(problem: FloorProblem, trials: int = 48, seed: int = 0) -> Layout:
    """The best layout the heuristic finds in ``trials`` rectpack runs (seeded: the same
    problem and seed give the same layout). Blocks that fit nowhere carry their reason."""
    t0 = time.perf_counter()
    grid = Grid(problem)
    not_fit = unfit_reasons(grid)
    todo = [b.name for b in grid.movable if b.name not in not_fit]
    rng = random.Random(seed)
    best: tuple | None = None
    best_pl: Placement = {}
    best_left: list[str] = []
    for t in range(max(1, trials)):
        order, base = _trial_order(grid, todo, t, rng)
        placement, left = _rectpack(grid, order, base, _ALGOS[t % len(_ALGOS)])
        _improve(grid, placement, len(left))
        if left:
            placement, left = _exchange_left_out(grid, placement, left)
        s = grid.score(placement, len(left))
        if best is None or s < best:
            best, best_pl, best_left = s, dict(placement), left
    for name in best_left:
        not_fit[name] = _no_room_reason(grid, best_pl)
    layout = grid.layout(best_pl, not_fit, "heuristic")
    layout.solve_s = round(time.perf_counter() - t0, 4)
    layout.status = f"{trials} rectpack trials"
    return layout


def unfit_reasons(grid: Grid) -> dict[str, str]:
    """The blocks that cannot be placed even on the empty floor, with why: too big at every
    allowed rotation, or no free place of their size between the keep-outs and fixed blocks."""
    out = {}
    g = grid.g
    floor_w, floor_h = (grid.W - grid.m) * g, (grid.H - grid.m) * g
    for b in grid.movable:
        shapes = grid.shapes[b.name]
        smallest = min(shapes, key=lambda s: (s.w * s.h, max(s.w, s.h)))
        dims = f"{(smallest.w - grid.m) * g:.0f} × {(smallest.h - grid.m) * g:.0f} mm"
        if not any(s.w <= grid.W and s.h <= grid.H for s in shapes):
            floor = f"{floor_w:.0f} × {floor_h:.0f} mm"
            out[b.name] = f"its footprint ({dims} at its best rotation) is larger than the floor ({floor})"
            continue
        if all(_rectpack(grid, [b.name], {b.name: s}, "MaxRectsBl")[1] for s in shapes):
            what = "the keep-outs and the fixed blocks" if grid.fixed else "the keep-outs"
            out[b.name] = f"no free place of {dims} between {what}"
    return out


def _no_room_reason(grid: Grid, placement: Placement) -> str:
    names = ", ".join(sorted(placement) + sorted(b.name for b in grid.fixed))
    return f"no room left on the floor beside {names}"


def _trial_order(grid: Grid, todo: list[str], t: int, rng: random.Random) -> tuple[list[str], dict[str, GridShape]]:
    first = {n: grid.shapes[n][0] for n in todo}
    k = t // len(_ALGOS)
    if k == 0:
        return sorted(todo, key=lambda n: (-first[n].w * first[n].h, n)), first
    if k == 1:
        return sorted(todo, key=lambda n: (-grid.blocks[n].weld_mm, n)), first
    if k == 2:
        return sorted(todo, key=lambda n: (-max(first[n].w, first[n].h), n)), first
    order = list(todo)
    rng.shuffle(order)
    return order, {n: rng.choice(grid.shapes[n]) for n in todo}


def _turned(grid: Grid, name: str, gs: GridShape) -> GridShape:
    """The shape a quarter turn from ``gs`` (the candidate set is closed under +90°)."""
    want = (gs.shape.rz_deg + 90.0) % 360.0
    return min(grid.shapes[name], key=lambda s: abs((s.shape.rz_deg - want + 180.0) % 360.0 - 180.0))


def _rectpack(grid: Grid, order: list[str], base: dict[str, GridShape], algo: str) -> tuple[Placement, list[str]]:
    """Pack the boxes of ``order`` (at their ``base`` shapes; rectpack may turn one by 90°)
    into the bin with the obstacles carved out. Returns the placement and what was left."""
    import rectpack.maxrects as mr
    from rectpack.geometry import Rectangle

    packer = getattr(mr, algo)(grid.W, grid.H, rot=True)
    for o in grid.obstacles:
        packer._split(Rectangle(o.x, o.y, o.w, o.h))  # carve a keep-out (rectpack 0.2.2's own split)
        packer._remove_duplicates()
    placement: Placement = {}
    left = []
    for name in order:
        gs = base[name]
        r = packer.add_rect(gs.w, gs.h, rid=name)
        if r is None:
            left.append(name)
            continue
        if (r.width, r.height) != (gs.w, gs.h):
            gs = _turned(grid, name, gs)
        placement[name] = (gs, int(r.x), int(r.y))
    return placement, left


def _blockers(grid: Grid, placement: Placement, name: str) -> list[Box]:
    return grid.obstacles + [Box(x, y, gs.w, gs.h) for n, (gs, x, y) in placement.items() if n != name]


def _free_xs(grid: Grid, placement: Placement, name: str, gs: GridShape, y: int) -> list[int]:
    """Every grid X where ``name``'s box (shape ``gs``) fits at row ``y`` without overlap."""
    row = sorted((b.x, b.x + b.w) for b in _blockers(grid, placement, name) if b.y < y + gs.h and y < b.y + b.h)
    xs: list[int] = []
    cur = 0
    for a, b in row + [(grid.W, grid.W)]:
        xs.extend(range(cur, a - gs.w + 1))
        cur = max(cur, b)
    return xs


def _fits(grid: Grid, placement: Placement, name: str, gs: GridShape, x: int, y: int) -> bool:
    if x < 0 or y < 0 or x + gs.w > grid.W or y + gs.h > grid.H:
        return False
    me = Box(x, y, gs.w, gs.h)
    return not any(me.overlaps(b) for b in _blockers(grid, placement, name))


def _best_move(grid: Grid, placement: Placement, name: str, n_left: int) -> tuple | None:
    """The best place for ``name`` with the others where they are: every rotation, every row
    that starts on the floor's edge or on another box's or obstacle's top or bottom edge,
    every free grid X on that row (vectorised). Returns (score, shape, x, y) or None."""
    import numpy as np

    work = grid.fixed_work.copy()
    ex, ey = grid.fixed_extent
    for n, (o, ox, oy) in placement.items():
        if n != name:
            work = work + grid.piece_work(n, o, ox)
            ex, ey = max(ex, (ox + o.w - grid.m) * grid.g), max(ey, (oy + o.h - grid.m) * grid.g)
    blockers = _blockers(grid, placement, name)
    edges = {0} | {b.y + b.h for b in blockers}
    best = None
    for gs in grid.shapes[name]:
        rows = sorted(edges | {b.y - gs.h for b in blockers})
        for y in rows:
            if y < 0 or y + gs.h > grid.H:
                continue
            xs = _free_xs(grid, placement, name, gs, y)
            if not xs:
                continue
            cand = np.asarray(xs)
            w = grid.work_table(name, gs)[cand]
            cycle = (work[None, :] + w).max(axis=1) if len(grid.zones) else np.zeros(len(cand))
            compact = np.maximum(ex, (cand + gs.w - grid.m) * grid.g) + max(ey, (y + gs.h - grid.m) * grid.g)
            keys = np.round(np.stack([-(work.sum() + w.sum(axis=1)), cycle, compact]), 3)
            i = int(np.lexsort(keys[::-1])[0])
            s = (n_left, float(keys[0, i]), float(keys[1, i]), float(keys[2, i]))
            if best is None or s < best[0]:
                best = (s, gs, int(cand[i]), int(y))
    return best


def _improve(grid: Grid, placement: Placement, n_left: int, rounds: int = 6) -> None:
    """Local search in place: each block moved to its best place (any rotation, row, X),
    swaps of same-size boxes, until nothing improves."""
    current = grid.score(placement, n_left)
    for _ in range(rounds):
        better = False
        for name in sorted(placement):
            move = _best_move(grid, placement, name, n_left)
            if move is not None and move[0] < current:
                placement[name] = (move[1], move[2], move[3])
                current, better = move[0], True
        names = sorted(placement)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                swapped = _swapped(grid, placement, a, b)
                if swapped is not None:
                    s = grid.score(swapped, n_left)
                    if s < current:
                        placement.update(swapped)
                        current, better = s, True
        if not better:
            return


def _exchange_left_out(grid: Grid, placement: Placement, left: list[str]) -> tuple[Placement, list[str]]:
    """For a layout that leaves blocks off: put each left-out block in where it now fits, or
    in place of a placed one (that one left off instead) when the layout scores better."""
    best, best_left = dict(placement), list(left)
    current = grid.score(best, len(best_left))
    for out in sorted(left):
        if out not in best_left:
            continue
        for victim in [None, *sorted(best)]:
            trial = {n: v for n, v in best.items() if n != victim}
            trial[out] = (grid.shapes[out][0], 0, 0)  # a placeholder: _best_move ignores its own entry
            n_left = len(best_left) - (0 if victim else 1)
            move = _best_move(grid, trial, out, n_left)
            if move is None:
                continue
            trial[out] = (move[1], move[2], move[3])
            _improve(grid, trial, n_left)
            s = grid.score(trial, n_left)
            if s < current:
                best, current = trial, s
                best_left = [n for n in best_left if n != out] + ([victim] if victim else [])
                break
    return best, best_left


def _swapped(grid: Grid, placement: Placement, a: str, b: str) -> Placement | None:
    """``a`` and ``b`` in each other's boxes (each at a rotation that fills the other's box
    exactly), or None when their boxes differ in size."""
    ga, xa, ya = placement[a]
    gb, xb, yb = placement[b]
    sa = next((s for s in grid.shapes[a] if (s.w, s.h) == (gb.w, gb.h)), None)
    sb = next((s for s in grid.shapes[b] if (s.w, s.h) == (ga.w, ga.h)), None)
    if sa is None or sb is None:
        return None
    return {**placement, a: (sa, xb, yb), b: (sb, xa, ya)}
