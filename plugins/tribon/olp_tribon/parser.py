"""Parser of TRIBON welding information files (seed 1 §4.1, Fig. 10) into a Block.

The grammar is documented in ``plugins/tribon/README.md``. Parsing is a recursive
descent over the file's lines (see :mod:`olp_tribon.records`); each ``BEGIN_X`` block
knows the line where it opened so that a missing ``END_X`` names it.

This module imports numpy (through :mod:`olp_core.domain`); the reader imports it lazily.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from pydantic import ValidationError

from olp_core.domain import Block, Joint, Part, Segment, Weld, WeldingConditions
from olp_core.errors import CadFileError
from olp_core.geometry.arcs import DegenerateArcError, arc_through_points
from olp_core.limits import MAX_LINE_CHARS, MAX_NAME_CHARS, MAX_PASSES, MAX_SEGMENTS, MAX_WELDS
from olp_tribon.records import (
    Field,
    Keyword,
    Line,
    check_coordinates,
    fields_of,
    keyword_of,
    number_from,
    point_from,
    points_from,
    split_lines,
)

_POSITION = re.compile(r"[A-Za-z][A-Za-z0-9]*")
_LEVEL = {"INFO": 1, "JOINT": 2, "WELD": 3, "SEGMENT": 4}
_ALLOWED = {
    "INFO": "BEGIN_JOINT, BASE, INFO or END_INFO",
    "JOINT": "BEGIN_WELD or END_JOINT",
    "WELD": "COND, BEGIN_SEGMENT or END_WELD",
    "SEGMENT": "a segment line 'x,y,z; x,y,z x,y,z;' or END_SEGMENT",
}
_JOINT_FORM = "'id; part A; part B; thickness A; thickness B;'"
_WELD_FORM = "'id; position; torch x,y,z; length; [passes; leg;]'"
_SEGMENT_FORM = "'start x,y,z; mid x,y,z end x,y,z;'"


@dataclass(frozen=True)
class Note:
    """A warning found while parsing: line, column, message."""

    line: int
    col: int | None
    message: str


@dataclass
class WeldSite:
    """Where a weld is written: its line, the column of its declared length, the line
    of each of its segments (in order)."""

    joint: str
    weld: str
    line: int
    length_col: int | None
    segment_lines: list[int] = field(default_factory=list)


@dataclass
class ParsedFile:
    """A parsed file: the block, where each weld was written, and the parser's notes."""

    block: Block
    sites: list[WeldSite]
    notes: list[Note]


@dataclass(frozen=True)
class _Open:
    """An open ``BEGIN_<name>`` block and the line where it began."""

    name: str
    line: int


class _Parser:
    def __init__(self, text: str, source: str | None) -> None:
        self.lines = split_lines(text)
        self.path = source
        self.i = 0
        self.sites: list[WeldSite] = []
        self.notes: list[Note] = []
        self.segments = 0

    def check_line_lengths(self) -> None:
        """Refuse a line longer than :data:`~olp_core.limits.MAX_LINE_CHARS` (a weld
        record is under 200 characters; a one-line file of megabytes is not this format)."""
        longest = max(self.lines, key=lambda ln: len(ln.text), default=None)
        if longest is not None and len(longest.text) > MAX_LINE_CHARS:
            raise self.error(f"line is {len(longest.text):,} characters long: at most {MAX_LINE_CHARS:,} are "
                             "accepted (docs/limits.md)", longest.number, MAX_LINE_CHARS + 1)

    def name(self, text: str, line: Line, col: int, what: str) -> str:
        """``text`` when it is at most :data:`~olp_core.limits.MAX_NAME_CHARS` long."""
        if len(text) > MAX_NAME_CHARS:
            raise self.error(f"{what} is {len(text):,} characters long: at most {MAX_NAME_CHARS} are accepted "
                             "(docs/limits.md)", line.number, col)
        return text

    # ------------------------------------------------------------------ helpers
    def error(self, message: str, line: int | None, col: int | None = None) -> CadFileError:
        return CadFileError(message, path=self.path, line=line, column=col)

    def next_line(self) -> Line | None:
        """The next line that is neither blank nor a comment (None at end of file)."""
        while self.i < len(self.lines):
            line = self.lines[self.i]
            self.i += 1
            if not line.is_blank_or_comment:
                return line
        return None

    def eof_error(self, stack: list[_Open]) -> CadFileError:
        last = self.lines[-1] if self.lines else Line(1, "")
        top = stack[-1]
        return self.error(f"unexpected end of file: expected END_{top.name} to close BEGIN_{top.name} of line "
                          f"{top.line} (is the file truncated?)", last.number, len(last.text) + 1)

    def expect_bare(self, kw: Keyword, line: Line) -> None:
        """A block keyword takes no arguments (one ``;`` is allowed)."""
        if kw.rest not in ("", ";"):
            raise self.error(f"unexpected text {kw.rest!r} after {kw.name}", line.number, kw.rest_col)

    def misplaced(self, kw: Keyword, line: Line, stack: list[_Open]) -> CadFileError:
        """The error for keyword ``kw`` met where the innermost open block does not allow it."""
        top = stack[-1]
        if not kw.known:
            return self.error(f"unknown keyword {kw.word!r}: expected {_ALLOWED[top.name]}", line.number, kw.col)
        block = kw.name.split("_", 1)[1] if kw.name.startswith(("BEGIN_", "END_")) else None
        if block is not None and _LEVEL[block] <= _LEVEL[top.name]:
            return self.error(f"expected END_{top.name} to close BEGIN_{top.name} of line {top.line}, got {kw.name}",
                              line.number, kw.col)
        return self.error(f"unexpected {kw.name} inside BEGIN_{top.name} (line {top.line}): "
                          f"expected {_ALLOWED[top.name]}", line.number, kw.col)

    def record_where_keyword(self, line: Line, stack: list[_Open]) -> CadFileError:
        top = stack[-1]
        text = line.text.strip()
        snippet = text if len(text) <= 40 else text[:37] + "..."
        return self.error(f"expected {_ALLOWED[top.name]}, got {snippet!r}", line.number, line.indent_col)

    def record_after(self, opener: str, form: str, stack: list[_Open]) -> tuple[Line, list[Field]]:
        """The record line that must follow ``opener`` (block name or data line)."""
        line = self.next_line()
        if line is None:
            raise self.eof_error(stack)
        kw = keyword_of(line)
        if kw is not None and (kw.known or kw.name.startswith(("BEGIN_", "END_"))):
            raise self.error(f"expected the {form} after {opener}, got {kw.word}", line.number, kw.col)
        return line, fields_of(line.text, 1)

    # ------------------------------------------------------------------ grammar
    def parse(self) -> ParsedFile:
        self.check_line_lengths()
        line = self.next_line()
        if line is None:
            raise self.error("empty file: expected a TRIBON welding information file starting with BEGIN_INFO", 1, 1)
        kw = keyword_of(line)
        if kw is None or kw.name != "BEGIN_INFO":
            got = repr(line.text.strip()[:40])
            raise self.error(f"expected BEGIN_INFO, got {got}", line.number, line.indent_col)
        self.expect_bare(kw, line)
        block = self.info_block(line)
        while (extra := self.next_line()) is not None:
            kw = keyword_of(extra)
            if kw is not None and kw.name == "BEGIN_INFO":
                raise self.error("a second BEGIN_INFO: a file holds one block", extra.number, kw.col)
            raise self.error("unexpected text after END_INFO: expected the end of the file", extra.number,
                             extra.indent_col)
        return ParsedFile(block, self.sites, self.notes)

    def next_keyword_line(self, stack: list[_Open]):
        """The next line, which must start with a keyword: ``(line, keyword)``; end of file
        inside ``stack`` or a record where a keyword belongs is an error."""
        line = self.next_line()
        if line is None:
            raise self.eof_error(stack)
        kw = keyword_of(line)
        if kw is None:
            raise self.record_where_keyword(line, stack)
        return line, kw

    def block_name(self, stack: list[_Open]) -> tuple[str, Line]:
        line = self.next_line()
        if line is None:
            raise self.eof_error(stack)
        text = line.text.strip()
        col = line.indent_col
        m = re.fullmatch(r"'([^']*)'\s*;?", text)
        if m is None:
            raise self.error(f"expected the block name in single quotes, e.g. 'S6G9';, got {text[:40]!r}",
                             line.number, col)
        name = m.group(1).strip()
        if not name:
            raise self.error("the block name is empty: expected e.g. 'S6G9';", line.number, col)
        return self.name(name, line, col, "the block name"), line

    def info_block(self, begin: Line) -> Block:
        stack = [_Open("INFO", begin.number)]
        name, _ = self.block_name(stack)
        joints: list[Joint] = []
        joint_lines: dict[str, int] = {}
        base: tuple[float, float, float, float] | None = None
        base_line = 0
        info: dict[str, str] = {}
        info_lines: dict[str, int] = {}
        while True:
            line, kw = self.next_keyword_line(stack)
            if kw.name == "END_INFO":
                self.expect_bare(kw, line)
                break
            if kw.name == "BEGIN_JOINT":
                self.expect_bare(kw, line)
                joint = self.joint_block(line, stack)
                if joint.id in joint_lines:
                    raise self.error(f"duplicate joint id {joint.id!r} (first at line {joint_lines[joint.id]})",
                                     joint.source_line, self.lines[(joint.source_line or 1) - 1].indent_col)
                joint_lines[joint.id] = joint.source_line or 0
                joints.append(joint)
            elif kw.name == "BASE":
                if base is not None:
                    raise self.error(f"a second BASE line (first at line {base_line})", line.number, kw.col)
                base = self.base_values(kw, line)
                base_line = line.number
            elif kw.name == "INFO":
                key, value = self.info_pair(kw, line)
                if key in info:
                    raise self.error(f"duplicate INFO key {key!r} (first at line {info_lines[key]})",
                                     line.number, kw.rest_col)
                info[key], info_lines[key] = value, line.number
            else:
                raise self.misplaced(kw, line, stack)
        if not joints:
            self.notes.append(Note(begin.number, None, f"block {name!r} has no joints"))
        parts = self.parts_from_joints(joints)
        try:
            return Block(name=name, source=self.path, joints=joints, parts=parts, base=base, info=info)
        except ValidationError as exc:  # pragma: no cover - every field is checked above
            raise self.error(f"invalid block: {exc.errors()[0]['msg']}", begin.number) from None

    def base_values(self, kw: Keyword, line: Line) -> tuple[float, float, float, float]:
        fields = fields_of(kw.rest, kw.rest_col)
        if len(fields) != 1:
            raise self.error("expected one field after BASE: 'BASE x,y,z,rz;'", line.number, fields[1].col)
        values = point_from(fields[0], self.path, line.number, n=4, what="BASE x,y,z,rz (mm, mm, mm, deg)")
        return (values[0], values[1], values[2], values[3])

    def info_pair(self, kw: Keyword, line: Line) -> tuple[str, str]:
        rest = kw.rest[:-1].rstrip() if kw.rest.endswith(";") else kw.rest
        key, eq, value = rest.partition("=")
        if not eq or not key.strip():
            raise self.error(f"expected 'INFO key=value;', got {kw.rest!r}", line.number, kw.rest_col)
        value = value.strip()
        if len(value) >= 2 and value[0] == value[-1] == "'":
            value = value[1:-1]
        return self.name(key.strip(), line, kw.rest_col, "the INFO key"), self.name(value, line, kw.rest_col,
                                                                                  "the INFO value")

    def joint_block(self, begin: Line, outer: list[_Open]) -> Joint:
        stack = [*outer, _Open("JOINT", begin.number)]
        line, fields = self.record_after("BEGIN_JOINT", f"joint line {_JOINT_FORM}", stack)
        if len(fields) != 5:
            col = fields[5].col if len(fields) > 5 else line.indent_col
            raise self.error(f"expected the joint line {_JOINT_FORM} (5 fields), got {len(fields)} fields",
                             line.number, col)
        jid, pa, pb = (self.nonempty(f, line, what) for f, what in
                       zip(fields[:3], ("a joint id", "the name of part A", "the name of part B")))
        ta, tb = (self.positive(f, line, "a positive plate thickness in mm") for f in fields[3:5])
        welds: list[Weld] = []
        weld_lines: dict[str, int] = {}
        while True:
            nxt, kw = self.next_keyword_line(stack)
            if kw.name == "END_JOINT":
                self.expect_bare(kw, nxt)
                break
            if kw.name != "BEGIN_WELD":
                raise self.misplaced(kw, nxt, stack)
            self.expect_bare(kw, nxt)
            if len(self.sites) >= MAX_WELDS:
                raise self.error(f"more than {MAX_WELDS:,} welds: at most that many are accepted in one file "
                                 "(docs/limits.md)", nxt.number, kw.col)
            weld, id_col = self.weld_block(nxt, stack, jid)
            if weld.id in weld_lines:
                raise self.error(f"duplicate weld id {weld.id!r} in joint {jid!r} (first at line "
                                 f"{weld_lines[weld.id]})", weld.source_line, id_col)
            weld_lines[weld.id] = weld.source_line or 0
            welds.append(weld)
        if not welds:
            self.notes.append(Note(line.number, None, f"joint {jid!r} has no welds"))
        return Joint(id=jid, part_a=pa, part_b=pb, thickness_a_mm=ta, thickness_b_mm=tb, welds=welds,
                     source_line=line.number)

    def weld_block(self, begin: Line, outer: list[_Open], joint_id: str) -> tuple[Weld, int]:
        stack = [*outer, _Open("WELD", begin.number)]
        line, fields = self.record_after("BEGIN_WELD", f"weld line {_WELD_FORM}", stack)
        if not 4 <= len(fields) <= 6:
            col = fields[6].col if len(fields) > 6 else line.indent_col
            raise self.error(f"expected the weld line {_WELD_FORM} (4 to 6 fields), got {len(fields)} fields",
                             line.number, col)
        wid = self.nonempty(fields[0], line, "a weld id")
        position = fields[1].text
        if not _POSITION.fullmatch(position):
            raise self.error(f"expected a welding position code (H, V, F, OH, ...), got {position!r}",
                             line.number, fields[1].col)
        torch = self.unit_torch(fields[2], line)
        declared = None if fields[3].text == "" else self.positive(fields[3], line, "the weld length in mm")
        passes = 1
        if len(fields) > 4 and fields[4].text != "":
            p = number_from(fields[4], self.path, line.number, what="a number of passes")
            if p < 1 or p != int(p) or p > MAX_PASSES:
                raise self.error(f"expected a whole number of passes from 1 to {MAX_PASSES}, got "
                                 f"{fields[4].text!r}", line.number, fields[4].col)
            passes = int(p)
        leg = None
        if len(fields) > 5 and fields[5].text != "":
            leg = self.positive(fields[5], line, "a positive leg length in mm")
        site = WeldSite(joint_id, wid, line.number, fields[3].col if declared is not None else None)
        conditions: WeldingConditions | None = None
        cond_line = 0
        segments: list[Segment] = []
        while True:
            nxt, kw = self.next_keyword_line(stack)
            if kw.name == "END_WELD":
                self.expect_bare(kw, nxt)
                if not segments:
                    raise self.error(f"weld {wid!r} (line {line.number}) has no segments: expected BEGIN_SEGMENT "
                                     "before END_WELD", nxt.number, kw.col)
                break
            if kw.name == "COND":
                if conditions is not None:
                    raise self.error(f"a second COND in weld {wid!r} (first at line {cond_line})", nxt.number, kw.col)
                if segments:
                    raise self.error("COND must come before the first BEGIN_SEGMENT of the weld", nxt.number, kw.col)
                conditions, cond_line = self.conditions(kw, nxt), nxt.number
            elif kw.name == "BEGIN_SEGMENT":
                self.expect_bare(kw, nxt)
                segments.extend(self.segment_block(nxt, stack, site))
            else:
                raise self.misplaced(kw, nxt, stack)
        self.sites.append(site)
        weld = Weld(id=wid, joint=joint_id, position=position.upper(), torch=torch, declared_length_mm=declared,
                    segments=segments, passes=passes, leg_mm=leg, conditions=conditions, source_line=line.number)
        return weld, fields[0].col

    def conditions(self, kw: Keyword, line: Line) -> WeldingConditions:
        form = "'COND current_A,voltage_V,speed_mm_s[,wire_m_min[,weave_mm]];'"
        fields = fields_of(kw.rest, kw.rest_col)
        if len(fields) != 1 or not fields[0].text:
            col = fields[1].col if len(fields) > 1 else kw.rest_col
            raise self.error(f"expected {form}", line.number, col)
        pts = points_from(fields[0], self.path, line.number)
        if len(pts) != 1 or not 3 <= len(pts[0][0]) <= 5:
            n = sum(len(p[0]) for p in pts)
            raise self.error(f"expected {form} (3 to 5 numbers separated by ','), got {n}", line.number,
                             fields[0].col)
        values = pts[0][0]
        names = ("welding current in A", "arc voltage in V", "travel speed in mm/s", "wire feed in m/min")
        cols = [c.start() for c in re.finditer(r"[^,\s][^,]*", fields[0].text)]
        for k, (v, what) in enumerate(zip(values, names)):
            if not v > 0:
                raise self.error(f"expected a positive {what}, got {v:g}", line.number, fields[0].col + cols[k])
        if len(values) == 5 and values[4] < 0:
            raise self.error(f"expected a weaving amplitude >= 0 mm, got {values[4]:g}", line.number,
                             fields[0].col + cols[4])
        return WeldingConditions(current_a=values[0], voltage_v=values[1], speed_mm_s=values[2],
                                 wire_feed_m_min=values[3] if len(values) > 3 else None,
                                 weave_mm=values[4] if len(values) > 4 else 0.0, source="file")

    def segment_block(self, begin: Line, outer: list[_Open], site: WeldSite) -> list[Segment]:
        stack = [*outer, _Open("SEGMENT", begin.number)]
        out: list[Segment] = []
        while True:
            line = self.next_line()
            if line is None:
                raise self.eof_error(stack)
            kw = keyword_of(line)
            if kw is None:
                self.segments += 1
                if self.segments > MAX_SEGMENTS:
                    raise self.error(f"more than {MAX_SEGMENTS:,} segments: at most that many are accepted in one "
                                     "file (docs/limits.md)", line.number, line.indent_col)
                out.append(self.segment(line))
                site.segment_lines.append(line.number)
                continue
            if kw.name == "END_SEGMENT":
                self.expect_bare(kw, line)
                if not out:
                    raise self.error(f"BEGIN_SEGMENT of line {begin.number} has no segment lines: expected "
                                     f"{_SEGMENT_FORM}", line.number, kw.col)
                return out
            raise self.misplaced(kw, line, stack)

    def segment(self, line: Line) -> Segment:
        fields = fields_of(line.text, 1)
        groups = [points_from(f, self.path, line.number) for f in fields]
        shape = [len(g) for g in groups]
        if shape not in ([1, 2], [1, 1, 1]):
            n = sum(shape)
            empty = next((f for f, g in zip(fields, groups) if not g), None)
            if n == 3 and empty is not None:  # e.g. a line that starts with ';'
                raise self.error(f"expected a segment line {_SEGMENT_FORM}, got an empty field", line.number,
                                 empty.col)
            if n == 3:  # the start field holds two or three points
                raise self.error(f"expected ';' after the start point: a segment line is {_SEGMENT_FORM}",
                                 line.number, groups[0][1][1].col)
            raise self.error(f"expected a segment line {_SEGMENT_FORM} with 3 points, got {n} "
                             f"point{'s' if n != 1 else ''}" + (" (write mid 0,0,0 for a straight segment)"
                                                                if n == 2 else ""),
                             line.number, line.indent_col)
        pts = [p for g in groups for p in g]
        for values, f in pts:
            check_coordinates(values, f, self.path, line.number)
        start, mid, end = (tuple(p[0]) for p in pts)
        if all(c == 0.0 for c in mid):
            if start == end:
                self.notes.append(Note(line.number, line.indent_col, "straight segment of zero length "
                                                                     "(start equals end)"))
            return Segment(start=start, mid=None, end=end)
        try:
            arc_through_points(start, mid, end)
        except DegenerateArcError:
            raise self.error("the arc's start, mid and end points are collinear (or coincide), so no circle passes "
                             "through them; for a straight segment write the mid point as 0,0,0",
                             line.number, pts[1][1].col) from None
        return Segment(start=start, mid=mid, end=end)

    # ------------------------------------------------------------------ values
    def nonempty(self, f: Field, line: Line, what: str) -> str:
        if not f.text:
            raise self.error(f"expected {what}, got nothing", line.number, f.col)
        return self.name(f.text, line, f.col, what.removeprefix("a ").removeprefix("the "))

    def positive(self, f: Field, line: Line, what: str) -> float:
        v = number_from(f, self.path, line.number, what=what)
        if not v > 0:
            raise self.error(f"expected {what}, got {f.text!r}", line.number, f.col)
        return v

    def unit_torch(self, f: Field, line: Line) -> tuple[float, float, float]:
        x, y, z = point_from(f, self.path, line.number, what="a torch direction x,y,z")
        n = math.sqrt(x * x + y * y + z * z)
        if n < 1e-9:
            raise self.error(f"the torch direction vector {f.text!r} has length zero: expected a direction x,y,z",
                             line.number, f.col)
        return (x / n, y / n, z / n)

    def parts_from_joints(self, joints: list[Joint]) -> list[Part]:
        """The block's parts in order of first mention, with their thickness (mm)."""
        parts: dict[str, tuple[float, int]] = {}
        for j in joints:
            for name, t in ((j.part_a, j.thickness_a_mm), (j.part_b, j.thickness_b_mm)):
                if name not in parts:
                    parts[name] = (t, j.source_line or 0)
                elif parts[name][0] != t:
                    first_t, first_line = parts[name]
                    self.notes.append(Note(j.source_line or 0, None,
                                           f"part {name!r} is {t:g} mm thick here but {first_t:g} mm at line "
                                           f"{first_line}; keeping {first_t:g} mm"))
        return [Part(name=n, thickness_mm=t) for n, (t, _) in parts.items()]


def parse_welding_information(text: str, *, source: str | None = "<string>") -> ParsedFile:
    """Parse the text of a TRIBON welding information file.

    Parameters
    ----------
    text : str
        The file's text (any of CRLF, CR, LF line ends).
    source : str or None
        The file name used in errors and stored as ``Block.source``.

    Returns
    -------
    ParsedFile
        The :class:`~olp_core.domain.Block` (positions in {O}, mm; torch vectors
        normalised), where each weld was written, and the parser's warnings.

    Raises
    ------
    CadFileError
        On any malformed input, naming line and column.
    """
    return _Parser(text, source).parse()
