"""Consistency checks of a parsed block: declared weld lengths, gaps between a weld's
segments, weld points outside the block geometry. Each returns warnings as
:class:`~olp_tribon.parser.Note` (line, column, message); lengths in mm."""

from __future__ import annotations

import numpy as np

from olp_core.domain import Block, BlockGeometry
from olp_tribon.parser import Note, ParsedFile


def length_mismatches(parsed: ParsedFile, tolerance_mm: float) -> list[Note]:
    """Welds whose declared length differs from their segments' length by more than
    ``tolerance_mm`` (mm). Line and column point at the declared length."""
    out: list[Note] = []
    for weld, site in zip(parsed.block.welds(), parsed.sites, strict=True):
        if weld.declared_length_mm is None:
            continue
        diff = weld.length_mm - weld.declared_length_mm
        if abs(diff) > tolerance_mm:
            out.append(Note(site.line, site.length_col,
                            f"weld {weld.id!r} of joint {weld.joint!r} declares {weld.declared_length_mm:g} mm but "
                            f"its segments measure {weld.length_mm:.3f} mm ({diff:+.3f} mm, tolerance "
                            f"{tolerance_mm:g} mm)"))
    return out


def segment_gaps(parsed: ParsedFile, tolerance_mm: float) -> list[Note]:
    """Consecutive segments of a weld whose end and next start are more than
    ``tolerance_mm`` apart (mm). The line is the later segment's."""
    out: list[Note] = []
    for weld, site in zip(parsed.block.welds(), parsed.sites, strict=True):
        for k in range(1, len(weld.segments)):
            gap = float(np.linalg.norm(np.subtract(weld.segments[k].start, weld.segments[k - 1].end)))
            if gap > tolerance_mm:
                out.append(Note(site.segment_lines[k], None,
                                f"segment {k + 1} of weld {weld.id!r} starts {gap:.3f} mm from the end of segment "
                                f"{k} (tolerance {tolerance_mm:g} mm)"))
    return out


def welds_outside_geometry(parsed: ParsedFile, geometry: BlockGeometry, *, margin_mm: float = 50.0) -> list[Note]:
    """One warning when weld points lie outside the geometry's bounding box grown by
    ``margin_mm`` (mm) — usually a unit mismatch (see option ``geometry_unit_mm``)."""
    bounds = geometry.bounds_mm()
    if bounds is None:
        return []
    lo, hi = np.asarray(bounds[0]) - margin_mm, np.asarray(bounds[1]) + margin_mm
    block: Block = parsed.block
    for weld, site in zip(block.welds(), parsed.sites, strict=True):
        for seg, line in zip(weld.segments, site.segment_lines, strict=True):
            for p in (seg.start, seg.end):
                if np.any(np.asarray(p) < lo) or np.any(np.asarray(p) > hi):
                    box = f"[{', '.join(f'{v:g}' for v in bounds[0])}]..[{', '.join(f'{v:g}' for v in bounds[1])}]"
                    return [Note(line, None, f"weld {weld.id!r} point ({', '.join(f'{v:g}' for v in p)}) mm lies "
                                             f"outside the block geometry {box} mm; check geometry_unit_mm")]
    return []
