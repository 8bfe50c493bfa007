"""Whether a planned touch search meets the plates it is meant for, wherever the block lies.

A touch pair (:mod:`olp_core.plan.touch_pairs`) searches from a start point first along the web
direction, backs off from the web contact, then searches along the plate direction. It
measures the block's real position only if both searches end on the two plates of the
seam, and keep ending there when the block lies a few millimetres off the drawing. Near a
plate's end, a cut-out or a curved plate, a search can graze an edge and meet another
plate instead (or nothing), and the correction it computes would move the weld by tens of
millimetres.

:func:`touch_pair_problem` casts the pair against the CAD block shifted by every offset
``±tolerance_mm`` along X, Y and Z (and not at all); shifting the block by ``δ`` is
casting from the start moved by ``−δ``. The pair is sound when, for every offset,

- each search meets a plate within its length;
- the web contact lies on the plane of the nominal web contact and the plate contact on
  that of the nominal plate contact (within ``PLANE_MM``, normals within ``ANGLE_DEG``),
  i.e. the same plates are met;
- and these nominal planes pass through the seam point the pair was planned for (within
  ``SEAM_MM``): they are the seam's own plates, not a nearer one.

Units: mm, degrees.
"""

from __future__ import annotations

import math

import numpy as np

PLANE_MM = 0.5
"""Largest distance of a shifted search's contact from the nominal contact's plane, mm."""
ANGLE_DEG = 3.0
"""Largest angle between the normals at a shifted and at the nominal contact, degrees."""
SEAM_MM = 3.0
"""Largest distance of the seam point from a nominal contact's plane, mm (a point inset
along the tangent of a curved seam lies off the seam by up to about 2 mm)."""


def _offsets(tolerance_mm: float) -> np.ndarray:
    """The block offsets tried: none, then ±tolerance along X, Y, Z, mm, shape (7, 3)."""
    t = float(tolerance_mm)
    return np.array([[0, 0, 0], [t, 0, 0], [-t, 0, 0], [0, t, 0], [0, -t, 0], [0, 0, t], [0, 0, -t]], float)


def search_directions_along_plate_normals(rays, start, web, plate, *, distance_mm: float,
                                          max_turn_deg: float = 30.0) -> tuple[tuple, tuple]:
    """The two search directions turned onto the normals of the plates they meet, unit vectors.

    The directions made from the torch (``touch_directions``) are off the plate normals by
    the torch's wall and push angles; a search square to its plate measures the block's
    offset without sliding along the plate. Each direction is cast from ``start``; when it
    meets a plate within ``distance_mm`` whose normal is within ``max_turn_deg`` of it, the
    direction becomes that normal (pointing into the plate), else it stays.
    """
    out = []
    for d in (web, plate):
        dv = np.asarray(d, float)
        dist, tri = rays.first_hits(np.asarray(start, float)[None, :], dv, distance_mm)
        if tri[0] >= 0:
            n = rays.normals[tri[0]]
            n = -n if n @ dv > 0 else n  # the normal facing the search
            if -(n @ dv) >= math.cos(math.radians(max_turn_deg)):
                dv = -n
        out.append(tuple(float(x) for x in dv))
    return out[0], out[1]


def _same_plane(rays, tri: np.ndarray, contacts: np.ndarray) -> bool:
    n0 = rays.normals[tri[0]]
    off = np.abs((contacts - contacts[0]) @ n0)
    cos = np.abs(rays.normals[tri] @ n0)
    return bool(off.max() <= PLANE_MM and cos.min() >= math.cos(math.radians(ANGLE_DEG)))


def touch_pair_problem(rays, seam_point, start, web, plate, *, backoff_mm: float, distance_mm: float,
                       tolerance_mm: float) -> str | None:
    """Why the touch pair would not measure the seam's plates, or ``None`` when it would.

    Parameters
    ----------
    rays : olp_core.geometry.raycast.BlockRays
        The CAD block in {W}.
    seam_point : (3,) float
        The point on the seam the pair is planned for, mm in {W}.
    start : (3,) float
        Start of the web search (the TCP), mm in {W}.
    web, plate : (3,) float
        Unit directions of the two searches.
    backoff_mm, distance_mm : float
        Back-off from the web contact before the plate search, and the longest search, mm.
    tolerance_mm : float
        How far the real block may lie from the drawing along each axis, mm.

    Returns
    -------
    str or None
        A short reason (``"the web search meets another plate with the block 5 mm off in
        -y"``), or ``None``.
    """
    deltas = _offsets(tolerance_mm)
    w = np.asarray(web, float)
    kw = dict(seam_point=np.asarray(seam_point, float), distance_mm=distance_mm, tolerance_mm=tolerance_mm)
    why, web_contacts = _search_problem(rays, "web", np.asarray(start, float)[None, :] - deltas, w, **kw)
    if why is not None:
        return why
    # the plate search starts backed off from each web contact
    return _search_problem(rays, "plate", web_contacts - backoff_mm * w, np.asarray(plate, float), **kw)[0]


def _search_problem(rays, name: str, origins: np.ndarray, direction: np.ndarray, *, seam_point: np.ndarray,
                    distance_mm: float, tolerance_mm: float) -> tuple[str | None, np.ndarray]:
    """One search cast from ``origins`` (7, 3) (one per offset of :func:`_offsets`): why it
    does not meet the seam's plate every time (or ``None``), and its contacts (7, 3), mm."""
    dist, tri = rays.first_hits(origins, direction, distance_mm)
    contacts = origins + np.where(np.isfinite(dist), dist, 0.0)[:, None] * direction
    if tri[0] < 0:
        return f"the {name} search meets no plate within {distance_mm:g} mm", contacts
    if abs(float((seam_point - contacts[0]) @ rays.normals[tri[0]])) > SEAM_MM:
        return f"the {name} search meets another plate {dist[0]:.1f} mm from its start", contacts
    for k in range(1, len(origins)):
        if tri[k] < 0 or not _same_plane(rays, tri[[0, k]], contacts[[0, k]]):
            axis = "xyz"[(k - 1) // 2]
            sign = "+" if k % 2 else "-"
            return (f"the {name} search meets {'no' if tri[k] < 0 else 'another'} plate with the block "
                    f"{tolerance_mm:g} mm off in {sign}{axis}"), contacts
    return None, contacts
