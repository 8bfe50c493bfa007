"""Other torch attitudes and via heights for one seam visit, cheapest first.

The classifier gives every seam its nominal torch attitude (seed 1's torch cases, the
plate bisector). Where that attitude makes the visit collide, a welding engineer still
has freedoms that leave the weld the same:

- **roll** about the torch's own (wire) axis: the arc does not care, the wrist does
  (RoboDK lets the tool turn ±180° about its Z axis for the same reason);
- **work angle**: a tilt about the travel direction, inside the procedure's window
  (e.g. 45° ± 15° on a fillet: a deviation of at most 15° from the nominal bisector);
- **travel angle**: a tilt along the travel direction, push positive, drag negative,
  inside the procedure's window (e.g. −5…+20°);
- **lift**: the via points before and after the visit this much higher.

A :class:`TorchVariant` is one such choice; :func:`torch_variants` lists them cheapest
first (the nominal attitude first), and :func:`seam_with_variant` turns a seam's teaching
points (start, mids, vias, end; approach and retreat at the same stand-off along the new
torch axis) so the visit can be planned with it. Every weld point keeps its position:
the torch turns about the TCP.

Units: degrees, mm.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np

from olp_core.domain import Seam
from olp_core.domain.seam import TeachingPoint
from olp_core.geometry.rotations import matrix_from_rpy_deg, rpy_deg_from_matrix


@dataclass(frozen=True)
class TorchVariant:
    """One attitude of the torch for a seam visit, relative to the nominal one (deg), and
    the extra height of the via points around the visit (mm)."""

    roll_deg: float = 0.0
    work_deg: float = 0.0
    travel_deg: float = 0.0
    lift_mm: float = 0.0

    @property
    def nominal(self) -> bool:
        """The classifier's own attitude at the planner's via height."""
        return self == TorchVariant()

    @property
    def turns_torch(self) -> bool:
        return (self.roll_deg, self.work_deg, self.travel_deg) != (0.0, 0.0, 0.0)

    def cost(self, work_window_deg: float, travel_window_deg: tuple[float, float], lift_unit_mm: float) -> float:
        """How far the variant is from the nominal attitude: roll is nearly free, tilts
        cost in proportion to the share of their window they use, lifts per unit."""
        c = abs(self.roll_deg) / 360.0
        if work_window_deg > 0:
            c += 1.0 * abs(self.work_deg) / work_window_deg
        lo, hi = travel_window_deg
        if self.travel_deg > 0 and hi > 0:
            c += 1.0 * self.travel_deg / hi
        elif self.travel_deg < 0 and lo < 0:
            c += 1.0 * self.travel_deg / lo
        if lift_unit_mm > 0:
            c += 0.25 * self.lift_mm / lift_unit_mm
        return c

    def describe(self) -> str:
        """``roll 60°, work −10°, travel +10°, via +300 mm`` (the nominal: ``nominal``)."""
        parts = []
        if self.roll_deg:
            parts.append(f"roll {self.roll_deg:+g}°")
        if self.work_deg:
            parts.append(f"work {self.work_deg:+g}°")
        if self.travel_deg:
            parts.append(f"travel {self.travel_deg:+g}°")
        if self.lift_mm:
            parts.append(f"via +{self.lift_mm:g} mm")
        return ", ".join(parts) if parts else "nominal"


def _steps(limit: float, step: float) -> list[float]:
    """0, ±step, ±2·step, … within ±limit (and ±limit itself)."""
    if limit <= 0 or step <= 0:
        return [0.0]
    out = [0.0]
    k = 1
    while k * step < limit - 1e-9:
        out += [k * step, -k * step]
        k += 1
    out += [limit, -limit]
    return out


def torch_variants(*, roll_step_deg: float, roll_limit_deg: float, work_window_deg: float, work_step_deg: float,
                   travel_window_deg: tuple[float, float], travel_step_deg: float, lifts_mm: list[float],
                   max_variants: int) -> list[TorchVariant]:
    """The variants to try for a visit, cheapest first (:meth:`TorchVariant.cost`), the
    nominal attitude first, at most ``max_variants``.

    ``roll_step_deg``/``roll_limit_deg``: roll 0, ±step, … up to ±limit (180: the whole
    turn); ``work_window_deg``: work-angle deviations within ±window in ``work_step_deg``;
    ``travel_window_deg`` (lo ≤ 0 ≤ hi): travel angles (push positive) in
    ``travel_step_deg``; ``lifts_mm``: extra via heights (0 is always tried)."""
    rolls = sorted({r for r in _steps(roll_limit_deg, roll_step_deg) if -180.0 < r <= 180.0} | {0.0})
    works = sorted(set(_steps(work_window_deg, work_step_deg)))
    lo, hi = travel_window_deg
    travels = {0.0}
    if travel_step_deg > 0:
        t = travel_step_deg
        while t < hi - 1e-9:
            travels.add(t)
            t += travel_step_deg
        t = -travel_step_deg
        while t > lo + 1e-9:
            travels.add(t)
            t -= travel_step_deg
    travels |= {x for x in (lo, hi) if x != 0}
    lifts = sorted({0.0, *(float(x) for x in lifts_mm if x > 0)})
    unit = min((x for x in lifts if x > 0), default=0.0)
    cands = [TorchVariant(float(r), float(w), float(t), float(h))
             for r, w, t, h in product(rolls, works, sorted(travels), lifts)]
    cands.sort(key=lambda v: (round(v.cost(work_window_deg, travel_window_deg, unit), 9), abs(v.roll_deg),
                              -v.roll_deg, abs(v.work_deg), -v.work_deg, abs(v.travel_deg), -v.travel_deg, v.lift_mm))
    return cands[:max(1, max_variants)]


def _turned(tp: TeachingPoint, delta: np.ndarray) -> TeachingPoint:
    r = matrix_from_rpy_deg(*tp.rpy_deg) @ delta
    return tp.model_copy(update={"rpy_deg": tuple(round(float(a), 3) + 0.0 for a in rpy_deg_from_matrix(r))})


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def seam_with_variant(seam: Seam, v: TorchVariant, reversed_: bool) -> Seam:
    """``seam`` with every teaching point's torch turned by ``v`` about the TCP, in the
    tool frame (z the torch axis towards the seam, x along the seam's forward travel):
    travel angle about y (push: the torch axis leans towards the direction the visit
    travels, so a ``reversed_`` visit leans the other way), work angle about x, then
    roll about the new torch axis. The approach and retreat points keep their stand-off
    from the first and last weld points along the new torch axis. ``lift_mm`` does not
    change the seam (the via points are the planner's)."""
    if not v.turns_torch:
        return seam
    travel = -v.travel_deg if reversed_ else v.travel_deg
    delta = _ry(travel) @ _rx(v.work_deg) @ _rz(v.roll_deg)
    points = [_turned(tp, delta) for tp in seam.points]

    def stand_off(edge: TeachingPoint, weld: TeachingPoint, old_weld: TeachingPoint) -> TeachingPoint:
        p = np.asarray(old_weld.position, float)
        dist = float(np.linalg.norm(np.asarray(edge.position, float) - p))
        z = matrix_from_rpy_deg(*weld.rpy_deg)[:, 2]
        pos = tuple(round(float(x), 3) + 0.0 for x in p - dist * z)
        return edge.model_copy(update={"position": pos, "rpy_deg": weld.rpy_deg})

    approach = stand_off(seam.approach, points[0], seam.points[0])
    retreat = stand_off(seam.retreat, points[-1], seam.points[-1])
    return seam.model_copy(update={"points": points, "approach": approach, "retreat": retreat})
