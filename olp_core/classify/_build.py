"""Building the :class:`~olp_core.domain.SeamSet` of the ``simple-geometry`` classifier."""

from __future__ import annotations

from collections import Counter

import numpy as np

from olp_core.classify.attitude import plate_boxes, realistic_points
from olp_core.classify.paths import pieces_from_weld
from olp_core.classify.simple_geometry import CASE3_NOTE
from olp_core.classify.shapes import PathPiece, ShapeRules, geometry_class_from_path
from olp_core.classify.teaching import PathPoint, oriented_axis, path_points
from olp_core.classify.torch_cases import CornerPose, corner_poses, leading_leg, seam_case
from olp_core.domain import Block, Placement, Seam, SeamSet, TeachingPoint
from olp_core.errors import CadFileError
from olp_core.geometry.placement import matrix_from_placement, transform_direction, transform_point
from olp_core.geometry.rotations import matrix_from_torch, rpy_deg_from_matrix, travel_parallel_to_torch

_DECIMALS = 9


def _r(v) -> tuple[float, float, float]:
    """Rounded to 1e-9 (mm or deg) without negative zeros, as a plain tuple."""
    return tuple(round(float(x), _DECIMALS) + 0.0 for x in v)  # type: ignore[return-value]


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(x):.1f}" for x in p) + ")"


def rules_from_options(opts) -> ShapeRules:
    return ShapeRules(
        vertical_deg=opts.vertical_deg,
        horizontal_deg=opts.horizontal_deg,
        scallop_max_radius_mm=opts.scallop_max_radius_mm,
        scallop_max_wrap_mm=opts.scallop_max_wrap_mm,
        join_tol_mm=opts.join_tol_mm,
        vertical_codes=tuple(c.strip().upper() for c in opts.vertical_codes),
        horizontal_codes=tuple(c.strip().upper() for c in opts.horizontal_codes),
    )


def _seam_ids(block: Block) -> dict[tuple[int, int], str]:
    """Seam id per (joint index, weld index): the weld id, or ``joint/weld`` when the id repeats in the block."""
    counts = Counter(w.id for j in block.joints for w in j.welds)
    ids: dict[tuple[int, int], str] = {}
    for ji, j in enumerate(block.joints):
        seen: dict[str, int] = {}
        for wi, w in enumerate(j.welds):
            if w.id in seen:
                raise CadFileError(
                    f"weld id {w.id} appears twice in joint {j.id}; expected unique weld ids within a joint",
                    path=block.source, line=w.source_line)
            seen[w.id] = wi
            ids[(ji, wi)] = w.id if counts[w.id] == 1 else f"{j.id}/{w.id}"
    return ids


def seams_from_block(block: Block, placement: Placement, opts, *, classifier: str) -> SeamSet:
    """All seams of ``block`` (file order) placed in {W} by ``placement``.

    Parameters
    ----------
    block : Block
    placement : Placement
        ``^W T_O`` of eq. 13 (mm, deg).
    opts : SimpleGeometryOptions
    classifier : str
        Name recorded in the SeamSet.
    """
    rules = rules_from_options(opts)
    T = matrix_from_placement(placement)
    ids = _seam_ids(block)
    boxes = plate_boxes(block) if getattr(opts, "wall_angle_deg", 0.0) else []
    seams: list[Seam] = []
    for ji, joint in enumerate(block.joints):
        paths = [pieces_from_weld(w, join_tol_mm=opts.join_tol_mm, source=block.source) for w in joint.welds]
        weld_ids = [w.id for w in joint.welds]
        for wi, weld in enumerate(joint.welds):
            pieces = paths[wi]
            leg = leading_leg(wi, paths, weld_ids, rules)
            corners = corner_poses(pieces, leg, rules, thin_mm=opts.thin_mm, long_mm=opts.long_mm,
                                   corner_min_deg=opts.corner_min_deg)
            seam_id = ids[(ji, wi)]
            seams.append(_seam(seam_id, joint, weld, pieces, corners, rules, T, opts, block.source, boxes))
    return SeamSet(block=block.name, classifier=classifier, seams=seams)


def _apply_corners(points: list[PathPoint], corners: list[CornerPose], opts, notes: list[str]) -> list[PathPoint]:
    """Replace the torch at case 1/2 corner points by eqs. 8/9 (start wins over end at a shared vertex)."""
    if not opts.torch_from_cases:
        return points
    by_vertex = {p.vertex: i for i, p in enumerate(points) if p.vertex is not None}
    override: dict[int, np.ndarray] = {}
    for c in corners:  # ends first, then starts, so a start overrides an end at the same vertex
        if c.pose.case in (1, 2):
            i = by_vertex[c.piece + 1]
            a = oriented_axis(c.pose.u_T2, points[i].torch)
            if a is not None:
                override[i] = a
    for c in corners:
        if c.pose.case in (1, 2):
            i = by_vertex[c.piece]
            a = oriented_axis(c.pose.u_T1, points[i].torch)
            if a is None:
                notes.append(f"eq. {7 + c.pose.case} gives a zero torch vector at vertex {c.piece}; CAD torch kept")
            else:
                override[i] = a
    if getattr(opts, "open_side_check", False):
        for i in sorted(override):
            a, ref = override[i], points[i].torch
            if float(a[0] * ref[0] + a[1] * ref[1]) < -1e-9:  # horizontal parts on opposite sides
                notes.append(f"eq. 8/9 torch at vertex {points[i].vertex} would point into the plate from its "
                             "closed side; carried CAD torch kept there")
                del override[i]
    return [PathPoint(p.role, p.position, p.travel, override.get(i, p.torch), p.vertex) for i, p in enumerate(points)]


def _seam(seam_id: str, joint, weld, pieces: list[PathPiece], corners: list[CornerPose], rules: ShapeRules,
          T: np.ndarray, opts, source: str | None, boxes=()) -> Seam:
    geometry_class, notes = geometry_class_from_path(pieces, weld.position, rules)
    if seam_id != weld.id:
        notes.append(f"seam id qualified by its joint: weld id {weld.id} repeats in the block")
    length = float(sum(p.length_mm for p in pieces))
    if weld.declared_length_mm is not None and abs(weld.declared_length_mm - length) > opts.length_tol_mm:
        notes.append(f"declared length {weld.declared_length_mm:.1f} mm differs from the geometry's {length:.1f} mm")

    case = seam_case(corners)
    if case is None:
        notes.append("torch case not evaluated: no straight neighbouring edge on the plate; CAD torch used")
    else:
        for c in corners:
            notes.append(
                f"torch case {c.pose.case} at vertex {c.piece} (l12 = {c.pose.l12:.1f} mm, "
                f"l23 = {c.pose.l23:.1f} mm, preceding edge: {c.predecessor})")
    if case == 3:
        notes.append(CASE3_NOTE)

    points = _apply_corners(path_points(pieces, weld.torch), corners, opts, notes)
    points, refs, more = realistic_points(points, pieces, geometry_class, weld.torch, boxes, opts)
    notes.extend(more)
    tps: list[TeachingPoint] = []
    world: list[tuple[np.ndarray, np.ndarray]] = []
    parallel_noted = False
    for p, ref in zip(points, refs):
        pos_w = transform_point(T, p.position)
        torch_w = transform_direction(T, p.torch)
        ref_w = transform_direction(T, ref)
        if travel_parallel_to_torch(torch_w, ref_w) and not parallel_noted:
            notes.append(f"torch is parallel to the travel direction at the {p.role} point; "
                         "tool x axis taken from {W} +X")
            parallel_noted = True
        rpy = rpy_deg_from_matrix(matrix_from_torch(torch_w, ref_w))
        tps.append(TeachingPoint(role=p.role, position=_r(pos_w), rpy_deg=_r(rpy)))
        world.append((pos_w, torch_w / np.linalg.norm(torch_w)))

    (p0, d0), (p1, d1) = world[0], world[-1]
    approach = TeachingPoint(role="approach", position=_r(p0 - opts.clearance_mm * d0), rpy_deg=tps[0].rpy_deg)
    retreat = TeachingPoint(role="retreat", position=_r(p1 - opts.clearance_mm * d1), rpy_deg=tps[-1].rpy_deg)
    return Seam(
        id=seam_id,
        joint=joint.id,
        position=weld.position,
        geometry_class=geometry_class,
        torch_case=case,
        length_mm=round(length, _DECIMALS) + 0.0,
        thickness_mm=joint.min_thickness_mm,
        leg_mm=weld.leg_mm,
        passes=weld.passes,
        torch=_r(d0),
        points=tps,
        approach=approach,
        retreat=retreat,
        conditions=weld.conditions.model_copy() if weld.conditions is not None else None,
        segment_kinds=[p.kind for p in pieces],
        notes=notes,
    )
