"""A weld's segments as a joined path in {O} (mm), with bad CAD data reported as
:class:`~olp_core.errors.CadFileError` naming the file and the weld's line."""

from __future__ import annotations

import math

import numpy as np

from olp_core.classify.shapes import PathPiece
from olp_core.errors import CadFileError
from olp_core.geometry.arcs import DegenerateArcError, arc_through_points

ZERO_MM = 1e-6
"""Segments shorter than this (mm) are zero-length: an error."""


def pieces_from_weld(weld, *, join_tol_mm: float, source: str | None) -> list[PathPiece]:
    """The weld's segments as joined :class:`PathPiece` objects in {O}.

    A segment that starts within ``join_tol_mm`` of the previous segment's end is
    snapped onto it, so the path is continuous.

    Parameters
    ----------
    weld : olp_core.domain.Weld
    join_tol_mm : float
        Largest gap between consecutive segments that still counts as joined, mm.
    source : str or None
        The CAD file, for error messages.

    Raises
    ------
    CadFileError
        Zero-length segments, collinear arc points, segments that do not join, or a
        zero torch vector.
    """

    def fail(msg: str) -> CadFileError:
        return CadFileError(f"weld {weld.id}: {msg}", path=source, line=weld.source_line)

    t = np.asarray(weld.torch, dtype=float)
    if not np.all(np.isfinite(t)) or float(np.linalg.norm(t)) < 1e-12:
        raise fail(f"torch vector {list(weld.torch)} has no direction; expected a non-zero vector")
    pieces: list[PathPiece] = []
    prev_end: np.ndarray | None = None
    for k, seg in enumerate(weld.segments, start=1):
        start = np.asarray(seg.start, dtype=float)
        end = np.asarray(seg.end, dtype=float)
        if prev_end is not None:
            gap = float(np.linalg.norm(start - prev_end))
            if gap > join_tol_mm:
                raise fail(
                    f"segment {k} starts {gap:.3f} mm from the end of segment {k - 1}; "
                    f"expected the segments of a weld to form one path (join tolerance {join_tol_mm} mm)"
                )
            start = prev_end
        if seg.mid is None:
            length = float(np.linalg.norm(end - start))
            if length < ZERO_MM:
                raise fail(f"segment {k} has zero length; expected distinct start and end points")
            pieces.append(PathPiece(start, end, None, length))
        else:
            try:
                arc = arc_through_points(start, seg.mid, end)
            except DegenerateArcError:
                raise fail(
                    f"segment {k}: arc points {list(seg.start)}, {list(seg.mid)}, {list(seg.end)} are collinear; "
                    "expected a mid point off the chord (or 0,0,0 for a straight segment)"
                ) from None
            if not math.isfinite(arc.length_mm) or arc.length_mm < ZERO_MM:
                raise fail(f"segment {k}: arc has zero length")
            pieces.append(PathPiece(arc.start, arc.end, arc, float(arc.length_mm)))
        prev_end = pieces[-1].end
    return pieces
