"""Marker observation files: what the gantry's vision sensor writes, one CSV per block.

``marker,x_vision_mm,y_vision_mm,gantry_x_mm,gantry_y_mm,gantry_rz_deg``: per marker its
reading (mm, in the sensor's frame) and the gantry pose at the time (the sensor's base
frame {B} in {W}: mm, degrees). Used by :mod:`olp_core.floor.markers` (which re-exports it).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field

from olp_core.errors import UserInputError

MARKER_LABELS: tuple[str, ...] = ("M1", "M2", "M3")
"""The labels of a block's three markers, in the order :func:`olp_core.floor.markers.design_markers_mm` returns them."""

MARKER_COLUMNS: tuple[str, ...] = ("marker", "x_vision_mm", "y_vision_mm", "gantry_x_mm", "gantry_y_mm",
                                   "gantry_rz_deg")
"""The header of a marker observation file, in the order the vision sensor writes it."""

MAX_MARKER_FILE_BYTES = 1 << 20
"""Largest marker observation file read, bytes (three markers take about 200 bytes)."""


class MarkerFileError(UserInputError):
    """A marker observation file is malformed (exit 2, ``file:line: what was expected``)."""


# --------------------------------------------------------------------------------------
# Marker observation files
# --------------------------------------------------------------------------------------


class MarkerReading(BaseModel):
    """One marker as the vision sensor saw it: its reading and the gantry pose at the time.

    ``gantry_x_mm``, ``gantry_y_mm``, ``gantry_rz_deg``: the sensor's base frame {B} in {W}
    (its z does not matter: the markers lie on the floor plane). ``source_line``: the line of
    the observation file, when read from one.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)

    marker: str = Field(min_length=1)
    x_vision_mm: float
    y_vision_mm: float
    gantry_x_mm: float
    gantry_y_mm: float
    gantry_rz_deg: float
    source_line: int | None = None


def _number(text: str, column: str, path: str, line: int) -> float:
    from olp_core.limits import MAX_COORDINATE, ascii_number, magnitude_problem

    v = ascii_number(text)
    if v is None:
        raise MarkerFileError(f"column {column}: expected a number in mm (degrees for gantry_rz_deg), got {text!r}",
                              path=path, line=line)
    why = magnitude_problem(v, limit=MAX_COORDINATE, unit="deg" if column.endswith("_deg") else "mm")
    if why:
        raise MarkerFileError(f"column {column}: {text!r} {why}", path=path, line=line)
    return v


def parse_marker_text(text: str, *, source: str = "<markers>",
                      labels: tuple[str, ...] = MARKER_LABELS) -> list[MarkerReading]:
    """The readings of a marker observation file's ``text`` (see :func:`read_marker_file`)."""
    out: list[MarkerReading] = []
    header: list[str] | None = None
    seen: dict[str, int] = {}
    header_line = 0
    for n, raw in enumerate(text.splitlines(), start=1):
        s = raw.strip()
        if not s or s.startswith("#"):
            continue
        cells = [c.strip() for c in next(csv.reader(io.StringIO(s)))]
        if header is None:
            header, header_line = cells, n
            missing = [c for c in MARKER_COLUMNS if c not in cells]
            unknown = [c for c in cells if c not in MARKER_COLUMNS]
            if missing or unknown or len(set(cells)) != len(cells):
                what = (f"missing column {', '.join(missing)}" if missing
                        else f"unknown column {', '.join(unknown)}" if unknown else "a column named twice")
                raise MarkerFileError(f"header: {what}; expected the header {','.join(MARKER_COLUMNS)}",
                                      path=source, line=n)
            continue
        if len(cells) != len(header):
            raise MarkerFileError(f"{len(cells)} fields; expected {len(header)} ({','.join(header)})",
                                  path=source, line=n)
        row = dict(zip(header, cells))
        label = row["marker"]
        if label not in labels:
            raise MarkerFileError(f"unknown marker {label!r}; expected one of {', '.join(labels)}", path=source, line=n)
        if label in seen:
            raise MarkerFileError(f"marker {label} appears twice (first on line {seen[label]}); expected each once",
                                  path=source, line=n)
        seen[label] = n
        values = {c: _number(row[c], c, source, n) for c in MARKER_COLUMNS[1:]}
        out.append(MarkerReading(marker=label, source_line=n, **values))
    if header is None:
        raise MarkerFileError(f"empty; expected the header {','.join(MARKER_COLUMNS)} and one line per marker",
                              path=source, line=1)
    if len(out) < len(labels):
        missing_labels = [m for m in labels if m not in seen]
        raise MarkerFileError(f"{len(out)} marker(s); expected {len(labels)} ({', '.join(labels)}): "
                              f"{', '.join(missing_labels)} missing", path=source,
                              line=max([header_line, *seen.values()]))
    return out


def read_marker_file(path: str | Path, *, labels: tuple[str, ...] = MARKER_LABELS) -> list[MarkerReading]:
    """The marker readings of a vision sensor's observation file.

    The file is CSV, UTF-8: the header ``marker,x_vision_mm,y_vision_mm,gantry_x_mm,
    gantry_y_mm,gantry_rz_deg`` (any column order), then one line per marker. Blank lines
    and lines starting with ``#`` are ignored. Every marker of ``labels`` appears exactly
    once.

    Raises
    ------
    MarkerFileError
        ``file:line:`` and what was expected: a missing or unknown column, a field that is
        not an ASCII decimal number (``nan`` too), an unknown or repeated marker label,
        fewer markers than ``labels``, a file that is not UTF-8 or too large.
    """
    from olp_core.limits import regular_file_bytes

    data = regular_file_bytes(path, max_bytes=MAX_MARKER_FILE_BYTES, what="a marker observation file (CSV)",
                              error=MarkerFileError)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise MarkerFileError("not UTF-8 text; expected a marker observation file (CSV)", path=path,
                              line=line) from None
    return parse_marker_text(text, source=str(path), labels=labels)


def marker_file_text(readings: list[MarkerReading], *, comment: str = "", decimals: int = 4) -> str:
    """The observation file of ``readings`` (the inverse of :func:`read_marker_file`); numbers
    with ``decimals`` places, so the same readings give the same bytes."""
    lines = [f"# {c}" for c in comment.splitlines()] if comment else []
    lines.append(",".join(MARKER_COLUMNS))
    for r in readings:
        nums = (r.x_vision_mm, r.y_vision_mm, r.gantry_x_mm, r.gantry_y_mm, r.gantry_rz_deg)
        lines.append(",".join([r.marker] + [f"{v + 0.0:.{decimals}f}" for v in nums]))
    return "\n".join(lines) + "\n"
