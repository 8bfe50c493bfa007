"""The lexical layer of the TRIBON welding information format (no numpy here).

A file is a list of lines. A line is blank, a comment (first non-blank characters
``//`` or ``#``), a keyword line (``BEGIN_WELD``, ``COND 250,28,8;`` …) or a record
whose fields are separated by ``;``. Columns are 1-based character positions in the
line (a tab counts as one character).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from olp_core.errors import CadFileError
from olp_core.limits import MAX_COORDINATE, magnitude_problem

#: Keywords the grammar knows (upper case; the file may use any case).
BLOCK_NAMES = ("INFO", "JOINT", "WELD", "SEGMENT")
KEYWORDS = frozenset({*(f"BEGIN_{b}" for b in BLOCK_NAMES), *(f"END_{b}" for b in BLOCK_NAMES), "BASE", "INFO",
                      "COND"})

_LINE_END = re.compile(r"\r\n|\r|\n")
_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")  # ASCII digits only
_POINT_TOKEN = re.compile(r"[^\s,]+|,")


@dataclass(frozen=True)
class Line:
    """One line of the file: 1-based ``number`` and ``text`` without its line end."""

    number: int
    text: str

    @property
    def indent_col(self) -> int:
        """Column of the first non-blank character (1-based)."""
        return len(self.text) - len(self.text.lstrip()) + 1

    @property
    def is_blank_or_comment(self) -> bool:
        s = self.text.strip()
        return not s or s.startswith("//") or s.startswith("#")


@dataclass(frozen=True)
class Keyword:
    """A keyword line: ``word`` as written, ``name`` upper-cased, the text after it."""

    word: str
    name: str
    col: int
    rest: str
    rest_col: int

    @property
    def known(self) -> bool:
        return self.name in KEYWORDS


@dataclass(frozen=True)
class Field:
    """One ``;``-separated field, stripped, and the column where it starts."""

    text: str
    col: int


def split_lines(text: str) -> list[Line]:
    """The lines of ``text`` split at CRLF, CR or LF (a final line end adds no line)."""
    parts = _LINE_END.split(text)
    if len(parts) > 1 and parts[-1] == "":
        parts.pop()
    return [Line(i + 1, t) for i, t in enumerate(parts)]


def keyword_of(line: Line) -> Keyword | None:
    """The keyword of a keyword line, or None for a record.

    A line is a keyword line when its first word is a known keyword or starts with
    ``BEGIN_``/``END_`` (case-insensitive), or when it is a bare word followed by
    something other than ``;`` (``PASSES 2;`` is an unknown keyword; ``J1; A; B; …`` is a
    record).
    """
    start = line.indent_col - 1
    m = _WORD.match(line.text, start)
    if m is None:
        return None
    word = m.group()
    name = word.upper()
    after = line.text[m.end():]
    nxt = after.lstrip()
    if name not in KEYWORDS and not name.startswith(("BEGIN_", "END_")):
        if nxt.startswith(";") or (after and not after[0].isspace()):
            return None  # "J1;..." or "W-1;..." or "527-FR86A-1"
    rest_col = m.end() + (len(after) - len(nxt)) + 1
    return Keyword(word, name, start + 1, nxt.rstrip(), rest_col)


def fields_of(text: str, col: int) -> list[Field]:
    """The ``;``-separated fields of ``text`` (which starts at column ``col``).

    Whitespace around fields is dropped; one trailing ``;`` is optional (it adds no
    empty field).
    """
    out: list[Field] = []
    pos = 0
    for piece in text.split(";"):
        lead = len(piece) - len(piece.lstrip())
        out.append(Field(piece.strip(), col + pos + lead if piece.strip() else col + pos))
        pos += len(piece) + 1
    if len(out) > 1 and out[-1].text == "":
        out.pop()
    return out


def number_from(field: Field, path: str | None, line: int, *, what: str = "a number") -> float:
    """The number written in ``field`` (ASCII digits: ints, decimals, exponents, leading
    sign), at most :data:`~olp_core.limits.MAX_COORDINATE` in magnitude (mm, or the
    field's unit), so that no length computed from the file can overflow."""
    if not _NUMBER.fullmatch(field.text):
        got = repr(field.text) if field.text else "nothing"
        raise CadFileError(f"expected {what}, got {got}", path=path, line=line, column=field.col)
    value = float(field.text)
    why = magnitude_problem(value, limit=MAX_COORDINATE)
    if why is not None:
        raise CadFileError(f"number {_short(field.text)} {why}", path=path, line=line, column=field.col)
    return value


def _short(text: str, n: int = 40) -> str:
    """``repr(text)``, cut to about ``n`` characters."""
    return repr(text if len(text) <= n else text[:n - 3] + "...")


def points_from(field: Field, path: str | None, line: int) -> list[tuple[list[float], Field]]:
    """The points of ``field``: numbers joined by ``,``; whitespace not next to a comma
    separates two points (``0,0,0 1836,500,314`` holds two points).

    Returns each point's coordinates (any count; the caller checks it) with the field
    of its text.
    """
    points: list[tuple[list[Field], int]] = []
    current: list[Field] = []
    start = field.col
    last_comma = False
    for m in _POINT_TOKEN.finditer(field.text):
        col = field.col + m.start()
        if m.group() == ",":
            if not current or last_comma:
                raise CadFileError("expected a number before ','", path=path, line=line, column=col)
            last_comma = True
            continue
        if current and not last_comma:
            points.append((current, start))
            current = []
        if not current:
            start = col
        current.append(Field(m.group(), col))
        last_comma = False
    if last_comma:
        raise CadFileError("expected a number after ','", path=path, line=line,
                           column=field.col + len(field.text))
    if current:
        points.append((current, start))
    out = []
    for coords, col in points:
        values = [number_from(c, path, line) for c in coords]
        end = coords[-1].col + len(coords[-1].text)
        out.append((values, Field(field.text[col - field.col:end - field.col], col)))
    return out


def point_from(field: Field, path: str | None, line: int, *, n: int = 3, what: str = "a point x,y,z") -> list[float]:
    """Exactly one point of ``n`` coordinates in ``field``."""
    pts = points_from(field, path, line)
    if not pts:
        raise CadFileError(f"expected {what}, got nothing", path=path, line=line, column=field.col)
    if len(pts) > 1:
        raise CadFileError(f"expected {what}, got {len(pts)} points {field.text!r} (separate fields with ';')",
                           path=path, line=line, column=pts[1][1].col)
    values, f = pts[0]
    check_coordinates(values, f, path, line, n=n, what=what)
    return values


def check_coordinates(values: list[float], field: Field, path: str | None, line: int, *, n: int = 3,
                      what: str = "a point x,y,z") -> None:
    """Raise unless ``values`` has ``n`` coordinates."""
    if len(values) != n:
        raise CadFileError(f"expected {what} with {n} coordinates, got {len(values)} ({field.text!r})",
                           path=path, line=line, column=field.col)
