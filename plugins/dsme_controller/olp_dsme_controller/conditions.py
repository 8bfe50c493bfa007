"""The welding-condition database of seed 1 §2 ("gathered from a database in which all
previous experimental data have been stored").

The data live in a CSV file (the bundled ``data/welding_conditions.csv`` or the user's).
:func:`create_condition_database` loads it into a SQLite file (never inside the installed
package: the writer puts it in the run's output folder) with a proper schema and an index
on the lookup key; :meth:`ConditionDatabase.lookup` answers (position, leg, thickness).

Lookup rule (documented in the README):

1. ``position`` is the welding position code, upper case (``H``, ``V``, ``F`` ...);
2. the leg length is the seam's ``leg_mm``; when it is missing it is taken from the
   thinner plate: ``leg = leg_per_thickness * thickness`` (default 0.4, i.e. a throat of
   about 0.28 t, the usual double-continuous fillet factor);
3. candidate rows have that position, ``thickness_min_mm <= t <= thickness_max_mm`` and a
   leg not smaller than the one asked for (never weld a smaller fillet than designed);
4. the smallest such leg wins; at a thickness-band boundary the band above (larger
   ``thickness_min_mm``) wins; then the earlier CSV row.

Units: mm, A, V, mm/s, m/min.
"""

from __future__ import annotations

import csv
import io
import sqlite3
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from olp_core.domain import WeldingConditions
from olp_core.errors import UserInputError

REQUIRED_COLUMNS = ("position", "leg_mm", "thickness_min_mm", "thickness_max_mm", "passes", "current_a",
                    "voltage_v", "speed_mm_s")
OPTIONAL_COLUMNS = ("wire_feed_m_min", "weave_mm", "process")

SCHEMA = """
CREATE TABLE welding_condition (
    id INTEGER PRIMARY KEY,
    position TEXT NOT NULL,
    leg_mm REAL NOT NULL CHECK (leg_mm > 0),
    thickness_min_mm REAL NOT NULL CHECK (thickness_min_mm > 0),
    thickness_max_mm REAL NOT NULL CHECK (thickness_max_mm >= thickness_min_mm),
    passes INTEGER NOT NULL CHECK (passes >= 1),
    current_a REAL NOT NULL CHECK (current_a > 0),
    voltage_v REAL NOT NULL CHECK (voltage_v > 0),
    speed_mm_s REAL NOT NULL CHECK (speed_mm_s > 0),
    wire_feed_m_min REAL CHECK (wire_feed_m_min IS NULL OR wire_feed_m_min > 0),
    weave_mm REAL NOT NULL DEFAULT 0 CHECK (weave_mm >= 0),
    process TEXT NOT NULL DEFAULT '',
    source_line INTEGER NOT NULL,
    UNIQUE (position, leg_mm, thickness_min_mm, thickness_max_mm)
);
CREATE INDEX welding_condition_key ON welding_condition (position, leg_mm, thickness_min_mm, thickness_max_mm);
"""


def bundled_conditions_csv() -> Path:
    """The CSV shipped with the plugin (FCAW/GMAW fillets, 5-8 mm legs)."""
    return Path(str(resources.files("olp_dsme_controller") / "data" / "welding_conditions.csv"))


@dataclass(frozen=True)
class ConditionRow:
    """One row of the condition table (mm, A, V, mm/s, m/min)."""

    position: str
    leg_mm: float
    thickness_min_mm: float
    thickness_max_mm: float
    passes: int
    current_a: float
    voltage_v: float
    speed_mm_s: float
    wire_feed_m_min: float | None
    weave_mm: float
    process: str
    source_line: int


def condition_rows_from_csv(path: str | Path) -> list[ConditionRow]:
    """Read and check the condition CSV. Bad rows raise :class:`UserInputError` with the line."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise UserInputError("welding-condition file not found", path=path) from None
    except UnicodeDecodeError as e:
        raise UserInputError(f"not UTF-8 text (byte {e.start})", path=path) from None
    reader = csv.reader(io.StringIO(text))
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        raise UserInputError("empty file, expected a header line", path=path, line=1) from None
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise UserInputError(f"header lacks column(s) {', '.join(missing)}", path=path, line=1)
    unknown = [c for c in header if c not in REQUIRED_COLUMNS + OPTIONAL_COLUMNS]
    if unknown:
        raise UserInputError(f"unknown column(s) {', '.join(unknown)}", path=path, line=1)
    rows: list[ConditionRow] = []
    seen: dict[tuple, int] = {}
    for rec in reader:
        line = reader.line_num
        if not rec or all(not c.strip() for c in rec):
            continue
        if len(rec) != len(header):
            raise UserInputError(f"expected {len(header)} fields, found {len(rec)}", path=path, line=line)
        f = dict(zip(header, (c.strip() for c in rec)))

        def num(col: str, *, positive: bool = True, integer: bool = False, optional: bool = False):
            raw = f.get(col, "")  # noqa: B023 - num() is called within this iteration only
            col_no = header.index(col) + 1 if col in header else None
            if raw == "":
                if optional:
                    return None
                raise UserInputError(f"field {col_no} ({col}) is empty", path=path, line=line)  # noqa: B023 - idem
            try:
                v = int(raw) if integer else float(raw)
            except ValueError:
                what = "an integer" if integer else "a number"
                raise UserInputError(f"field {col_no} ({col}): expected {what}, found {raw!r}", path=path,
                                     line=line) from None  # noqa: B023 - called within this iteration
            if (positive and v <= 0) or v < 0 or v != v:
                raise UserInputError(f"field {col_no} ({col}): {raw} must be {'positive' if positive else '>= 0'}",
                                     path=path, line=line)  # noqa: B023 - called within this iteration
            return v

        position = f["position"].upper()
        if not position.isalnum():
            raise UserInputError(f"field 1 (position): expected a position code like H or V, found {f['position']!r}",
                                 path=path, line=line)
        row = ConditionRow(
            position=position, leg_mm=num("leg_mm"), thickness_min_mm=num("thickness_min_mm"),
            thickness_max_mm=num("thickness_max_mm"), passes=num("passes", integer=True),
            current_a=num("current_a"), voltage_v=num("voltage_v"), speed_mm_s=num("speed_mm_s"),
            wire_feed_m_min=num("wire_feed_m_min", optional=True),
            weave_mm=(num("weave_mm", positive=False, optional=True) or 0.0),
            process=f.get("process", ""), source_line=line)
        if row.thickness_max_mm < row.thickness_min_mm:
            raise UserInputError(f"thickness_max_mm {row.thickness_max_mm} < thickness_min_mm {row.thickness_min_mm}",
                                 path=path, line=line)
        key = (row.position, row.leg_mm, row.thickness_min_mm, row.thickness_max_mm)
        if key in seen:
            raise UserInputError(f"repeats the key of line {seen[key]} (position, leg, thickness range)",
                                 path=path, line=line)
        seen[key] = line
        rows.append(row)
    if not rows:
        raise UserInputError("no condition rows", path=path)
    return rows


@dataclass(frozen=True)
class ConditionMatch:
    """A lookup result: the conditions, the pass count and the key in words."""

    conditions: WeldingConditions
    passes: int
    key: str
    """``position/leg/thickness`` as looked up, e.g. ``H/6.2/15.5``."""


class ConditionDatabase:
    """A SQLite welding-condition database (see the module docstring for the lookup rule)."""

    def __init__(self, connection: sqlite3.Connection, source: str) -> None:
        self._con = connection
        self.source = source

    def lookup(self, position: str, leg_mm: float | None, thickness_mm: float, *, seam_id: str,
               leg_per_thickness: float = 0.4) -> ConditionMatch:
        """The conditions for a fillet at ``position`` with leg ``leg_mm`` on a plate of
        ``thickness_mm`` (the thinner one), mm. ``leg_mm=None`` uses ``leg_per_thickness``.

        Raises :class:`UserInputError` naming ``seam_id`` and the key when no row fits.
        """
        pos = position.upper()
        leg = round(leg_mm if leg_mm is not None else leg_per_thickness * thickness_mm, 3)
        key = f"{pos}/{leg:g}/{thickness_mm:g}"
        row = self._con.execute(
            "SELECT current_a, voltage_v, speed_mm_s, wire_feed_m_min, weave_mm, passes, leg_mm FROM welding_condition "
            "WHERE position = ? AND thickness_min_mm <= ? AND ? <= thickness_max_mm AND leg_mm >= ? - 1e-9 "
            "ORDER BY leg_mm ASC, thickness_min_mm DESC, id ASC LIMIT 1",
            (pos, thickness_mm, thickness_mm, leg),
        ).fetchone()
        if row is None:
            how = "" if leg_mm is not None else f" (leg {leg:g} mm = {leg_per_thickness:g} x thickness)"
            raise UserInputError(
                f"seam {seam_id}: no welding condition for position={pos} leg>={leg:g} mm{how} "
                f"thickness={thickness_mm:g} mm in {self.source}")
        cur, volt, speed, feed, weave, passes, _ = row
        cond = WeldingConditions(current_a=cur, voltage_v=volt, speed_mm_s=speed, wire_feed_m_min=feed,
                                 weave_mm=weave, source=f"database {key}")
        return ConditionMatch(conditions=cond, passes=int(passes), key=key)

    def count(self) -> int:
        return int(self._con.execute("SELECT COUNT(*) FROM welding_condition").fetchone()[0])

    def close(self) -> None:
        self._con.close()

    def __enter__(self) -> "ConditionDatabase":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def create_condition_database(db_path: str | Path, csv_path: str | Path | None = None) -> ConditionDatabase:
    """Create (replace) the SQLite file ``db_path`` seeded from ``csv_path`` (default: the
    bundled CSV) and return it open. Rows go in CSV order, so the file is reproducible."""
    csv_path = Path(csv_path) if csv_path is not None else bundled_conditions_csv()
    rows = condition_rows_from_csv(csv_path)
    db_path = Path(db_path)
    db_path.parent.mkdir(parents=True, exist_ok=True)
    if db_path.exists():
        db_path.unlink()
    con = sqlite3.connect(db_path)
    con.executescript(SCHEMA)
    con.executemany(
        "INSERT INTO welding_condition (position, leg_mm, thickness_min_mm, thickness_max_mm, passes, current_a, "
        "voltage_v, speed_mm_s, wire_feed_m_min, weave_mm, process, source_line) VALUES (?,?,?,?,?,?,?,?,?,?,?,?)",
        [(r.position, r.leg_mm, r.thickness_min_mm, r.thickness_max_mm, r.passes, r.current_a, r.voltage_v,
          r.speed_mm_s, r.wire_feed_m_min, r.weave_mm, r.process, r.source_line) for r in rows],
    )
    con.commit()
    return ConditionDatabase(con, source=csv_path.name)
