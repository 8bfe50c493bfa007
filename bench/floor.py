"""The floor packers side by side (issue 14): the heuristic (rectpack + balance search) against
the CP-SAT optimum where it runs.

Instances: n blocks (2..8) drawn with a seed — rectangles, L shapes and trapezoids of 1.5 to
6 m, 4 to 12 weld pieces each of 200 to 2,000 mm — on a floor 6 m wide sized so the
footprints take ``--fill`` of it (default 0.5; at least 8 m long), one 1 × 1 m pillar, three
robot zones of equal length along x, 100 mm grid, 200 mm margin, 90° steps, weld speed
5 mm/s. The exact model runs for n ≤ 5 (``--exact-max``) with ``--limit`` seconds of
CP-SAT's deterministic time. Columns: solve times (s), utilisation (%) and cycle (the most
loaded robot's weld time, s) of both, the heuristic's gap (cycle % over the exact one;
``*``: the exact one stopped at the time limit, so the gap is to its best layout).

Run: ``python bench/floor.py [--seed N] [--fill 0.5] [--exact-max 5] [--limit 30] [--trials 48]``.
"""

from __future__ import annotations

import argparse
import random


def block_shapes(rng: random.Random, name: str):
    from olp_floor.problem import BlockToPack, WeldPiece

    w, h = rng.randrange(1500, 6001, 100), rng.randrange(1500, 4001, 100)
    kind = rng.choice(("rect", "L", "trapezoid"))
    if kind == "rect":
        poly = ((0, 0), (w, 0), (w, h), (0, h))
    elif kind == "L":
        a, b = round(w * rng.uniform(0.4, 0.7)), round(h * rng.uniform(0.4, 0.7))
        poly = ((0, 0), (w, 0), (w, b), (a, b), (a, h), (0, h))
    else:
        d = round(w * rng.uniform(0.1, 0.3))
        poly = ((0, 0), (w, 0), (w - d, h), (d, h))
    from shapely.geometry import Point, Polygon

    shape = Polygon(poly)
    welds = []
    while len(welds) < rng.randint(4, 12):
        x, y = rng.uniform(0, w), rng.uniform(0, h)
        if shape.contains(Point(x, y)):
            welds.append(WeldPiece(round(x), round(y), rng.randrange(200, 2001, 50)))
    return BlockToPack(name, tuple((float(x), float(y)) for x, y in poly), tuple(welds))


def instance(n: int, seed: int, fill: float = 0.5):
    from olp_floor.problem import FloorProblem, Rect, RobotZone
    from shapely.geometry import Polygon

    rng = random.Random(seed * 100 + n)
    blocks = tuple(block_shapes(rng, f"B{i + 1}") for i in range(n))
    area = sum(Polygon(b.footprint_mm).area for b in blocks)
    height = 6000.0
    length = max(8000.0, round(area / fill / height / 300.0) * 300.0)
    zones = tuple(RobotZone(f"R{i + 1}", i * length / 3, (i + 1) * length / 3) for i in range(3))
    pillar = Rect(round(length / 2 / 100) * 100, 2500, round(length / 2 / 100) * 100 + 1000, 3500, "pillar")
    return FloorProblem(floor=Rect(0, 0, length, height), blocks=blocks, zones=zones, keep_outs=(pillar,),
                        margin_mm=200, grid_mm=100, speed_mm_s=5.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--exact-max", type=int, default=5)
    ap.add_argument("--limit", type=float, default=30.0, help="CP-SAT time limit, s")
    ap.add_argument("--trials", type=int, default=48, help="rectpack trials of the heuristic")
    ap.add_argument("--fill", type=float, default=0.5, help="the footprints' share of the floor (before the pillar)")
    args = ap.parse_args()
    from olp_floor.exact import pack_floor_exact
    from olp_floor.grid import overlaps_found
    from olp_floor.packing import pack_floor
    from olp_floor.solve import gap_between

    print(f"seed {args.seed}, fill {args.fill:g}, trials {args.trials}, CP-SAT limit {args.limit:g} s (one worker, "
          "deterministic time)")
    head = (f"{'n':>2} {'floor m':>9} {'heur s':>7} {'exact s':>8} {'util h %':>9} {'util e %':>9} "
            f"{'cycle h s':>10} {'cycle e s':>10} {'gap %':>7}  not fit h/e")
    print(head)
    print("-" * len(head))
    for n in range(2, 9):
        p = instance(n, args.seed, args.fill)
        h = pack_floor(p, trials=args.trials, seed=args.seed)
        assert overlaps_found(p, h) == [], overlaps_found(p, h)
        size = f"{p.floor.x_max_mm / 1000:.1f}×{p.floor.y_max_mm / 1000:.0f}"
        if n <= args.exact_max:
            e = pack_floor_exact(p, time_limit_s=args.limit, seed=args.seed, hint=h)
            assert overlaps_found(p, e) == [], overlaps_found(p, e)
            g = gap_between(h, e)
            star = "" if e.status.startswith("optimal") else "*"
            print(f"{n:>2} {size:>9} {h.solve_s:>7.2f} {e.solve_s:>8.2f} {h.utilisation_pct:>9.1f} "
                  f"{e.utilisation_pct:>9.1f} {h.cycle_s:>10.1f} {e.cycle_s:>10.1f} {g.cycle_pct:>6.2f}{star:1} "
                  f" {len(h.not_fit)}/{len(e.not_fit)}")
        else:
            print(f"{n:>2} {size:>9} {h.solve_s:>7.2f} {'—':>8} {h.utilisation_pct:>9.1f} {'—':>9} "
                  f"{h.cycle_s:>10.1f} {'—':>10} {'—':>7}  {len(h.not_fit)}/—")


if __name__ == "__main__":
    main()
