"""Multi-robot allotment on one gantry, balanced by weld length (seed 1 §5.1, §5.2).

Seams start with the zone allotment (:func:`olp_core.sequencing.zones.robot_for_seam`).
The allotment is then "modified partly to justify the welding length of each robot":
seams sorted along the gantry (X of {W}) are split into contiguous groups, one per
robot in zone order, so that

- every seam goes to its zone's robot or to a robot whose zone lies within
  ``transfer_mm`` of it (the robot can reach work near the separation layer), and
  within the gantry span;
- every split is *clean*: no seam left of a separation layer extends past any seam
  right of it, so the robots' working extents never overlap (no collision);
- the largest per-robot weld length is minimal, and among those the fewest seams
  leave their zone's robot.

Solved exactly by dynamic programming over the split positions (O(R k²)).
"""

from __future__ import annotations

from dataclasses import dataclass

from olp_core.domain import Cell, Seam
from olp_core.sequencing.zones import robot_for_seam, seam_x_mm


@dataclass
class Allotment:
    """Seams per robot (zone order) and what the balancing did."""

    groups: dict[str, list[Seam]]
    moved: int
    balanced: bool
    note: str = ""


def _extent(seam: Seam) -> tuple[float, float]:
    xs = [p.position[0] for p in seam.points]
    return min(xs), max(xs)


def balanced_allotment(seams: list[Seam], cell: Cell, transfer_mm: float = 1000.0,
                       balance: bool = True) -> Allotment:
    """Allot ``seams`` to the robots of ``cell``; see the module docstring.

    Parameters
    ----------
    seams : list of Seam
    cell : Cell
    transfer_mm : float
        How far beyond its zone (mm along X) a robot may take over seams.
    balance : bool
        False keeps the plain zone allotment.

    Returns
    -------
    Allotment
    """
    robots = [r.name for r in cell.robots]
    initial = {id(s): robot_for_seam(s, cell) for s in seams}
    plain: dict[str, list[Seam]] = {r: [] for r in robots}
    for s in seams:
        plain[initial[id(s)]].append(s)
    zoned = sorted((r for r in cell.robots if r.zone is not None), key=lambda r: r.zone.x_min_mm)
    if not balance or len(zoned) < 2 or len(zoned) != len(cell.robots) or not seams:
        return Allotment(plain, 0, False, "zone allotment")
    R = len(zoned)
    names = [r.name for r in zoned]
    order = sorted(range(len(seams)), key=lambda i: (seam_x_mm(seams[i]), i))
    ss = [seams[i] for i in order]
    k = len(ss)
    x = [seam_x_mm(s) for s in ss]
    lo_x = [_extent(s)[0] for s in ss]
    hi_x = [_extent(s)[1] for s in ss]
    span = cell.gantry.span_x_mm if cell.gantry is not None else (-float("inf"), float("inf"))
    init_r = [names.index(initial[id(s)]) for s in ss]
    allowed = [[(init_r[i] == r) or (zoned[r].zone.x_min_mm - transfer_mm <= x[i] <= zoned[r].zone.x_max_mm
                                       + transfer_mm and span[0] <= x[i] <= span[1]) for r in range(R)]
               for i in range(k)]
    # prefix sums: weld, allowed counts, moves
    W = [0.0]
    for s in ss:
        W.append(W[-1] + s.length_mm)
    A = [[0] * (k + 1) for _ in range(R)]
    Mv = [[0] * (k + 1) for _ in range(R)]
    for r in range(R):
        for i in range(k):
            A[r][i + 1] = A[r][i] + (1 if allowed[i][r] else 0)
            Mv[r][i + 1] = Mv[r][i] + (1 if init_r[i] != r else 0)
    pre_hi = [float("-inf")]
    for h in hi_x:
        pre_hi.append(max(pre_hi[-1], h))
    suf_lo = [float("inf")] * (k + 1)
    for i in range(k - 1, -1, -1):
        suf_lo[i] = min(suf_lo[i + 1], lo_x[i])
    clean = [pre_hi[b] <= suf_lo[b] + 1e-9 for b in range(k + 1)]
    INF = (float("inf"), float("inf"))
    f = [[INF] * (k + 1) for _ in range(R + 1)]
    arg = [[-1] * (k + 1) for _ in range(R + 1)]
    f[0][0] = (0.0, 0)
    for r in range(R):
        for c in range(k + 1):
            if c < k and r == R - 1:
                continue
            if not clean[c]:
                continue
            best, bi = INF, -1
            for b in range(c + 1):
                fb = f[r][b]
                if fb == INF or A[r][c] - A[r][b] != c - b:
                    continue
                cand = (round(max(fb[0], W[c] - W[b]), 6), fb[1] + Mv[r][c] - Mv[r][b])
                if cand < best:
                    best, bi = cand, b
            f[r + 1][c], arg[r + 1][c] = best, bi
    if f[R][k] == INF:
        return Allotment(plain, 0, False, "no clean balanced split exists; zone allotment kept")
    cuts = [k]
    c = k
    for r in range(R, 0, -1):
        c = arg[r][c]
        cuts.append(c)
    cuts = cuts[::-1]
    groups: dict[str, list[Seam]] = {r: [] for r in robots}
    moved = 0
    pos_of = {id(s): i for i, s in enumerate(seams)}
    for r in range(R):
        part = ss[cuts[r]:cuts[r + 1]]
        moved += sum(1 for s in part if initial[id(s)] != names[r])
        groups[names[r]] = sorted(part, key=lambda s: pos_of[id(s)])
    return Allotment(groups, moved, True, f"balanced by weld length, {moved} seam(s) moved across a layer")
