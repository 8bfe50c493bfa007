"""Both packers on one problem, and the heuristic's gap to the exact optimum.

:func:`arrange_floor` runs the heuristic (:func:`olp_floor.packing.pack_floor`) and, where the
exact model is cheap (``exact="auto"``: at most :data:`EXACT_MAX_BLOCKS` blocks to place) or
asked for (``"on"``), the CP-SAT model (:func:`olp_floor.exact.pack_floor_exact`) hinted with
the heuristic's layout. The layout used is the better of the two by the objective; the gap
says how far the heuristic was from the exact one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from olp_floor.problem import FloorProblem, Layout

EXACT_MAX_BLOCKS = 5


@dataclass
class Gap:
    """The heuristic against the exact optimum: cycle (the most loaded robot's weld time) in
    % of the exact one, utilisation in percentage points, and blocks the exact one placed more."""

    cycle_pct: float
    utilisation_pts: float
    more_blocks: int
    exact_status: str


@dataclass
class Arrangement:
    """The layout to use (the better one), the heuristic's, the exact one (or None) and the gap."""

    layout: Layout
    heuristic: Layout
    exact: Layout | None
    gap: Gap | None

    @property
    def cycle_lower_bound_s(self) -> float:
        """No layout of the same blocks can have a shorter cycle than their weld spread evenly
        over the robots: the reached weld / robots / speed, s (the layout's speed)."""
        lay = self.layout
        reached = sum(lay.weld_mm_by_robot.values())
        cycle_mm = max(lay.weld_mm_by_robot.values(), default=0.0)
        if not lay.weld_mm_by_robot or cycle_mm == 0:
            return 0.0
        return round(reached / len(lay.weld_mm_by_robot) * lay.cycle_s / cycle_mm, 3)


def gap_between(heuristic: Layout, exact: Layout) -> Gap:
    """The :class:`Gap` of ``heuristic`` to ``exact`` (both scored on the same problem)."""
    hc, ec = heuristic.cycle_s, exact.cycle_s
    cycle = 0.0 if hc == ec else (100.0 * (hc - ec) / ec if ec > 0 else float("inf"))
    return Gap(cycle_pct=round(cycle, 3), utilisation_pts=round(exact.utilisation_pct - heuristic.utilisation_pct, 3),
               more_blocks=len(heuristic.not_fit) - len(exact.not_fit), exact_status=exact.status)


def arrange_floor(problem: FloorProblem, exact: Literal["auto", "on", "off"] = "auto", seed: int = 0,
                  trials: int = 48, time_limit_s: float = 20.0) -> Arrangement:
    """Run the packers on ``problem`` as described above."""
    from olp_floor.packing import pack_floor

    h = pack_floor(problem, trials=trials, seed=seed)
    movable = sum(1 for b in problem.blocks if b.fixed is None)
    run_exact = exact == "on" or (exact == "auto" and movable <= EXACT_MAX_BLOCKS)
    if not run_exact:
        return Arrangement(h, h, None, None)
    from olp_floor.exact import pack_floor_exact

    e = pack_floor_exact(problem, time_limit_s=time_limit_s, seed=seed, hint=h)
    best = e if e.score() < h.score() else h
    return Arrangement(best, h, e, gap_between(h, e))
