"""Block calibration from vision markers (seed 1 §5.1, eqs. 11–13).

Each block carries three markers. Workers place the block from the work order; the
gantry moves its vision sensor over each marker's nominal position and the sensor reports
where it actually sees the marker; the block's true pose ``^W T_O`` follows.

Frames: {W} the floor, {B} the gantry's sensor base frame (the sensor sits ``offset_mm``
= 300 mm ahead of {B} along {B}'s x), {O} the block's object frame. Lengths in mm, angles
in degrees.

- :func:`design_markers_mm`: the block's three nominal marker positions in {O};
- :class:`MarkerReading` / :func:`read_marker_file`: what the vision sensor writes, a CSV
  ``marker,x_vision_mm,y_vision_mm,gantry_x_mm,gantry_y_mm,gantry_rz_deg``
  (:mod:`olp_core.floor.marker_file`, re-exported here);
- :func:`calibrate_block`: eq. 11 (vision → {B}), eq. 12 (the gantry pose ``^W_B T`` →
  ``M_W``), the least-squares rigid 2-D fit of the design markers onto the measured ones,
  eq. 13 (``^W T_O`` with ``d_z`` from the operator). A marker farther than
  ``tolerance_mm`` from its fitted design position means the block is not run.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pydantic import BaseModel, ConfigDict

from olp_core.domain.cell import Placement
from olp_core.errors import UserInputError
from olp_core.floor.layout import convex_hull_xy  # one hull for footprints and markers
from olp_core.floor.marker_file import (MARKER_COLUMNS, MARKER_LABELS, MAX_MARKER_FILE_BYTES, MarkerFileError,
                                        MarkerReading, marker_file_text, parse_marker_text, read_marker_file)

if TYPE_CHECKING:
    from olp_core.domain.block import Block

MARKER_INSET_MM = 100.0
"""How far each marker sits inside the block's outline, toward its centroid, mm."""

VISION_OFFSET_MM = 300.0
"""Seed 1 eq. 11: the vision sensor's offset from {B} along {B}'s x, mm (a cell parameter)."""

# --------------------------------------------------------------------------------------
# Design marker positions
# --------------------------------------------------------------------------------------


def _outline_points(block: "Block") -> np.ndarray:
    """The xy of the block's plate mesh vertices, or of its weld points without geometry, mm."""
    pts = [v[:2] for m in block.geometry.meshes for v in m.vertices]
    if not pts:
        for w in block.welds():
            for s in w.segments:
                pts.extend(p[:2] for p in (s.start, s.mid, s.end) if p is not None)
    return np.asarray(pts, dtype=float).reshape(-1, 2)


def _polygon_centroid(poly: np.ndarray) -> np.ndarray:
    x, y = poly[:, 0], poly[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    c = x * yn - xn * y
    a = c.sum() / 2.0
    return np.array([((x + xn) * c).sum() / (6.0 * a), ((y + yn) * c).sum() / (6.0 * a)])


def largest_triangle(hull: np.ndarray) -> tuple[int, int, int]:
    """The indices ``i < j < k`` of the three hull vertices spanning the largest triangle;
    of equal areas (within 1e-9 of the largest, relative) the first in (i, j, k) order.

    Every triple is tried (``h³/6`` areas, one numpy array per ``i``): 100 hull vertices take
    3 ms, 600 take 0.6 s."""
    h = len(hull)
    if h < 3:
        raise ValueError("largest_triangle: fewer than 3 points")

    def areas(i: int) -> np.ndarray:
        d = hull[i + 1:] - hull[i]
        a = np.abs(np.outer(d[:, 0], d[:, 1]) - np.outer(d[:, 1], d[:, 0]))
        return np.triu(a, k=1) / 2.0  # [j, k] for k > j (offsets from i + 1)

    best_per_i = [float(areas(i).max()) for i in range(h - 2)]
    best = max(best_per_i)
    tol = 1e-9 * best
    i = next(n for n, v in enumerate(best_per_i) if v >= best - tol)
    j, k = np.argwhere(areas(i) >= best - tol)[0]  # row-major: the first (j, k)
    return i, i + 1 + int(j), i + 1 + int(k)


def outline_centroid_mm(block: "Block") -> np.ndarray:
    """The area centroid of the block's outline (the convex hull of :func:`design_markers_mm`)
    in {O}, shape (2,), mm."""
    hull = convex_hull_xy(_outline_points(block))
    if len(hull) < 3:
        raise UserInputError(f"block {block.name}: its outline in xy is a line or a point (or empty)")
    return _polygon_centroid(hull)


def design_markers_mm(block: "Block", *, inset_mm: float = MARKER_INSET_MM) -> np.ndarray:
    """The block's three nominal marker positions in {O}, mm, labelled M1, M2, M3 in order.

    Rule: take the convex hull of the xy projection of the plate meshes' vertices (of the
    weld points when the block has no geometry), counter-clockwise from its vertex of
    smallest (x, y); of its vertices, the three spanning the triangle of largest area
    (ties: the first in hull order); move each ``inset_mm`` toward the hull's centroid
    (area centroid). M1, M2, M3 follow the hull order.

    Returns
    -------
    numpy.ndarray, shape (3, 2)
        x, y in {O}, mm.

    Raises
    ------
    UserInputError
        The block has no geometry and no weld points, its outline is a line or a point, or
        it is too small for markers ``inset_mm`` inside its outline.
    """
    pts = _outline_points(block)
    if len(pts) == 0:
        raise UserInputError(f"block {block.name}: no plate geometry and no weld points to place markers on")
    hull = convex_hull_xy(pts)
    if len(hull) < 3:
        raise UserInputError(f"block {block.name}: its outline in xy is a line or a point; three markers need an area")
    centroid = _polygon_centroid(hull)
    idx = largest_triangle(hull)
    out = np.empty((3, 2))
    for n, i in enumerate(idx):
        v = hull[i]
        d = centroid - v
        dist = float(np.hypot(*d))
        if dist <= inset_mm:
            raise UserInputError(f"block {block.name}: its corner ({v[0]:.1f}, {v[1]:.1f}) mm is {dist:.1f} mm from "
                                 f"the outline's centroid; markers {inset_mm:g} mm inside need more than that")
        out[n] = v + d * (inset_mm / dist)
    return out


# --------------------------------------------------------------------------------------
# Calibration
# --------------------------------------------------------------------------------------


class MarkerCalibration(BaseModel):
    """The block's pose found from its markers.

    ``placement``: ``^W T_O`` (eq. 13), mm and degrees. ``markers``: the labels, in the order
    of ``residuals_mm`` (each marker's distance from its fitted design position, mm).
    ``ok`` false when a residual exceeds the tolerance; ``reason`` then names the marker
    (``suspect``: the one marker that is off, when the distances between the markers tell
    it, see :func:`odd_marker`): the block is not run.
    """

    model_config = ConfigDict(frozen=True)

    placement: Placement
    markers: list[str]
    measured_w_mm: list[tuple[float, float]]
    residuals_mm: list[float]
    rms_mm: float
    ok: bool
    suspect: str | None = None
    reason: str = ""


def base_frame_matrix(gantry_x_mm: float, gantry_y_mm: float, gantry_rz_deg: float) -> np.ndarray:
    """``^W_B T`` of a gantry pose on the floor plane, shape (4, 4), mm."""
    from olp_core.geometry.placement import matrix_from_placement

    return matrix_from_placement(Placement(x_mm=gantry_x_mm, y_mm=gantry_y_mm, rz_deg=gantry_rz_deg))


def marker_in_world(reading: MarkerReading, *, offset_mm: float = VISION_OFFSET_MM) -> np.ndarray:
    """Eqs. 11–12: the marker of ``reading`` in {W}, ``(d_x, d_y)`` in mm."""
    from olp_core.geometry.placement import base_from_vision, marker_world_from_base

    x_b, y_b = base_from_vision(reading.x_vision_mm, reading.y_vision_mm, offset_mm=offset_mm)
    T_wb = base_frame_matrix(reading.gantry_x_mm, reading.gantry_y_mm, reading.gantry_rz_deg)
    return marker_world_from_base(T_wb, x_b, y_b)


def calibrate_block(design_xy_mm, readings: list[MarkerReading], *, offset_mm: float = VISION_OFFSET_MM,
                    tolerance_mm: float = 1.0, z_mm: float = 0.0,
                    labels: tuple[str, ...] = MARKER_LABELS) -> MarkerCalibration:
    """The block's placement ``^W T_O`` from its design markers and the vision readings.

    Parameters
    ----------
    design_xy_mm : array_like, shape (3, 2)
        The design markers in {O}, mm, in the order of ``labels`` (:func:`design_markers_mm`).
    readings : list of MarkerReading
        One per label, any order.
    offset_mm : float
        Eq. 11's sensor offset along {B}'s x, mm.
    tolerance_mm : float
        Largest accepted distance of a measured marker from its fitted design position, mm.
    z_mm : float
        ``d_z`` of eq. 13, the block's base height given by the operator, mm.

    Raises
    ------
    UserInputError
        A label without a reading, or with two, or a reading of an unknown marker; design
        markers that coincide.
    """
    from olp_core.geometry.placement import marker_fit

    design = np.asarray(design_xy_mm, dtype=float)
    if design.shape != (len(labels), 2):
        raise UserInputError(f"design markers: expected {len(labels)} (x, y) positions in mm, got shape {design.shape}")
    if not (tolerance_mm > 0.0 and math.isfinite(tolerance_mm)):
        raise UserInputError(f"marker tolerance {tolerance_mm!r} mm: expected a finite number > 0")
    by_label: dict[str, MarkerReading] = {}
    for r in readings:
        if r.marker not in labels:
            raise UserInputError(f"marker reading {r.marker!r}: expected one of {', '.join(labels)}")
        if r.marker in by_label:
            raise UserInputError(f"marker {r.marker} read twice; expected one reading per marker")
        by_label[r.marker] = r
    missing = [m for m in labels if m not in by_label]
    if missing:
        raise UserInputError(f"no reading of marker {', '.join(missing)}; expected one for each of {', '.join(labels)}")
    measured = np.array([marker_in_world(by_label[m], offset_mm=offset_mm) for m in labels])
    fit = marker_fit(design, measured)
    placement = Placement(x_mm=fit.dx_mm, y_mm=fit.dy_mm, z_mm=float(z_mm), rz_deg=fit.theta_deg)
    res = [float(r) for r in fit.residuals_mm]
    bad = [i for i, r in enumerate(res) if r > tolerance_mm]
    suspect = odd_marker(design, measured, tolerance_mm) if bad else None
    reason = ""
    if bad:
        listed = ", ".join(f"{labels[i]} {res[i]:.2f} mm" for i in range(len(labels)))
        if suspect is not None:
            i = suspect
            pair = [j for j in range(len(labels)) if j != i]
            errs = [_distance_error(design, measured, i, j) for j in pair]
            ok_err = _distance_error(design, measured, pair[0], pair[1])
            reason = (f"marker {labels[i]} is off: residual {res[i]:.2f} mm (residuals {listed}; tolerance "
                      f"{tolerance_mm:g} mm); its distances to {labels[pair[0]]} and {labels[pair[1]]} differ from the "
                      f"drawing by {errs[0]:+.2f} and {errs[1]:+.2f} mm, {labels[pair[0]]}–{labels[pair[1]]} by "
                      f"{ok_err:+.2f} mm: the block is not run")
        else:
            worst = max(bad, key=lambda k: (res[k], -k))
            reason = (f"marker {labels[worst]}: residual {res[worst]:.2f} mm exceeds the tolerance {tolerance_mm:g} mm "
                      f"(residuals {listed}; more than one marker is off, or which one cannot be told): "
                      "the block is not run")
    return MarkerCalibration(placement=placement, markers=list(labels),
                             measured_w_mm=[(float(x), float(y)) for x, y in measured], residuals_mm=res,
                             rms_mm=fit.rms_mm, ok=not bad, suspect=None if suspect is None else labels[suspect],
                             reason=reason)


def _distance_error(design: np.ndarray, measured: np.ndarray, i: int, j: int) -> float:
    return float(np.hypot(*(measured[i] - measured[j])) - np.hypot(*(design[i] - design[j])))


def odd_marker(design, measured, tolerance_mm: float) -> int | None:
    """The index of the one marker that is off, told by the distances between markers (a
    rigid motion keeps them): when exactly one pair of markers is as far apart as in the
    drawing (within ``tolerance_mm``), the third marker is the one off; else ``None``.

    A rigid fit of three markers spreads one marker's error over all residuals, and the
    largest residual need not be that marker's; the distances between the other two are
    untouched by it. Three markers cannot tell everything: when a second marker moved at
    right angles to its line to a good one, that pair keeps its length (to first order) and
    the third marker is named."""
    d = np.asarray(design, dtype=float)
    m = np.asarray(measured, dtype=float)
    n = len(d)
    if n != 3:
        return None
    good = [(i, j) for i in range(n) for j in range(i + 1, n) if abs(_distance_error(d, m, i, j)) <= tolerance_mm]
    if len(good) != 1:
        return None
    return ({0, 1, 2} - set(good[0])).pop()


__all__ = ["MARKER_COLUMNS", "MARKER_INSET_MM", "MARKER_LABELS", "MAX_MARKER_FILE_BYTES", "VISION_OFFSET_MM",
           "MarkerCalibration", "MarkerFileError", "MarkerReading", "base_frame_matrix", "calibrate_block",
           "convex_hull_xy", "design_markers_mm", "largest_triangle", "marker_file_text", "marker_in_world",
           "odd_marker", "outline_centroid_mm", "parse_marker_text", "read_marker_file"]
