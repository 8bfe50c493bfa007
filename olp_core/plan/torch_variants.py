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

from dataclasses import dataclass, replace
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
    ease_deg: float = 0.0
    """Each point's own travel angle made this much smaller (toward 0), deg."""
    trim_start_mm: float = 0.0
    """The first this-many mm of the seam (its forward start) left to the welders, mm."""
    trim_end_mm: float = 0.0
    """The last this-many mm of the seam (its forward end) left to the welders, mm."""

    @property
    def trims(self) -> bool:
        return bool(self.trim_start_mm or self.trim_end_mm)

    def untrimmed(self) -> "TorchVariant":
        return replace(self, trim_start_mm=0.0, trim_end_mm=0.0)

    @property
    def nominal(self) -> bool:
        """The classifier's own attitude at the planner's via height."""
        return self == TorchVariant()

    @property
    def turns_torch(self) -> bool:
        return (self.roll_deg, self.work_deg, self.travel_deg, self.ease_deg) != (0.0, 0.0, 0.0, 0.0) or self.trims

    @property
    def tilts(self) -> bool:
        """Whether the torch axis itself turns (work, travel or ease; not a roll)."""
        return bool(self.work_deg or self.travel_deg or self.ease_deg)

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
        if hi > 0:
            c += 0.5 * self.ease_deg / hi
        if lift_unit_mm > 0:
            c += 0.25 * self.lift_mm / lift_unit_mm
        c += 0.2 * (self.trim_start_mm + self.trim_end_mm)  # a mm of weld to the welders outweighs any attitude
        return c

    def describe(self) -> str:
        """``roll 60°, work −10°, travel +10°, via +300 mm`` (the nominal: ``nominal``)."""
        parts = []
        if self.roll_deg:
            parts.append(f"roll {self.roll_deg:+g}°")
        if self.work_deg:
            parts.append(f"work {self.work_deg:+g}°")
        if self.ease_deg:
            parts.append(f"travel eased {self.ease_deg:g}°")
        if self.travel_deg:
            parts.append(f"travel {self.travel_deg:+g}°")
        if self.lift_mm:
            parts.append(f"via +{self.lift_mm:g} mm")
        if self.trim_start_mm:
            parts.append(f"start {self.trim_start_mm:g} mm left")
        if self.trim_end_mm:
            parts.append(f"end {self.trim_end_mm:g} mm left")
        return ", ".join(parts) if parts else "nominal"


_DESCRIBED = {
    "roll": ("roll_deg", r"roll ([+-]\d+(?:\.\d+)?)°"),
    "work": ("work_deg", r"work ([+-]\d+(?:\.\d+)?)°"),
    "ease": ("ease_deg", r"travel eased (\d+(?:\.\d+)?)°"),
    "travel": ("travel_deg", r"travel ([+-]\d+(?:\.\d+)?)°"),
    "lift": ("lift_mm", r"via \+(\d+(?:\.\d+)?) mm"),
    "start": ("trim_start_mm", r"start (\d+(?:\.\d+)?) mm left"),
    "end": ("trim_end_mm", r"end (\d+(?:\.\d+)?) mm left"),
}


def variant_from_description(text: str) -> TorchVariant:
    """The :class:`TorchVariant` whose :meth:`~TorchVariant.describe` is ``text`` (what the
    plan's ``SeamPlan.attitude`` holds): ``nominal`` → the nominal attitude.

    :raises ValueError: ``text`` is not such a description."""
    import re

    if text == "nominal":
        return TorchVariant()
    values: dict[str, float] = {}
    for part in text.split(", "):
        for field_, pattern in _DESCRIBED.values():
            m = re.fullmatch(pattern, part)
            if m:
                values[field_] = float(m.group(1))
                break
        else:
            raise ValueError(f"not a torch attitude: {part!r} (in {text!r})")
    return TorchVariant(**values)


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
                   max_variants: int, eases_deg: list[float] = ()) -> list[TorchVariant]:
    """The variants to try for a visit, cheapest first (:meth:`TorchVariant.cost`), the
    nominal attitude first, at most ``max_variants``.

    ``roll_step_deg``/``roll_limit_deg``: roll 0, ±step, … up to ±limit (180: the whole
    turn); ``work_window_deg``: work-angle deviations within ±window in ``work_step_deg``;
    ``travel_window_deg`` (lo ≤ 0 ≤ hi): travel angles (push positive) in
    ``travel_step_deg``; ``lifts_mm``: extra via heights (0 is always tried);
    ``eases_deg``: how much smaller each point's own travel angle may be made (0 is always
    tried)."""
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
    eases = sorted({0.0, *(float(x) for x in eases_deg if x > 0)})
    cands = [TorchVariant(float(r), float(w), float(t), float(h), float(e))
             for r, w, t, h, e in product(rolls, works, sorted(travels), lifts, eases)]
    cands.sort(key=lambda v: (round(v.cost(work_window_deg, travel_window_deg, unit), 9), abs(v.roll_deg),
                              -v.roll_deg, abs(v.work_deg), -v.work_deg, abs(v.travel_deg), -v.travel_deg, v.lift_mm,
                              v.ease_deg))
    return cands[:max(1, max_variants)]


def _rot(axis: np.ndarray, angle_deg: float) -> np.ndarray:
    """Rotation matrix of ``angle_deg`` about the unit ``axis`` (Rodrigues)."""
    a = np.radians(angle_deg)
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(a) * k + (1.0 - np.cos(a)) * (k @ k)


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(np.radians(a)), np.sin(np.radians(a))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _forward_directions(points: list[TeachingPoint]) -> list[np.ndarray | None]:
    """The seam's forward travel direction at each teaching point (toward the next point;
    at the last, from the one before); None where the points coincide."""
    p = [np.asarray(tp.position, float) for tp in points]
    out: list[np.ndarray | None] = []
    for i in range(len(p)):
        d = p[i + 1] - p[i] if i + 1 < len(p) else (p[i] - p[i - 1] if i > 0 else np.zeros(3))
        n = float(np.linalg.norm(d))
        out.append(d / n if n > 1e-9 else None)
    return out


def _turned_matrix(r: np.ndarray, d_fwd: np.ndarray | None, v: "TorchVariant", reversed_: bool) -> np.ndarray:
    """The tool frame ``r`` (z the torch axis) turned by ``v`` about the TCP: the travel
    angle (the axis leaning along the visit's travel) eased by ``v.ease_deg`` toward 0 and
    shifted by ``v.travel_deg``, then the work angle about the seam's forward direction,
    then the roll about the new torch axis."""
    if d_fwd is not None:
        z = r[:, 2]
        d = -d_fwd if reversed_ else d_fwd
        u = np.cross(z, d)
        n = float(np.linalg.norm(u))
        if n > 1e-6:  # the torch is not along the travel: tilts are defined
            u /= n
            now = float(np.degrees(np.arcsin(np.clip(np.dot(z, d), -1.0, 1.0))))  # push > 0
            eased = np.sign(now) * max(abs(now) - v.ease_deg, 0.0)
            r = _rot(u, eased + v.travel_deg - now) @ r
            r = _rot(d_fwd, v.work_deg) @ r
    return r @ _rz(v.roll_deg)


def turned_tool_frame(r: np.ndarray, d_fwd: np.ndarray | None, v: "TorchVariant", reversed_: bool = False
                      ) -> np.ndarray:
    """The tool frame ``r`` (3×3, z the torch axis toward the seam) turned by ``v`` about the
    TCP, exactly as :func:`seam_with_variant` turns each teaching point: the travel angle
    about ``z × d`` (toward the travel ``d``, push > 0; ``d`` = ``d_fwd``, or ``-d_fwd`` for
    a ``reversed_`` visit), then the work angle about ``d_fwd`` (right-handed), then the roll
    about the new torch axis. ``d_fwd`` None (or along the torch): only the roll."""
    return _turned_matrix(np.asarray(r, float), d_fwd, v, reversed_)


def forward_directions(points: list[TeachingPoint]) -> list[np.ndarray | None]:
    """The seam's forward travel direction (unit) at each teaching point: toward the next
    point, at the last from the one before; None where the points coincide."""
    return _forward_directions(points)


def travel_leans_deg(seam: Seam) -> list[float]:
    """Each weld point's own travel angle along the seam's forward direction (push > 0), deg."""
    out = []
    for tp, d in zip(seam.points, _forward_directions(list(seam.points))):
        z = matrix_from_rpy_deg(*tp.rpy_deg)[:, 2]
        out.append(0.0 if d is None else float(np.degrees(np.arcsin(np.clip(np.dot(z, d), -1.0, 1.0)))))
    return out


def _rpy(r: np.ndarray) -> tuple[float, float, float]:
    return tuple(round(float(a), 3) + 0.0 for a in rpy_deg_from_matrix(r))  # type: ignore[return-value]


def seam_with_variant(seam: Seam, v: TorchVariant, reversed_: bool) -> Seam:
    """``seam`` with every teaching point's torch turned by ``v`` about the TCP, in the
    tool frame (z the torch axis towards the seam):
    each point's own travel angle (the lean of the torch axis along the visit's travel,
    push positive: a ``reversed_`` visit leans the other way) first eased toward 0 by
    ``ease_deg`` (the wall rule's lean at a seam end made smaller), then shifted by
    ``travel_deg``; the work angle about the seam's forward direction; then the roll
    about the new torch axis. The tilts are taken about the seam's own directions, not
    the tool frame's axes, so they mean the same whatever way the tool x axis points.
    The approach and retreat points keep their stand-off from the first and last weld
    points along the new torch axis. ``lift_mm`` does not
    change the seam (the via points are the planner's)."""
    if not v.turns_torch:
        return seam
    src = trimmed_points(list(seam.points), v.trim_start_mm, v.trim_end_mm) if v.trims else list(seam.points)
    if src is None:
        raise ValueError(f"seam {seam.id}: cannot leave {v.trim_start_mm:g} + {v.trim_end_mm:g} mm of its ends "
                         "(the end segments are too short)")
    dirs = _forward_directions(src)
    points = [tp.model_copy(update={"rpy_deg": _rpy(_turned_matrix(matrix_from_rpy_deg(*tp.rpy_deg), d, v, reversed_))})
              for tp, d in zip(src, dirs)]

    def stand_off(edge: TeachingPoint, weld: TeachingPoint, old_weld: TeachingPoint) -> TeachingPoint:
        dist = float(np.linalg.norm(np.asarray(edge.position, float) - np.asarray(old_weld.position, float)))
        z = matrix_from_rpy_deg(*weld.rpy_deg)[:, 2]
        pos = tuple(round(float(x), 3) + 0.0 for x in np.asarray(weld.position, float) - dist * z)
        return edge.model_copy(update={"position": pos, "rpy_deg": weld.rpy_deg})

    approach = stand_off(seam.approach, points[0], seam.points[0])
    retreat = stand_off(seam.retreat, points[-1], seam.points[-1])
    return seam.model_copy(update={"points": points, "approach": approach, "retreat": retreat})


MIN_LEFT_MM = 10.0
"""The shortest piece of an end segment a trim may leave the robot, mm."""


def trimmed_points(points: list[TeachingPoint], start_mm: float, end_mm: float) -> list[TeachingPoint] | None:
    """The weld points with the first ``start_mm`` and the last ``end_mm`` of the path cut
    off along the first and last segments (the cut points keep the attitude of the point
    they replace: the lean away from a wall stays); None when a segment is too short
    (less than :data:`MIN_LEFT_MM` would be left)."""
    pts = list(points)
    if len(pts) < 2:
        return None

    def moved(tp: TeachingPoint, toward: TeachingPoint, mm: float) -> TeachingPoint | None:
        a, b = np.asarray(tp.position, float), np.asarray(toward.position, float)
        length = float(np.linalg.norm(b - a))
        if length - mm < MIN_LEFT_MM:
            return None
        p = a + (b - a) * (mm / length)
        return tp.model_copy(update={"position": tuple(round(float(x), 3) + 0.0 for x in p)})

    if len(pts) == 2 and start_mm + end_mm > 0:
        length = float(np.linalg.norm(np.subtract(pts[1].position, pts[0].position)))
        if length - start_mm - end_mm < MIN_LEFT_MM:
            return None
    if start_mm > 0:
        first = moved(pts[0], pts[1], start_mm)
        if first is None:
            return None
        pts[0] = first
    if end_mm > 0:
        last = moved(pts[-1], pts[-2], end_mm)
        if last is None:
            return None
        pts[-1] = last
    return pts
