"""Realistic torch attitudes: what a welding programmer does with the CAD torch vector.

The CAD torch vector (carried along the path, :mod:`olp_core.classify.teaching`) gives the
torch's *work angle*: the direction from the torch into the joint. A programmer adds:

1. **Travel angle** (lines and curves, horizontal or vertical): the torch is tilted by
   ``travel_angle_deg`` in the travel direction — a *push* angle, the nozzle pointing ahead
   of the arc, the torch body trailing: ``t' = cos(a)·t⊥ + sin(a)·d`` with ``t⊥`` the
   work direction made normal to the travel ``d``.
2. **Wall angle** at a seam end with a plate right beyond it (a floor the fillet runs
   into, a web the seam starts from): there the torch body must lean *away* from the
   wall, so the angle at that end is ``wall_angle_deg`` pointing at the wall (push at the
   end, drag at the start). A wall is a plate whose bounding box contains a probe point
   ``5 … probe_mm`` beyond the end along the travel, lifted 10 mm off the seam toward the
   torch. Between the ends the angle is interpolated along the path (the linear moves
   slerp the orientation).
3. **Scallops**: a scallop wraps a fillet round a cut-out: an arc on one face of a plate,
   a short piece across the plate's thickness, an arc back on the other face. Carrying the
   CAD torch round the arcs would turn it upward (and put the approach under the plate).
   Instead each arc gets one fixed torch: horizontally between the CAD torch's horizontal
   direction ``h`` (toward the web) and into the arc's face (``−n_open``, the face normal
   pointing away from the other arc), at the CAD torch's downward angle (45° when the CAD
   torch is not downward): ``t = cos(e)·unit(h − n_open) − sin(e)·z``. The points of the
   piece across the thickness take the torch of the arc they join; the linear move between
   them turns the torch through ``h``, still downward.
4. **Holes** whose torch is constant along the circle (the torch along the plate normal,
   as a doubler ring's fillet): the orientation is kept constant too (see
   :func:`roll_reference`), so the wrist does not wind round with the travel direction.

:func:`roll_reference` gives the direction the tool **x axis** is made from (the tool
frame is ``matrix_from_torch(torch, reference)``): ``torch_roll = "travel"`` — the travel
direction (the tool x along the seam, the gooseneck bent along the travel);
``"work_plane"`` — straight down, made normal to the torch, so the bend of a gooseneck
torch lies in the torch's vertical plane with the flange above the torch axis and the J6
axis steeper than the torch (the arm comes from above, clear of the walls at both ends);
the travel direction where the torch is within ``vertical_torch_deg`` of vertical (down
is then undefined), and for a hole with a constant torch the start's reference for every
point.

All vectors are unit 3-vectors in {O} (the placement only rotates about Z).
"""

from __future__ import annotations

import math

import numpy as np

from olp_core.classify.shapes import PathPiece
from olp_core.classify.teaching import PathPoint
from olp_core.domain.seam import GeometryClass

_Z = np.array([0.0, 0.0, 1.0])


def _unit(v) -> np.ndarray | None:
    v = np.asarray(v, float)
    n = float(np.linalg.norm(v))
    return None if n < 1e-12 else v / n


def plate_boxes(block) -> list[tuple[np.ndarray, np.ndarray]]:
    """Axis-aligned bounding boxes (lo, hi) in {O}, mm, of the block's plates."""
    out = []
    for mesh in block.geometry.meshes:
        if mesh.vertices:
            v = np.asarray(mesh.vertices, float)
            out.append((v.min(axis=0), v.max(axis=0)))
    return out


def wall_beyond(boxes, p, d, torch, probe_mm: float = 50.0) -> bool:
    """True when a plate box contains a probe point 5 … ``probe_mm`` beyond ``p`` along
    unit ``d``, lifted 10 mm off the seam toward the torch (``−torch``)."""
    if not boxes:
        return False
    lift = -10.0 * np.asarray(torch, float)
    for s in (5.0, 0.5 * (5.0 + probe_mm), probe_mm):
        q = np.asarray(p, float) + s * np.asarray(d, float) + lift
        for lo, hi in boxes:
            if np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9):
                return True
    return False


def tilt_along_travel(torch, travel, angle_deg: float) -> np.ndarray:
    """The torch tilted by ``angle_deg`` toward the travel (push > 0, drag < 0): the
    work direction made normal to the travel, then rotated toward ``travel``."""
    t = np.asarray(torch, float)
    d = _unit(travel)
    if d is None:
        return t
    perp = _unit(t - float(np.dot(t, d)) * d)
    if perp is None:
        return t
    a = math.radians(angle_deg)
    return math.cos(a) * perp + math.sin(a) * d


def travel_angles(points: list[PathPoint], pieces: list[PathPiece], boxes, push_deg: float,
                  wall_deg: float, probe_mm: float) -> list[float]:
    """Travel angle (deg, push > 0) per point: ``push_deg``, or the wall angle at an end
    with a wall beyond it, interpolated along the path length."""
    if not points:
        return []
    first, last = points[0], points[-1]
    a0 = -wall_deg if wall_beyond(boxes, first.position, -first.travel, first.torch, probe_mm) else push_deg
    a1 = wall_deg if wall_beyond(boxes, last.position, last.travel, last.torch, probe_mm) else push_deg
    if a0 == a1:
        return [a0] * len(points)
    s = np.concatenate([[0.0], np.cumsum([float(np.linalg.norm(b.position - a.position))
                                           for a, b in zip(points, points[1:])])])
    total = s[-1] if s[-1] > 0 else 1.0
    return [float(a0 + (a1 - a0) * x / total) for x in s]


def scallop_torches(points: list[PathPoint], pieces: list[PathPiece], cad_torch) -> list[np.ndarray]:
    """One torch per arc of a scallop (module rule 3), the points of straight pieces
    taking the torch of the arc they join."""
    cad = np.asarray(cad_torch, float)
    cad = cad / np.linalg.norm(cad)
    arcs = [i for i, p in enumerate(pieces) if p.arc is not None]
    h = _unit(cad - float(np.dot(cad, _Z)) * _Z)
    if h is None:  # a vertical CAD torch: toward the far end of the wrap, seen from above
        far = max((p.end for p in pieces), key=lambda e: float(np.linalg.norm((e - pieces[0].start)[:2])))
        h = _unit((far - pieces[0].start) * np.array([1.0, 1.0, 0.0]))
        if h is None:
            h = np.array([1.0, 0.0, 0.0])
    elev = math.asin(min(1.0, -cad[2])) if cad[2] < -1e-9 else math.radians(45.0)
    centres = {i: pieces[i].arc.center for i in arcs}
    per_piece: dict[int, np.ndarray] = {}
    for i in arcs:
        n = np.asarray(pieces[i].arc.normal, float)
        others = [centres[j] for j in arcs if j != i and abs(float(np.dot(centres[j] - centres[i], n))) > 1e-6]
        if others:
            away = centres[i] - others[0]
            n_open = n if float(np.dot(away, n)) > 0 else -n
        else:
            n_open = n if float(np.dot(-cad, n)) >= 0 else -n
        w = _unit(h - n_open) if abs(float(np.dot(n_open, _Z))) < 0.5 else h
        if w is None:
            w = h
        w = _unit(w - float(np.dot(w, _Z)) * _Z)
        per_piece[i] = math.cos(elev) * w - math.sin(elev) * _Z
    # the piece of each point: start -> piece 0, mid -> its arc, vertex k -> piece k-1 or k
    out: list[np.ndarray] = []
    k_piece = 0
    for p in points:
        if p.vertex is None:  # an arc's mid point: the arc being traversed
            out.append(per_piece.get(k_piece, cad))
            continue
        v = p.vertex
        before, after = v - 1, v
        cands = [j for j in (before, after) if j in per_piece]
        if before in per_piece and after in per_piece:
            out.append(per_piece[after])
        elif cands:
            out.append(per_piece[cands[0]])
        else:  # a straight point between straight pieces: the nearest arc's torch
            near = min(arcs, key=lambda j: min(abs(j - before), abs(j - after)))
            out.append(per_piece[near])
        k_piece = min(v, len(pieces) - 1)
    return out


def roll_reference(torch, travel, mode: str, vertical_torch_deg: float = 20.0) -> np.ndarray:
    """The direction the tool x axis is made from at one point (module docstring)."""
    t = np.asarray(torch, float)
    if mode == "travel":
        return np.asarray(travel, float)
    horiz = math.hypot(float(t[0]), float(t[1]))
    if horiz < math.sin(math.radians(vertical_torch_deg)) * float(np.linalg.norm(t)):
        return np.asarray(travel, float)
    return -_Z


def constant_torch(points: list[PathPoint], tol: float = 1e-9) -> bool:
    """True when every point has the same torch direction (within ``tol``)."""
    t0 = points[0].torch
    return all(float(np.linalg.norm(p.torch - t0)) <= tol for p in points)


def realistic_points(points: list[PathPoint], pieces: list[PathPiece], geometry_class: GeometryClass,
                     cad_torch, boxes, opts) -> tuple[list[PathPoint], list[np.ndarray], list[str]]:
    """The teaching points with realistic torches and the roll reference per point.

    Returns (points, references, notes)."""
    notes: list[str] = []
    mode = getattr(opts, "torch_roll", "travel")
    if geometry_class == GeometryClass.SCALLOP and getattr(opts, "scallop_torch", True):
        torches = scallop_torches(points, pieces, cad_torch)
        points = [PathPoint(p.role, p.position, p.travel, t, p.vertex) for p, t in zip(points, torches)]
        notes.append("scallop: one downward torch per arc, into the face and toward the web")
    elif geometry_class in (GeometryClass.HORIZONTAL_LINE, GeometryClass.HORIZONTAL_CURVE,
                            GeometryClass.VERTICAL_LINE):
        push = float(getattr(opts, "travel_angle_deg", 0.0))
        wall = float(getattr(opts, "wall_angle_deg", 0.0))
        if push or wall:
            angles = travel_angles(points, pieces, boxes, push, wall, float(getattr(opts, "wall_probe_mm", 50.0)))
            points = [PathPoint(p.role, p.position, p.travel, tilt_along_travel(p.torch, p.travel, a), p.vertex)
                      for p, a in zip(points, angles)]
            if angles and (angles[0] != push or angles[-1] != push):
                ends = [n for n, a in (("start", angles[0]), ("end", angles[-1])) if a != push]
                notes.append(f"wall beyond the {' and '.join(ends)}: torch leans away from it "
                             f"({wall:g} deg travel angle there)")
    refs = [roll_reference(p.torch, p.travel, mode) for p in points]
    if geometry_class == GeometryClass.HOLE and mode != "travel" and constant_torch(points):
        refs = [refs[0]] * len(points)
    return points, refs, notes
