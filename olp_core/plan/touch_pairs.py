"""Touch sensing before a weld (seed 1 §2: "a touch sensor to compensate for the difference
between CAD data and the actual shape"), for horizontal lines, horizontal curves and
vertical lines.

The torch vector ``t`` at the entry point (its orientation's tool z axis, made normal to
the seam direction ``d``; a seam wrapped round a plate's end is entered from the other
face when reversed) bisects the two plates of the fillet, so the plate normals are ``t``
rotated by ±45° about ``d``. The search directions are these two unit vectors, the more
horizontal one (the web) first, the more downward one (the base plate) second. With the
block given, each is turned onto the normal of the plate it meets (the torch's wall and
push angles tilt ``t`` off the bisector), and the pair is checked against the block
shifted by ``±touch_tolerance_mm`` along X, Y and Z (:mod:`olp_core.touch_check`): both
searches must meet the seam's own plates for every shift. Each direction is snapped to a
principal axis when within ``touch_axis_snap_deg``. Steps: ``move_linear`` to the touch
start (on the torch axis, ``√2 * touch_standoff_mm`` before the seam point
``touch_inset_mm`` inside the entry point, i.e. ``touch_standoff_mm`` off each plate; the
inset keeps the search off the plates' ends, which a block lying a few mm off the drawing
would move out of the search ray), ``touch`` the web, ``shift`` back ``touch_backoff_mm``
from it, ``touch`` the plate. When the check fails, the pair is tried at the entry point
and at two and three times the inset; when every place fails the seam is welded at its
CAD position (and reported as untouched).
Holes, scallops and spots are not touched: their edges are cut-outs, not plates a wire can
find reliably; the program welds them at their CAD position.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from olp_core.domain import Seam, Step
from olp_core.domain.seam import GeometryClass, TeachingPoint
from olp_core.plan.vectors import Vec3, add, cross, dot, rounded, scale, sub, unit

if TYPE_CHECKING:
    from olp_core.plan.options import PlanOptions
    from olp_core.plan.steps import ProgramPoints

TOUCH_CLASSES = frozenset({GeometryClass.HORIZONTAL_LINE, GeometryClass.HORIZONTAL_CURVE, GeometryClass.VERTICAL_LINE})
"""Simple geometries whose two plates are searched by touch sensing."""


def snap_to_axis(u: Vec3, snap_deg: float) -> Vec3:
    """``u`` as the principal axis it lies within ``snap_deg`` of, else rounded to 0.001."""
    i = max(range(3), key=lambda k: abs(u[k]))
    if abs(u[i]) >= math.cos(math.radians(snap_deg)):
        return tuple(math.copysign(1.0, u[i]) if k == i else 0.0 for k in range(3))  # type: ignore[return-value]
    return rounded(u, 3)


def touch_directions(torch: Vec3, along: Vec3, snap_deg: float = 5.0) -> tuple[Vec3, Vec3] | None:
    """The two search directions of a fillet: (web, plate), unit vectors.

    Parameters
    ----------
    torch : (3,) torch direction, pointing from the torch into the joint (unitless).
    along : (3,) travel direction of the seam at the touch point (unitless).
    snap_deg : a direction within this angle of a principal axis becomes that axis, deg.

    The torch vector, made normal to ``along``, is rotated by ±45° about ``along``; the
    result with the higher z component (the web) comes first. ``None`` when the torch is
    parallel to the seam.
    """
    d = unit(along)
    if d is None:
        return None
    t = unit(sub(torch, scale(d, dot(torch, d))))
    if t is None:
        return None
    w = cross(d, t)
    plus = scale(add(t, w), 1 / math.sqrt(2.0))
    minus = scale(sub(t, w), 1 / math.sqrt(2.0))
    first, second = (plus, minus) if plus[2] >= minus[2] - 1e-9 else (minus, plus)
    return snap_to_axis(first, snap_deg), snap_to_axis(second, snap_deg)


def torch_into_joint(seam: Seam, entry: TeachingPoint, approach: TeachingPoint) -> Vec3:
    """The torch direction at the entry point: the tool z axis of its orientation (which
    carries the classifier's push and wall angles, and points into the joint from the
    side this visit welds from: a seam wrapped round a plate's end is entered from the
    other face when reversed). The seam's torch vector, turned to point from the approach
    point into the joint, when the orientation is missing."""
    if entry.rpy_deg is not None:
        from olp_core.geometry.rotations import matrix_from_rpy_deg

        z = matrix_from_rpy_deg(*entry.rpy_deg)[:, 2]
        return (float(z[0]), float(z[1]), float(z[2]))
    t = seam.torch
    if dot(t, sub(entry.position, approach.position)) < 0:
        t = scale(t, -1.0)
    return t


def touch_insets(o: "PlanOptions", first_segment_mm: float) -> list[float]:
    """Insets tried for a touch pair, mm: the option's, then at the entry point, then two
    and three times as far in; none beyond half the first path segment."""
    step = o.touch_inset_mm if o.touch_inset_mm > 0 else 20.0
    out: list[float] = []
    for x in (o.touch_inset_mm, 0.0, 2 * step, 3 * step):
        x = min(x, 0.5 * first_segment_mm)
        if x not in out:
            out.append(x)
    return out


def touch_steps(seam: Seam, path: list[TeachingPoint], approach: TeachingPoint, along: Vec3 | None,
                pts: "ProgramPoints", o: "PlanOptions", rays=None) -> tuple[list[Step], str | None]:
    """The steps that touch-sense the plates of one seam visit before its weld.

    ``path`` is the visit's weld path in travel order, ``approach`` its approach point,
    ``along`` the travel direction at the entry point, ``pts`` the program's point names,
    ``rays`` the block for the robustness check (:class:`~olp_core.geometry.raycast.BlockRays`,
    or None). Returns the steps (none for a class that is not touched) and, when no sound
    pair was found at any inset, the reason (the seam is then welded untouched)."""
    if not (o.touch and seam.geometry_class in TOUCH_CLASSES and along is not None):
        return [], None
    entry, sid = path[0], seam.id
    torch = torch_into_joint(seam, entry, approach)
    dirs = touch_directions(torch, along, o.touch_axis_snap_deg)
    t_perp = unit(sub(torch, scale(along, dot(torch, along))))
    if dirs is None or t_perp is None:
        return [], None
    web, plate = dirs
    touch_start, reasons = None, []
    for inset in touch_insets(o, math.dist(path[0].position, path[1].position)):
        touch_at = sub(entry.position, scale(along, -inset))  # on the seam, inside the plates' ends
        start = sub(touch_at, scale(t_perp, math.sqrt(2.0) * o.touch_standoff_mm))
        why = None
        if rays is not None:
            from olp_core.touch_check import search_directions_along_plate_normals, touch_pair_problem

            web, plate = (snap_to_axis(d, o.touch_axis_snap_deg) for d in search_directions_along_plate_normals(
                rays, rounded(start, 1), *dirs, distance_mm=o.touch_distance_mm))
            why = touch_pair_problem(rays, touch_at, rounded(start, 1), web, plate,
                                     backoff_mm=o.touch_backoff_mm, distance_mm=o.touch_distance_mm,
                                     tolerance_mm=o.touch_tolerance_mm)
        if why is None:
            touch_start = start
            break
        reasons.append(f"inset {inset:g} mm: {why}")
    if touch_start is None:
        return [], "no sound touch pair (" + "; ".join(reasons) + ")"
    return [
        Step(kind="move_linear", point=pts.name(touch_start, entry.rpy_deg, "approach", sid),
             speed_mm_s=o.approach_speed_mm_s, seam=sid),
        Step(kind="touch", direction=web, distance_mm=o.touch_distance_mm, speed_mm_s=o.touch_speed_mm_s, seam=sid),
        Step(kind="shift", offset_mm=rounded(scale(web, -o.touch_backoff_mm), 1), speed_mm_s=o.shift_speed_mm_s,
             seam=sid),
        Step(kind="touch", direction=plate, distance_mm=o.touch_distance_mm, speed_mm_s=o.touch_speed_mm_s, seam=sid),
    ], None
