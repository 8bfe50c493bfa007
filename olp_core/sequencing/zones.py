"""Assigning seams to the robots of a cell by zone (seed 1 §5.1)."""

from __future__ import annotations

from olp_core.domain import Cell, Seam


def seam_x_mm(seam: Seam) -> float:
    """The seam's midpoint along the gantry (X of {W}), mm."""
    xs = [p.position[0] for p in seam.points]
    return 0.5 * (min(xs) + max(xs))


def robot_for_seam(seam: Seam, cell: Cell) -> str:
    """The robot that owns ``seam``: the one whose zone contains the seam's midpoint X;
    where no zone contains it, the zone nearest to it. Cells with one robot, or robots
    without zones, give every seam to the first robot."""
    zoned = [r for r in cell.robots if r.zone is not None]
    if len(cell.robots) == 1 or not zoned:
        return cell.robots[0].name
    x = seam_x_mm(seam)
    best, best_d = zoned[0].name, float("inf")
    for r in zoned:
        z = r.zone
        d = 0.0 if z.contains(x) else min(abs(x - z.x_min_mm), abs(x - z.x_max_mm))
        if d < best_d:
            best, best_d = r.name, d
    return best


def seams_by_robot(seams: list[Seam], cell: Cell) -> dict[str, list[Seam]]:
    """Seams grouped per robot of ``cell`` (every robot present, file order kept)."""
    out: dict[str, list[Seam]] = {r.name: [] for r in cell.robots}
    for s in seams:
        out[robot_for_seam(s, cell)].append(s)
    return out
