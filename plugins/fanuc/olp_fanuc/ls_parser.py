"""Reading FANUC .LS text into an :class:`~olp_fanuc.ls_format.LsProgram`.

Accepts the writer's output and hand-written programs in the controller's layout: CRLF
or LF line endings, TABs or spaces between /ATTR keys and ``=``, any padding before
``;``, ``CONFIG`` or ``KONFIG`` (German controllers), ``'N U T,0,0,0'`` without spaces,
``GP1 :``. Every error is one :class:`~olp_core.errors.ProgramFileError` naming the
file, the line and (where it helps) the column, and what was expected there.

Units as in :mod:`olp_fanuc.ls_format`: mm and degrees.
"""

from __future__ import annotations

import re
from pathlib import Path

from pydantic import ValidationError

from olp_core.errors import ProgramFileError
from olp_core.limits import MAX_COORDINATE, MAX_LS_BYTES, magnitude_problem, regular_file_bytes
from olp_fanuc.ls_format import FanucConfig, GroupPosition, LsAttributes, LsLine, LsPosition, LsProgram

_SECTIONS = ("/ATTR", "/APPL", "/MN", "/POS", "/END")
MAX_LINE_LENGTH = 1024
"""Longest line accepted: program lines are short (a teach pendant shows about 40
characters; comments and /ATTR values stay far below this)."""
_NUM = r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
_ATTR = re.compile(r"^\s*([A-Z_]+)\s*=\s*(.*?)\s*;\s*$")
_TCD_ITEM = re.compile(r"^\s*(?:TCD:)?\s*([A-Z_]+)\s*=\s*(-?\d+)\s*([,;])\s*$")
_DATE = re.compile(r"^DATE\s+(\d\d-\d\d-\d\d)\s+TIME\s+(\d\d:\d\d:\d\d)$")
_MN_NUMBERED = re.compile(r"^\s*(\d+):(.*)$")
_MN_CONT = re.compile(r"^\s+:(.*)$")
_P_HEAD = re.compile(r'^P\[(\d+)(?::"?([^"\]]*)"?)?\]\s*\{\s*$')
_GP = re.compile(r"^\s*GP(\d+)\s*:\s*$")
_UFUT = re.compile(r"^\s*UF\s*:\s*(\d+)\s*,\s*UT\s*:\s*(\d+)\s*,\s*(?:(?:CONFIG|KONFIG)\s*:\s*'([^']*)'\s*,)?\s*$")
_CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f]")
"""Control characters other than TAB (line ends are split off before the check)."""
MAX_TURN = 8
"""Largest turn number accepted in a CONFIG (8 turns = 2,880°; the M-6iB's J6 spans
±360°, turns -1..1; :func:`olp_fanuc.checks.turn_problems` narrows it to a model's reach)."""
_VALUE = re.compile(r"([A-Z]\d?)\s*=\s*(" + _NUM + r")\s*(mm|deg)")


class _Reader:
    def __init__(self, text: str, path: str | Path | None) -> None:
        self.path = str(path) if path is not None else "<text>"
        self.lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
        if self.lines and self.lines[-1] == "":
            self.lines.pop()
        self.i = 0  # index of the next line
        for n, line in enumerate(self.lines, start=1):
            if len(line) > MAX_LINE_LENGTH:
                raise ProgramFileError(f"line is {len(line):,} characters long: expected at most {MAX_LINE_LENGTH} "
                                       "(is this an .LS program?)", path=self.path, line=n, column=MAX_LINE_LENGTH + 1)
            if not line.isascii():
                k = next(i for i, ch in enumerate(line) if ord(ch) > 127)
                raise ProgramFileError(f"character {line[k]!r} is not ASCII: .LS files are ASCII text", path=self.path,
                                       line=n, column=k + 1)
            bad = _CONTROL.search(line)
            if bad is not None:
                raise ProgramFileError(f"control character {ord(bad.group()):#04x}: an .LS program is printable "
                                       "ASCII text (TAB allowed)", path=self.path, line=n, column=bad.start() + 1)

    def error(self, message: str, line: int | None = None, column: int | None = None) -> ProgramFileError:
        return ProgramFileError(message, path=self.path, line=line if line is not None else self.i, column=column)

    def peek(self) -> str | None:
        return self.lines[self.i] if self.i < len(self.lines) else None

    def next(self) -> str:
        if self.i >= len(self.lines):
            raise ProgramFileError("file ends before /END", path=self.path, line=len(self.lines) + 1)
        s = self.lines[self.i]
        self.i += 1
        return s

    def at_section(self) -> bool:
        s = self.peek()
        return s is not None and s.strip().split(" ")[0] in _SECTIONS


def _col(line: str, token: str) -> int:
    k = line.find(token)
    return k + 1 if k >= 0 else 1


def _parse_prog(r: _Reader) -> tuple[str, str | None]:
    line = r.next()
    m = re.match(r"^/PROG\s+(\S+)(?:\s+(\S.*?))?\s*$", line)
    if not m:
        raise r.error("expected '/PROG  NAME' as the first line", column=1)
    return m.group(1), m.group(2)


def _parse_attr(r: _Reader) -> LsAttributes:
    if r.next().strip() != "/ATTR":
        raise r.error("expected /ATTR after the /PROG line", column=1)
    values: dict[str, object] = {}
    extra: list[tuple[str, str]] = []
    tcd: list[tuple[str, int]] = []
    keys = {"OWNER": "owner", "COMMENT": "comment", "PROG_SIZE": "prog_size", "CREATE": "create",
            "MODIFIED": "modified", "FILE_NAME": "file_name", "VERSION": "version", "LINE_COUNT": "line_count",
            "MEMORY_SIZE": "memory_size", "PROTECT": "protect", "DEFAULT_GROUP": "default_group",
            "CONTROL_CODE": "control_code"}
    ints = {"prog_size", "version", "line_count", "memory_size"}
    while not r.at_section():
        line = r.next()
        n = r.i
        if not line.strip():
            continue
        if line.lstrip().startswith("TCD:"):
            while True:
                m = _TCD_ITEM.match(line)
                if not m:
                    raise r.error("expected 'NAME = integer,' in the TCD block", n, 1)
                tcd.append((m.group(1), int(m.group(2))))
                if m.group(3) == ";":
                    break
                line = r.next()
                n = r.i
            continue
        m = _ATTR.match(line)
        if not m:
            raise r.error("expected 'KEY = value;' in /ATTR", n, 1)
        key, raw = m.group(1), m.group(2)
        if key not in keys:
            extra.append((key, raw))
            continue
        field = keys[key]
        if field in ints:
            try:
                values[field] = int(raw)
            except ValueError:
                raise r.error(f"{key} must be an integer, not {raw!r}", n, _col(line, raw)) from None
        elif field in ("create", "modified"):
            d = _DATE.match(raw)
            if not d:
                raise r.error(f"{key} must be 'DATE yy-mm-dd  TIME hh:mm:ss', not {raw!r}", n, _col(line, raw))
            values[field] = f"{d.group(1)} {d.group(2)}"
        elif field == "comment":
            if not (len(raw) >= 2 and raw[0] == raw[-1] == '"'):
                raise r.error('COMMENT must be in double quotes', n, _col(line, raw))
            values[field] = raw[1:-1]
        else:
            values[field] = raw
    if tcd:
        values["tcd"] = tcd
    values["extra"] = extra
    try:
        return LsAttributes(**values)
    except ValidationError as exc:
        err = exc.errors()[0]
        raise r.error(f"/ATTR {'.'.join(map(str, err['loc'])).upper()}: {err['msg']}") from None


def _parse_appl(r: _Reader) -> list[str] | None:
    s = r.peek()
    if s is None or s.strip() != "/APPL":
        return None
    r.next()
    out = []
    while not r.at_section():
        out.append(r.next())
    return out


def _strip_end(text: str) -> tuple[str, bool]:
    t = text.rstrip()
    if t.endswith(";"):
        return t[:-1].rstrip(), True
    return t, False


def _parse_mn(r: _Reader) -> tuple[list[LsLine], list[int]]:
    line = r.next()
    if line.strip() != "/MN":
        raise r.error("expected /MN (the program body)", column=1)
    out: list[LsLine] = []
    where: list[int] = []
    open_line: LsLine | None = None
    while not r.at_section():
        raw = r.next()
        n = r.i
        if not raw.strip():
            raise r.error("empty line in /MN: an empty program line is written '   n:   ;'", n, 1)
        mc = _MN_CONT.match(raw)
        mn = None if mc else _MN_NUMBERED.match(raw)
        if mc:
            if open_line is None:
                raise r.error("continuation line ('    :  ...') without an open instruction before it", n, 1)
            body, ended = _strip_end(mc.group(1).lstrip())
            open_line.continuations.append(body)
        elif mn:
            if open_line is not None:
                raise r.error(f"line {len(out)} is not ended by ';' before the next numbered line", n - 1,
                              len(r.lines[n - 2]) + 1)
            num = int(mn.group(1))
            if num != len(out) + 1:
                raise r.error(f"line number {num} out of order: expected {len(out) + 1}", n, _col(raw, mn.group(1)))
            rest = mn.group(2)
            text = rest if rest[:1] in ("J", "L", "C", "A", "S") and rest[1:2] == " " else rest.strip()
            body, ended = _strip_end(text)
            open_line = LsLine(text=body)
            out.append(open_line)
            where.append(n)
        else:
            raise r.error("expected a numbered program line 'n:...;' or a continuation line '    :  ...;'", n, 1)
        if ended:
            open_line = None
    if open_line is not None:
        raise r.error(f"line {len(out)} of /MN is not ended by ';'", where[-1], 1)
    return out, where


def _value(r: _Reader, m: re.Match, n: int) -> float:
    """The number of a ``K = value unit`` match, at most ``MAX_COORDINATE`` in magnitude."""
    v = float(m.group(2))
    why = magnitude_problem(v, limit=MAX_COORDINATE, unit=m.group(3))
    if why is not None:
        raise r.error(f"{m.group(1)} = {m.group(2)[:40]} {why}", n, m.start(2) + 1)
    return v


def _floats(r: _Reader, line: str, n: int, names: list[str], unit: str | None) -> list[tuple[str, float, str]]:
    items = [(m.group(1), _value(r, m, n), m.group(3), m.start()) for m in _VALUE.finditer(line)]
    got = [it[0] for it in items]
    if got != names:
        want = ", ".join(f"{k} = value {unit or ''}".strip() for k in names)
        raise r.error(f"expected {want}", n, 1)
    if unit is not None:
        for k, _, u, start in items:
            if u != unit:
                raise r.error(f"{k} must be in {unit}, not {u}", n, start + 1)
    return [(k, v, u) for k, v, u, _ in items]


def _parse_group(r: _Reader, gp: int) -> tuple[GroupPosition, dict[int, tuple[int, int]]]:
    """One GPk block; returns it and, per joint index, the (line, column) of its value."""
    line = r.next()
    n = r.i
    m = _UFUT.match(line)
    if not m:
        raise r.error("expected 'UF : n, UT : n,' (and CONFIG : '...', for a Cartesian position)", n, 1)
    uf, ut, conf = int(m.group(1)), int(m.group(2)), m.group(3)
    if not 0 <= uf <= 9:
        raise r.error(f"UF {uf} out of range: user frames are 0..9", n, _col(line, "UF"))
    if not 0 <= ut <= 10:
        raise r.error(f"UT {ut} out of range: tool frames are 1..10", n, _col(line, "UT"))
    where: dict[int, tuple[int, int]] = {}
    if conf is not None:
        try:
            config = FanucConfig.from_text(conf)
        except ValueError as exc:
            raise r.error(str(exc), n, _col(line, conf)) from None
        if any(abs(t) > MAX_TURN for t in config.turns):
            raise r.error(f"CONFIG turn numbers {config.turns}: at most {MAX_TURN} turns either way are accepted "
                          "(docs/limits.md)", n, _col(line, conf))
        l1 = r.next()
        xyz = _floats(r, l1, r.i, ["X", "Y", "Z"], "mm")
        l2 = r.next()
        wpr = _floats(r, l2, r.i, ["W", "P", "R"], "deg")
        v = tuple(x[1] for x in xyz + wpr)
        return GroupPosition(group=gp, uf=uf, ut=ut, config=config, xyzwpr=v), where  # type: ignore[arg-type]
    joints: list[float] = []
    units: list[str] = []
    while True:
        s = r.peek()
        if s is None or not re.match(r"^\s*[JE]\d", s):
            break
        line = r.next()
        n = r.i
        for mm in _VALUE.finditer(line):
            k = mm.group(1)
            expect = f"J{len(joints) + 1}"
            if k != expect:
                raise r.error(f"expected {expect} = value, found {k}", n, mm.start() + 1)
            where[len(joints)] = (n, mm.start(2) + 1)
            joints.append(_value(r, mm, n))
            units.append(mm.group(3))
        if not _VALUE.search(line):
            raise r.error("expected joint values 'J1 = value deg, ...'", n, 1)
    if not joints:
        raise r.error("expected joint values 'J1 = value deg, ...' or a CONFIG for Cartesian values", r.i + 1, 1)
    return GroupPosition(group=gp, uf=uf, ut=ut, joints=joints, joint_units=units), where  # type: ignore[arg-type]


def _parse_pos(r: _Reader) -> tuple[list[LsPosition], dict[int, int], dict[tuple[int, int, int], tuple[int, int]]]:
    line = r.next()
    if line.strip() != "/POS":
        raise r.error("expected /POS (after /MN)", column=1)
    out: list[LsPosition] = []
    head_line: dict[int, int] = {}
    joint_where: dict[tuple[int, int, int], tuple[int, int]] = {}
    while not r.at_section():
        raw = r.next()
        n = r.i
        if not raw.strip():
            continue
        m = _P_HEAD.match(raw.strip())
        if not m:
            raise r.error("expected 'P[n]{' to start a position", n, 1)
        num = int(m.group(1))
        if num < 1:
            raise r.error("position numbers start at 1", n, 3)
        if num in head_line:
            raise r.error(f"P[{num}] is defined twice (first on line {head_line[num]})", n, 1)
        head_line[num] = n
        groups = []
        while True:
            s = r.next()
            k = r.i
            if s.strip() == "};":
                break
            g = _GP.match(s)
            if not g:
                raise r.error(f"expected 'GPn:' or '}};' in P[{num}]", k, 1)
            gp = int(g.group(1))
            if not 1 <= gp <= 8:
                raise r.error(f"GP{gp}: motion groups are GP1..GP8", k, 1)
            grp, where = _parse_group(r, gp)
            for j, lc in where.items():
                joint_where[(num, gp, j)] = lc
            groups.append(grp)
        if not groups:
            raise r.error(f"P[{num}] has no GPn: block", n, 1)
        out.append(LsPosition(number=num, comment=m.group(2), groups=groups))
    return out, head_line, joint_where


class ParsedLs:
    """A parsed program and where its parts are in the file (1-based lines, columns)."""

    def __init__(self, program: LsProgram, path: str, mn_line: list[int], pos_line: dict[int, int],
                 joint_where: dict[tuple[int, int, int], tuple[int, int]], attr_line: int,
                 raw_lines: list[str] | None = None) -> None:
        self.program = program
        self.raw_lines = raw_lines or []
        """The file's lines (without line endings)."""
        self.path = path
        self.mn_line = mn_line
        """File line of each /MN instruction (index = program line − 1)."""
        self.pos_line = pos_line
        """File line of ``P[n]{`` per position number."""
        self.joint_where = joint_where
        """(line, column) of each joint value by (position, group, joint index)."""
        self.attr_line = attr_line

    def column_of(self, line: int, token: str) -> int | None:
        """1-based column of ``token`` on file line ``line`` (None if absent)."""
        if 1 <= line <= len(self.raw_lines):
            k = self.raw_lines[line - 1].find(token)
            return k + 1 if k >= 0 else None
        return None


def parse_ls(text: str, path: str | Path | None = None) -> ParsedLs:
    """Parse .LS text; raises :class:`ProgramFileError` (file, line, column) on the first error."""
    r = _Reader(text, path)
    if not r.lines:
        raise ProgramFileError("empty file: expected '/PROG  NAME'", path=r.path, line=1)
    name, kind = _parse_prog(r)
    attr_line = r.i + 1
    attr = _parse_attr(r)
    appl = _parse_appl(r)
    lines, mn_where = _parse_mn(r)
    positions, pos_line, joint_where = _parse_pos(r)
    end = r.next()
    if end.strip() != "/END":
        raise r.error(f"expected /END, found {end.strip()!r}", column=1)
    while r.peek() is not None:
        s = r.next()
        if s.strip():
            raise r.error("text after /END", column=1)
    try:
        prog = LsProgram(name=name, kind=kind, attr=attr, appl=appl, lines=lines, positions=positions)
    except ValidationError as exc:  # every field is checked above; this names anything missed
        err = exc.errors()[0]
        raise ProgramFileError(f"invalid program: {'.'.join(map(str, err['loc']))}: {err['msg']}", path=r.path,
                               line=1) from None
    return ParsedLs(prog, r.path, mn_where, pos_line, joint_where, attr_line, r.lines)


def program_from_ls_text(text: str, path: str | Path | None = None) -> LsProgram:
    """The :class:`LsProgram` of .LS text (see :func:`parse_ls`)."""
    return parse_ls(text, path).program


def read_ls(path: str | Path) -> ParsedLs:
    """Parse an .LS file (ASCII; bytes that are not are reported with their line)."""
    p = Path(path)
    return parse_ls_bytes(regular_file_bytes(p, max_bytes=MAX_LS_BYTES, what="an .LS file", error=ProgramFileError), p)


def parse_ls_bytes(data: bytes, p: str | Path = "<bytes>") -> ParsedLs:
    """:func:`parse_ls` of a file's bytes: ASCII, no byte-order mark (``p`` names the file)."""
    if data.startswith(b"\xef\xbb\xbf"):
        raise ProgramFileError("starts with a UTF-8 byte-order mark: .LS files are plain ASCII text (save without "
                               "the BOM)", path=p, line=1, column=1)
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ProgramFileError(f"byte 0x{data[exc.start]:02x} is not ASCII: .LS files are ASCII text",
                               path=p, line=line, column=col) from None
    return parse_ls(text, p)
