"""Reading the ``olp sequence`` input: a CSV of points (mm) or joint configurations (degrees).

Format: optional comment lines starting with ``#``; a header row; one task per row.
Columns named ``id``, ``point``, ``name``, ``label`` or ``i`` are labels (not costs);
a column named ``region`` or ``mu`` gives seed 2's region value μ (eq. 6); every other
column must hold a number: x, y[, z] in mm, or the joint angles in degrees.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

from olp_core.errors import UserInputError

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


def read_task_csv(path: str | Path) -> TaskTable:
    """Parse ``path``; raises :class:`UserInputError` naming file, line and column."""
    p = Path(path)
    if p.is_dir():
        raise UserInputError("is a folder, expected a CSV file", path=p)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise UserInputError("file not found", path=p) from None
    except OSError as e:
        raise UserInputError(f"cannot read the file: {e.strerror or e}", path=p) from None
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
        vals = []
        for j in value_idx:
            try:
                v = float(row[j])
            except ValueError:
                raise UserInputError(f"expected a number in column {header[j]!r}, found {row[j].strip()!r}",
                                     path=p, line=lineno, column=j + 1) from None
            if not math.isfinite(v):
                raise UserInputError(f"expected a finite number in column {header[j]!r}", path=p, line=lineno,
                                     column=j + 1)
            vals.append(v)
        values.append(vals)
        labels.append(row[label_idx].strip() if label_idx is not None else str(len(labels)))
        if region_idx is not None:
            try:
                mu = float(row[region_idx])
            except ValueError:
                raise UserInputError(f"expected a number in column {header[region_idx]!r}, found "
                                     f"{row[region_idx].strip()!r}", path=p, line=lineno,
                                     column=region_idx + 1) from None
            if not math.isfinite(mu):
                raise UserInputError(f"expected a finite number in column {header[region_idx]!r}", path=p,
                                     line=lineno, column=region_idx + 1)
            region.append(mu)
        lines.append(lineno)
    if header is None:
        raise UserInputError("the file is empty (expected a header row and one task per row)", path=p)
    if not values:
        raise UserInputError("no rows after the header (expected one task per row)", path=p)
    return TaskTable(cols, values, labels, region if region_idx is not None else None, lines)
