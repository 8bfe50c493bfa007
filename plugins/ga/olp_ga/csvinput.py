"""Reading the ``olp sequence`` input: a CSV of points (mm) or joint configurations (degrees).

Format: optional comment lines starting with ``#``; a header row; one task per row.
Columns named ``id``, ``point``, ``name``, ``label`` or ``i`` are labels (not costs);
a column named ``region`` or ``mu`` gives seed 2's region value μ (eq. 6); every other
column must hold a number: x, y[, z] in mm, or the joint angles in degrees.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

from olp_core.errors import UserInputError
from olp_core.limits import (
    MAX_COORDINATE,
    MAX_TASK_CSV_BYTES,
    MAX_TASKS,
    ascii_number,
    magnitude_problem,
    regular_file_bytes,
)

LABEL_COLUMNS = {"id", "point", "name", "label", "i"}
REGION_COLUMNS = {"region", "mu"}


@dataclass
class TaskTable:
    """Rows of the CSV: ``values`` (n, d) numbers, ``labels`` (n,), ``region`` (n,) or None,
    ``columns`` the d value-column names, ``lines`` the file line of each row."""

    columns: list[str]
    values: list[list[float]]
    labels: list[str]
    region: list[float] | None
    lines: list[int] = field(default_factory=list)


def _cell_number(cell: str, column: str, path: Path, line: int, col: int) -> float:
    """The number in a CSV cell: ASCII digits, at most ``MAX_COORDINATE`` in magnitude
    (mm or degrees); else a :class:`UserInputError` naming file, line and column."""
    v = ascii_number(cell)
    if v is None:
        text = cell.strip()
        if text.lower().lstrip("+-") in ("nan", "inf", "infinity"):
            raise UserInputError(f"expected a finite number in column {column!r}", path=path, line=line, column=col)
        shown = text if len(text) <= 40 else text[:37] + "..."
        raise UserInputError(f"expected a number in column {column!r}, found {shown!r}", path=path, line=line,
                             column=col)
    why = magnitude_problem(v, limit=MAX_COORDINATE, unit="(mm or degrees)")
    if why is not None:
        raise UserInputError(f"number {cell.strip()[:40]!r} in column {column!r} {why}", path=path, line=line,
                             column=col)
    return v


def read_task_csv(path: str | Path) -> TaskTable:
    """Parse ``path``; raises :class:`UserInputError` naming file, line and column.

    Limits (docs/limits.md): at most ``MAX_TASK_CSV_BYTES`` bytes and ``MAX_TASKS``
    rows; numbers in ASCII digits, at most ``MAX_COORDINATE`` in magnitude."""
    p = Path(path)
    return task_table_from_bytes(regular_file_bytes(p, max_bytes=MAX_TASK_CSV_BYTES, what="a CSV file"), p)


def task_table_from_bytes(raw: bytes, path: str | Path = "<bytes>") -> TaskTable:
    """:func:`read_task_csv` of a file's bytes (``path`` names it in errors)."""
    p = path
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        column = e.start - (raw.rfind(b"\n", 0, e.start) + 1) + 1
        raise UserInputError(f"byte 0x{raw[e.start]:02x} is not UTF-8: expected a UTF-8 (or ASCII) CSV file",
                             path=p, line=line, column=column) from None
    header = None
    cols: list[str] = []
    values, labels, region, lines = [], [], [], []
    value_idx: list[int] = []
    label_idx = region_idx = None
    for lineno, row in enumerate(csv.reader(text.splitlines()), start=1):
        if not row or all(not c.strip() for c in row) or row[0].lstrip().startswith("#"):
            continue
        if header is None:
            header = [c.strip().lower() for c in row]
            for j, h in enumerate(header):
                if h in header[:j]:
                    raise UserInputError(f"column {h!r} appears twice in the header", path=p, line=lineno,
                                         column=j + 1)
            for j, h in enumerate(header):
                if h in LABEL_COLUMNS and label_idx is None:
                    label_idx = j
                elif h in REGION_COLUMNS and region_idx is None:
                    region_idx = j
                else:
                    value_idx.append(j)
                    cols.append(h)
            if not value_idx:
                raise UserInputError("the header names no value columns (expected x, y[, z] or joint angles)",
                                     path=p, line=lineno)
            for j, h in enumerate(header):
                try:
                    float(h)
                except ValueError:
                    continue
                raise UserInputError(f"expected a header row with column names, found the number {row[j]!r}",
                                     path=p, line=lineno, column=j + 1)
            continue
        if len(row) != len(header):
            raise UserInputError(f"expected {len(header)} columns, found {len(row)}", path=p, line=lineno)
        if len(values) >= MAX_TASKS:
            raise UserInputError(f"more than {MAX_TASKS:,} rows: at most that many tasks are accepted "
                                 "(docs/limits.md)", path=p, line=lineno)
        vals = [_cell_number(row[j], header[j], p, lineno, j + 1) for j in value_idx]
        values.append(vals)
        labels.append(row[label_idx].strip() if label_idx is not None else str(len(labels)))
        if region_idx is not None:
            region.append(_cell_number(row[region_idx], header[region_idx], p, lineno, region_idx + 1))
        lines.append(lineno)
    if header is None:
        raise UserInputError("the file is empty (expected a header row and one task per row)", path=p)
    if not values:
        raise UserInputError("no rows after the header (expected one task per row)", path=p)
    return TaskTable(cols, values, labels, region if region_idx is not None else None, lines)
