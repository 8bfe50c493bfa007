"""The DSME standard program (seed 1 §2, Fig. 3) and the job program built from it.

A *standard program* is three text files sharing one name:

- ``<name>.pgm``: numbered robot-language instructions (``001 RHOME V=030.0(%) HF=1``);
- ``<name>.rpy``: the torch orientation of each teaching point, roll pitch yaw in degrees
  and two integer flags (``T02 = 180 0 0 1 1``);
- ``<name>.rule``: the position rule of each teaching point, a rule code and its numbers
  in mm (``T02 G52 2064.0 -2389.0 1680.0``).

Each file starts with a header line ``:<name>.<ext>``. Operands are kept as the tokens
that were read, so a file written back is byte-identical to the file read (the real
data's quirks such as ``V080.0`` without ``=`` or ``PLO`` survive). Parsed values are
available through :meth:`Instruction.args`, :class:`RpyEntry` and :class:`RuleEntry`.

A *job program* (``<name>.job``) is a header naming block, robot, seams, the block's
extent and the welding conditions, followed by the three sections of the standard
program, with the ``ARCON`` lines carrying the condition values (see the plugin README).

Units: mm for positions and distances, mm/s for linear speeds, percent of the maximum
for joint speeds, degrees for angles, A, V, m/min for welding conditions.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from pydantic import BaseModel, ConfigDict, Field, model_validator

from olp_core.errors import ProgramFileError

# --------------------------------------------------------------------------------------
# Instruction grammar
# --------------------------------------------------------------------------------------

_NUM = r"[-+]?\d+(?:\.\d+)?"
TEACHING_POINT = re.compile(r"^T\d{2,}$")
"""A teaching point name: ``T`` and at least two digits (``T01``, ``T123``)."""
REGISTER = re.compile(r"^P\d{2}$")
"""A position register: ``P`` and two digits (``P00`` ... ``P99``)."""
FRAMES = ("BASE", "WORLD", "TOOL")


@dataclass(frozen=True)
class Operand:
    """One operand slot of an instruction: ``key`` in :meth:`Instruction.args`, a full-match
    regex whose group 1 is the value, a converter, a human description for errors."""

    key: str
    pattern: str
    convert: Callable[[str], Any]
    expected: str
    optional: bool = False

    def match(self, token: str) -> Any | None:
        m = re.fullmatch(self.pattern, token)
        if m is None:
            return None
        return self.convert(m.group(1))


def _reg(s: str) -> str:
    return s


def _frame(s: str) -> str:
    return s


_PCT = Operand("speed_pct", rf"V=({_NUM})\(%\)", float, "V=<speed, % of maximum>(%) e.g. V=030.0(%)")
_MMS = Operand("speed_mm_s", rf"V=?({_NUM})", float, "V=<speed mm/s> e.g. V=080.0")
_MMS_EQ = Operand("speed_mm_s", rf"V=({_NUM})", float, "V=<speed mm/s> e.g. V=035.0")
# ``PLO`` (letter O) occurs in the real data of Fig. 3 and means positioning level 0.
_PL = Operand("pl", r"PL=?(\d+|O)", lambda s: 0 if s == "O" else int(s), "PL=<positioning level 0-9>")
_DWELL = Operand("dwell_s", rf"D({_NUM})", float, "D<dwell s>", optional=True)
_TP = Operand("point", r"(T\d{2,})", str, "a teaching point T<nn>")
_TP_MID = Operand("via", r"(T\d{2,})", str, "a mid teaching point T<nn>")
_REG = Operand("register", r"(P\d{2})", _reg, "a register P<nn>")
_CRD = Operand("frame", r"CRD=(BASE|WORLD|TOOL)", _frame, "CRD=BASE, CRD=WORLD or CRD=TOOL")


def _num(key: str, prefix: str, expected: str, optional: bool = False) -> Operand:
    return Operand(key, rf"{re.escape(prefix)}({_NUM})", float, expected, optional)


def _inc(axis: str) -> Operand:
    # the real data writes x= y= z= in lower case; upper case is accepted as well
    return Operand(f"d{axis}_mm", rf"[{axis}{axis.upper()}]=({_NUM})", float, f"{axis}=<offset mm>")


INSTRUCTIONS: dict[str, tuple[Operand, ...]] = {
    "RHOME": (_PCT, Operand("home", r"HF=(\d+)", int, "HF=<home number>")),
    "GETP": (_REG, _num("dx_mm", "", "<dx mm>"), _num("dy_mm", "", "<dy mm>"), _num("dz_mm", "", "<dz mm>"), _CRD),
    "GMOVJ": (_TP, _PCT, _PL),
    "RMOVJ": (_TP, _PCT, _PL),
    "RMOVL": (_TP, _MMS, _PL, _DWELL),
    "RMOVC": (_TP_MID, _TP, _MMS, _PL, _DWELL),
    "RTOUCH": (
        _MMS_EQ,
        _num("dir_x", "X", "X<direction x>"),
        _num("dir_y", "Y", "Y<direction y>"),
        _num("dir_z", "Z", "Z<direction z>"),
        _num("distance_mm", "L", "L<search length mm>"),
        _REG,
    ),
    "RIMOV": (_MMS_EQ, _inc("x"), _inc("y"), _inc("z"), _CRD),
    "PSET": (_REG, _num("x_mm", "", "<x mm>"), _num("y_mm", "", "<y mm>"), _num("z_mm", "", "<z mm>")),
    "ARCON": (),  # special: C<nn> [A= V= S= F= W=], see _parse_arcon
    "ARCOF": (),
    "END": (),
}
"""Operand grammar of every mnemonic (``ARCON`` is parsed by its own rule)."""

_ARCON_KEYS = {"A": "current_a", "V": "voltage_v", "S": "speed_mm_s", "F": "wire_feed_m_min", "W": "weave_mm"}


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Instruction(_Model):
    """One numbered line of a ``.pgm`` file. ``operands`` are the tokens as written."""

    number: int = Field(ge=1)
    mnemonic: str
    operands: tuple[str, ...] = ()
    line: int | None = Field(default=None, exclude=True, repr=False)

    @model_validator(mode="after")
    def _valid(self) -> "Instruction":
        if self.mnemonic not in INSTRUCTIONS:
            raise ProgramFileError(f"unknown mnemonic {self.mnemonic!r}")
        _operand_values(self.mnemonic, list(self.operands), [None] * len(self.operands), None, self.line)
        return self

    def args(self) -> dict[str, Any]:
        """The operands as values keyed by name (mm, mm/s, %, s, A, V, m/min).

        Keys per mnemonic: see :data:`INSTRUCTIONS` (``speed_pct``, ``speed_mm_s``,
        ``point``, ``via``, ``pl``, ``register``, ``frame``, ``dir_x`` ...); ``ARCON`` gives
        ``condition`` and, in a job program, ``current_a``, ``voltage_v``, ``speed_mm_s``,
        ``wire_feed_m_min``, ``weave_mm``.
        """
        return _operand_values(self.mnemonic, list(self.operands), [None] * len(self.operands), None, None)

    def text(self) -> str:
        return " ".join((f"{self.number:03d}", self.mnemonic, *self.operands))


def _fail(msg: str, path, line, column=None):
    raise ProgramFileError(msg, path=path, line=line, column=column)


def _parse_arcon(tokens, cols, path, line) -> dict[str, Any]:
    if not tokens:
        _fail("ARCON needs a condition number C<nn>", path, line)
    m = re.fullmatch(r"C(\d{2,})", tokens[0])
    if m is None:
        _fail(f"expected a condition number C<nn>, found {tokens[0]!r}", path, line, cols[0])
    out: dict[str, Any] = {"condition": int(m.group(1))}
    for tok, col in zip(tokens[1:], cols[1:]):
        m = re.fullmatch(rf"([AVSFW])=({_NUM})", tok)
        if m is None:
            _fail(f"expected A=, V=, S=, F= or W=<number>, found {tok!r}", path, line, col)
        key = _ARCON_KEYS[m.group(1)]
        if key in out:
            _fail(f"{m.group(1)}= given twice", path, line, col)
        out[key] = float(m.group(2))
    given = [k for k in ("current_a", "voltage_v", "speed_mm_s") if k in out]
    if len(tokens) > 1 and len(given) != 3:
        missing = [k for k, v in _ARCON_KEYS.items() if v in ("current_a", "voltage_v", "speed_mm_s") and v not in out]
        _fail(f"ARCON with values needs A=, V= and S=; missing {', '.join(m_ + '=' for m_ in missing)}", path, line)
    return out


def _operand_values(mnemonic, tokens, cols, path, line) -> dict[str, Any]:
    if mnemonic == "ARCON":
        return _parse_arcon(tokens, cols, path, line)
    specs = INSTRUCTIONS[mnemonic]
    out: dict[str, Any] = {}
    i = 0
    for spec in specs:
        if i >= len(tokens):
            if spec.optional:
                continue
            _fail(f"{mnemonic}: missing operand, expected {spec.expected}", path, line,
                  (cols[-1] + len(tokens[-1]) + 1) if tokens and cols[-1] else None)
        value = spec.match(tokens[i])
        if value is None:
            if spec.optional:
                continue
            _fail(f"{mnemonic}: expected {spec.expected}, found {tokens[i]!r}", path, line, cols[i])
        out[spec.key] = value
        i += 1
    if i < len(tokens):
        _fail(f"{mnemonic}: unexpected operand {tokens[i]!r}", path, line, cols[i])
    if "speed_pct" in out and not 0 < out["speed_pct"] <= 100:
        _fail(f"{mnemonic}: speed {out['speed_pct']} % is outside 0 < V <= 100", path, line)
    if "distance_mm" in out and out["distance_mm"] <= 0:
        _fail(f"{mnemonic}: search length must be positive, found {out['distance_mm']}", path, line)
    if mnemonic == "RTOUCH" and out["dir_x"] == out["dir_y"] == out["dir_z"] == 0:
        _fail("RTOUCH: search direction X0 Y0 Z0 is zero", path, line)
    return out


def _tokens_with_columns(text: str) -> tuple[list[str], list[int]]:
    toks, cols = [], []
    for m in re.finditer(r"\S+", text):
        toks.append(m.group(0))
        cols.append(m.start() + 1)
    return toks, cols


# --------------------------------------------------------------------------------------
# The three files
# --------------------------------------------------------------------------------------


class PgmFile(_Model):
    """A ``.pgm`` file: the program name and its instructions in order."""

    name: str
    instructions: tuple[Instruction, ...]

    def points_used(self) -> list[str]:
        """Teaching points the instructions refer to, in order of first use."""
        seen: dict[str, None] = {}
        for ins in self.instructions:
            for tok in ins.operands:
                if TEACHING_POINT.match(tok):
                    seen.setdefault(tok)
        return list(seen)


class RpyEntry(_Model):
    """``T02 = 180 0 0 1 1``: roll, pitch, yaw in degrees and two integer flags.

    The flags are the controller's configuration flags of the point, kept as written
    (generated programs write ``1 1``, the default arm and wrist configuration).
    """

    name: str
    tokens: tuple[str, str, str, str, str]
    line: int | None = Field(default=None, exclude=True, repr=False)

    @property
    def rpy_deg(self) -> tuple[float, float, float]:
        return (float(self.tokens[0]), float(self.tokens[1]), float(self.tokens[2]))

    @property
    def flags(self) -> tuple[int, int]:
        return (int(self.tokens[3]), int(self.tokens[4]))

    @classmethod
    def from_values(cls, name: str, rpy_deg, flags: tuple[int, int] = (1, 1)) -> "RpyEntry":
        return cls(name=name, tokens=(*(format_deg(a) for a in rpy_deg), str(flags[0]), str(flags[1])))

    def text(self) -> str:
        return " ".join((self.name, "=", *self.tokens))


RULE_CODES: dict[str, int] = {"G52": 3, "A52": 7}
"""Rule codes and how many numbers they take (see the README for their meaning)."""


class RuleEntry(_Model):
    """``T02 G52 x y z`` or ``T03 A52 x1 y1 z1 x2 y2 z2 s``: numbers in mm."""

    name: str
    code: str
    tokens: tuple[str, ...]
    line: int | None = Field(default=None, exclude=True, repr=False)

    @property
    def numbers(self) -> tuple[float, ...]:
        return tuple(float(t) for t in self.tokens)

    def position_mm(self, shift_mm=(0.0, 0.0, 0.0)) -> tuple[float, float, float]:
        """The point's position in the base frame, mm.

        ``G52``: ``(x, y, z)``, never shifted. ``A52``: ``p1 + shift + s * unit(p2 - p1)``
        (``p1`` when ``s`` is 0), where ``shift`` is the touch-sensing register ``P00``.
        """
        n = self.numbers
        if self.code == "G52":
            return (n[0], n[1], n[2])
        p1 = [n[i] + shift_mm[i] for i in range(3)]
        d = [n[3 + i] - n[i] for i in range(3)]
        s = n[6]
        length = sum(c * c for c in d) ** 0.5
        if s == 0.0 or length == 0.0:
            return (p1[0], p1[1], p1[2])
        return tuple(p1[i] + s * d[i] / length for i in range(3))  # type: ignore[return-value]

    @classmethod
    def g52(cls, name: str, xyz) -> "RuleEntry":
        return cls(name=name, code="G52", tokens=tuple(format_mm(v) for v in xyz))

    @classmethod
    def a52(cls, name: str, p1, p2, s: float) -> "RuleEntry":
        return cls(name=name, code="A52", tokens=tuple(format_mm(v) for v in (*p1, *p2, s)))

    def text(self) -> str:
        return " ".join((self.name, self.code, *self.tokens))


class RpyFile(_Model):
    name: str
    entries: tuple[RpyEntry, ...]


class RuleFile(_Model):
    name: str
    entries: tuple[RuleEntry, ...]


class StandardProgram(_Model):
    """A standard program: the ``.pgm``, ``.rpy`` and ``.rule`` files of one name."""

    name: str
    pgm: PgmFile
    rpy: RpyFile
    rule: RuleFile

    def unresolved_points(self) -> list[str]:
        """Teaching points used by the program without both an rpy and a rule entry."""
        r = {e.name for e in self.rpy.entries}
        u = {e.name for e in self.rule.entries}
        return [p for p in self.pgm.points_used() if p not in r or p not in u]

    def unused_points(self) -> list[str]:
        """Teaching points with an rpy or rule entry that no instruction uses."""
        used = set(self.pgm.points_used())
        names = dict.fromkeys([e.name for e in self.rpy.entries] + [e.name for e in self.rule.entries])
        return [n for n in names if n not in used]


# --------------------------------------------------------------------------------------
# Number formatting (canonical spellings for generated files)
# --------------------------------------------------------------------------------------


def _clean(x: float, digits: int) -> float:
    v = round(float(x), digits)
    return 0.0 if v == 0 else v


def format_mm(x: float) -> str:
    """A position in mm with one decimal, as in the rule file: ``2064.0``."""
    return f"{_clean(x, 1):.1f}"


def format_deg(x: float) -> str:
    """An angle in degrees rounded to 0.1: ``180``, ``-47``, ``12.5`` (integers without decimals)."""
    v = _clean(x, 1)
    return str(int(v)) if v == int(v) else f"{v:.1f}"


def format_compact(x: float, digits: int = 3) -> str:
    """A number without trailing zeros: ``1``, ``-10``, ``0.707``."""
    v = _clean(x, digits)
    if v == int(v):
        return str(int(v))
    return f"{v:.{digits}f}".rstrip("0").rstrip(".")


def format_speed(x: float) -> str:
    """A speed with one decimal and at least three integer digits: ``030.0``, ``006.5``."""
    return f"{_clean(x, 1):05.1f}"


# --------------------------------------------------------------------------------------
# Parsing
# --------------------------------------------------------------------------------------


def _lines(text: str) -> list[str]:
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def _header(lines: list[str], ext: str, path) -> str:
    first = lines[0].strip() if lines else ""
    m = re.fullmatch(rf":(\S+)\.{ext}", first)
    if m is None:
        _fail(f"missing header line ':<name>.{ext}', found {first[:40]!r}", path, 1, 1)
    return m.group(1)


def parse_pgm(text: str, path: str | Path | None = None) -> PgmFile:
    """Parse a ``.pgm`` file. Blank lines are skipped; instruction numbers must run 1, 2, 3, ...

    Raises :class:`~olp_core.errors.ProgramFileError` naming ``path``, line and column for a
    missing header, unknown mnemonic, bad operand or number, or a number out of sequence.
    """
    lines = _lines(text)
    name = _header(lines, "pgm", path)
    out: list[Instruction] = []
    for ln, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        toks, cols = _tokens_with_columns(raw)
        if not re.fullmatch(r"\d+", toks[0]):
            _fail(f"expected an instruction number like 001, found {toks[0]!r}", path, ln, cols[0])
        number = int(toks[0])
        if number != len(out) + 1:
            _fail(f"instruction number {toks[0]} out of sequence, expected {len(out) + 1:03d}", path, ln, cols[0])
        if len(toks) < 2:
            _fail("missing mnemonic after the instruction number", path, ln, cols[0] + len(toks[0]) + 1)
        mnemonic = toks[1]
        if mnemonic not in INSTRUCTIONS:
            _fail(f"unknown mnemonic {mnemonic!r} (known: {', '.join(INSTRUCTIONS)})", path, ln, cols[1])
        _operand_values(mnemonic, toks[2:], cols[2:], path, ln)
        out.append(Instruction(number=number, mnemonic=mnemonic, operands=tuple(toks[2:]), line=ln))
    return PgmFile(name=name, instructions=tuple(out))


def _check_number(tok: str, col: int, path, ln, what: str, integer: bool = False) -> None:
    pat = r"[-+]?\d+" if integer else _NUM
    if not re.fullmatch(pat, tok):
        _fail(f"expected {what}, found {tok!r}", path, ln, col)


def _check_name(tok: str, col: int, path, ln, seen: dict[str, int]) -> None:
    if not TEACHING_POINT.match(tok):
        _fail(f"expected a teaching point name T<nn>, found {tok!r}", path, ln, col)
    if tok in seen:
        _fail(f"duplicate teaching point {tok} (first on line {seen[tok]})", path, ln, col)
    seen[tok] = ln


def _entry_rows(lines: list[str], path: str | Path | None):
    """The entries of a ``.rpy``/``.rule`` file after its header: ``(line, tokens, columns)``
    per non-blank line, each teaching-point name checked (and duplicates rejected) as it comes."""
    seen: dict[str, int] = {}
    for ln, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        toks, cols = _tokens_with_columns(raw)
        _check_name(toks[0], cols[0], path, ln, seen)
        yield ln, toks, cols


def parse_rpy(text: str, path: str | Path | None = None) -> RpyFile:
    """Parse a ``.rpy`` file: ``T<nn> = roll pitch yaw flag flag`` (degrees, integers)."""
    lines = _lines(text)
    name = _header(lines, "rpy", path)
    out = []
    for ln, toks, cols in _entry_rows(lines, path):
        if len(toks) < 2 or toks[1] != "=":
            _fail("expected '=' after the teaching point name", path, ln, cols[1] if len(toks) > 1 else None)
        if len(toks) != 7:
            _fail(f"expected roll pitch yaw flag flag (5 values), found {len(toks) - 2}", path, ln,
                  cols[7] if len(toks) > 7 else None)
        for i, what in enumerate(("roll (deg)", "pitch (deg)", "yaw (deg)")):
            _check_number(toks[2 + i], cols[2 + i], path, ln, what)
        for i in (5, 6):
            _check_number(toks[i], cols[i], path, ln, "an integer flag", integer=True)
        out.append(RpyEntry(name=toks[0], tokens=tuple(toks[2:]), line=ln))
    return RpyFile(name=name, entries=tuple(out))


def parse_rule(text: str, path: str | Path | None = None) -> RuleFile:
    """Parse a ``.rule`` file: ``T<nn> <code> numbers...`` with codes from :data:`RULE_CODES`."""
    lines = _lines(text)
    name = _header(lines, "rule", path)
    out = []
    for ln, toks, cols in _entry_rows(lines, path):
        if len(toks) < 2:
            _fail("missing rule code after the teaching point name", path, ln)
        code = toks[1]
        if code not in RULE_CODES:
            _fail(f"unknown rule code {code!r} (known: {', '.join(RULE_CODES)})", path, ln, cols[1])
        n = RULE_CODES[code]
        if len(toks) - 2 != n:
            _fail(f"rule {code} takes {n} numbers, found {len(toks) - 2}", path, ln,
                  cols[2 + n] if len(toks) > 2 + n else None)
        for tok, col in zip(toks[2:], cols[2:]):
            _check_number(tok, col, path, ln, "a number (mm)")
        out.append(RuleEntry(name=toks[0], code=code, tokens=tuple(toks[2:]), line=ln))
    return RuleFile(name=name, entries=tuple(out))


# --------------------------------------------------------------------------------------
# Formatting
# --------------------------------------------------------------------------------------


def format_pgm(pgm: PgmFile) -> str:
    """The ``.pgm`` text: header, one instruction per line, LF, final newline."""
    return "\n".join([f":{pgm.name}.pgm", *(i.text() for i in pgm.instructions)]) + "\n"


def format_rpy(rpy: RpyFile) -> str:
    return "\n".join([f":{rpy.name}.rpy", *(e.text() for e in rpy.entries)]) + "\n"


def format_rule(rule: RuleFile) -> str:
    return "\n".join([f":{rule.name}.rule", *(e.text() for e in rule.entries)]) + "\n"


def _read_text(path: Path) -> str:
    try:
        return path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ProgramFileError("file not found", path=path) from None
    except UnicodeDecodeError as e:
        raise ProgramFileError(f"not UTF-8 text (byte {e.start})", path=path) from None


def read_standard_program(folder: str | Path, name: str) -> StandardProgram:
    """Read ``<folder>/<name>.pgm``, ``.rpy`` and ``.rule``; each header must name ``name``."""
    folder = Path(folder)
    parts = {}
    for ext, parse in (("pgm", parse_pgm), ("rpy", parse_rpy), ("rule", parse_rule)):
        p = folder / f"{name}.{ext}"
        f = parse(_read_text(p), p)
        if f.name != name:
            raise ProgramFileError(f"header names {f.name!r}, expected {name!r}", path=p, line=1, column=2)
        parts[ext] = f
    return StandardProgram(name=name, pgm=parts["pgm"], rpy=parts["rpy"], rule=parts["rule"])


def standard_program_texts(program: StandardProgram) -> dict[str, str]:
    """``{"pgm": text, "rpy": text, "rule": text}``."""
    return {"pgm": format_pgm(program.pgm), "rpy": format_rpy(program.rpy), "rule": format_rule(program.rule)}


def write_standard_program(folder: str | Path, program: StandardProgram) -> list[Path]:
    """Write the three files into ``folder`` (LF line ends, UTF-8); returns their paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for ext, text in standard_program_texts(program).items():
        p = folder / f"{program.name}.{ext}"
        p.write_bytes(text.encode("utf-8"))
        out.append(p)
    return out


# --------------------------------------------------------------------------------------
# Job program
# --------------------------------------------------------------------------------------


class JobCondition(_Model):
    """``COND C01 A=260.0 V=29.5 S=6.0 F=9.5 W=0.0 PASS=1 KEY=H/6/15.5 SRC=database``."""

    number: int
    current_a: float
    voltage_v: float
    speed_mm_s: float
    wire_feed_m_min: float | None = None
    weave_mm: float = 0.0
    passes: int = 1
    key: str = "-"
    source: str = "database"

    def text(self) -> str:
        parts = [f"COND C{self.number:02d}", f"A={self.current_a:.1f}", f"V={self.voltage_v:.1f}",
                 f"S={self.speed_mm_s:.1f}"]
        if self.wire_feed_m_min is not None:
            parts.append(f"F={self.wire_feed_m_min:.1f}")
        parts += [f"W={self.weave_mm:.1f}", f"PASS={self.passes}", f"KEY={self.key}", f"SRC={self.source}"]
        return " ".join(parts)


class JobSeam(_Model):
    """``SEAM W-1 horizontal_line H LEN=525.0 LEG=6.0 T=15.5 C01``."""

    id: str
    geometry: str
    position: str
    length_mm: float
    leg_mm: float | None
    thickness_mm: float
    condition: int

    def text(self) -> str:
        leg = "-" if self.leg_mm is None else f"{self.leg_mm:.1f}"
        return (f"SEAM {self.id} {self.geometry} {self.position} LEN={self.length_mm:.1f} LEG={leg} "
                f"T={self.thickness_mm:.1f} C{self.condition:02d}")


class JobProgram(_Model):
    """A job program: the header and the standard program with ARCON values filled.

    ``extent_mm`` is (xmin, ymin, zmin, xmax, ymax, zmax) of the block's seams in {W};
    ``placement`` is (x_mm, y_mm, z_mm, rz_deg) of the block frame {O} in {W}.
    """

    name: str
    block: str
    robot: str
    program: str
    extent_mm: tuple[float, float, float, float, float, float]
    placement: tuple[float, float, float, float]
    seams: tuple[JobSeam, ...]
    conditions: tuple[JobCondition, ...]
    standard: StandardProgram

    def condition(self, number: int) -> JobCondition:
        for c in self.conditions:
            if c.number == number:
                return c
        raise KeyError(number)


def format_job(job: JobProgram) -> str:
    """The ``.job`` text: header lines, ``END``, then the pgm, rpy and rule sections."""
    head = [f":{job.name}.job", f"BLOCK {job.block}", f"ROBOT {job.robot}", f"PROGRAM {job.program}",
            "EXTENT " + " ".join(format_mm(v) for v in job.extent_mm),
            "PLACEMENT " + " ".join(format_mm(v) for v in job.placement),
            *(c.text() for c in job.conditions), *(s.text() for s in job.seams), "END"]
    texts = standard_program_texts(job.standard)
    return "\n".join(head) + "\n" + texts["pgm"] + texts["rpy"] + texts["rule"]


def _kv(tok: str, key: str, col: int, path, ln) -> str:
    if not tok.startswith(key + "="):
        _fail(f"expected {key}=<value>, found {tok!r}", path, ln, col)
    return tok[len(key) + 1:]


def _float(tok: str, col: int, path, ln, what: str) -> float:
    _check_number(tok, col, path, ln, what)
    return float(tok)


def parse_job(text: str, path: str | Path | None = None) -> JobProgram:
    """Parse a ``.job`` file written by :func:`format_job` (errors name path, line, column)."""
    lines = _lines(text)
    name = _header(lines, "job", path)
    fields: dict[str, Any] = {"seams": [], "conditions": []}
    ln = 1
    end = None
    for ln, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        toks, cols = _tokens_with_columns(raw)
        key = toks[0]
        if key == "END":
            end = ln
            break
        rest = raw[cols[1] - 1:].rstrip() if len(toks) > 1 else ""
        if key in ("BLOCK", "ROBOT", "PROGRAM"):
            if not rest:
                _fail(f"{key} needs a value", path, ln)
            fields[key.lower()] = rest
        elif key in ("EXTENT", "PLACEMENT"):
            n = 6 if key == "EXTENT" else 4
            if len(toks) != n + 1:
                _fail(f"{key} takes {n} numbers, found {len(toks) - 1}", path, ln)
            vals = tuple(_float(t, c, path, ln, "a number") for t, c in zip(toks[1:], cols[1:]))
            fields["extent_mm" if key == "EXTENT" else "placement"] = vals
        elif key == "COND":
            if len(toks) < 2 or not re.fullmatch(r"C\d{2,}", toks[1]):
                _fail("expected COND C<nn> ...", path, ln, cols[1] if len(toks) > 1 else None)
            kv: dict[str, Any] = {"number": int(toks[1][1:])}
            names = {"A": "current_a", "V": "voltage_v", "S": "speed_mm_s", "F": "wire_feed_m_min",
                     "W": "weave_mm", "PASS": "passes", "KEY": "key", "SRC": "source"}
            for t, c in zip(toks[2:], cols[2:]):
                k, _, v = t.partition("=")
                if k not in names or not v:
                    _fail(f"unexpected {t!r} in COND", path, ln, c)
                if k in ("KEY", "SRC"):
                    kv[names[k]] = v
                elif k == "PASS":
                    _check_number(v, c, path, ln, "an integer pass count", integer=True)
                    kv[names[k]] = int(v)
                else:
                    kv[names[k]] = _float(v, c + len(k) + 1, path, ln, f"a number after {k}=")
            for k in ("current_a", "voltage_v", "speed_mm_s"):
                if k not in kv:
                    _fail(f"COND lacks {[a for a, b in names.items() if b == k][0]}=", path, ln)
            fields["conditions"].append(JobCondition(**kv))
        elif key == "SEAM":
            if len(toks) != 8:
                _fail(f"SEAM takes 7 fields (id class position LEN= LEG= T= C<nn>), found {len(toks) - 1}", path, ln)
            leg = _kv(toks[5], "LEG", cols[5], path, ln)
            cond = toks[7]
            if not re.fullmatch(r"C\d{2,}", cond):
                _fail(f"expected a condition number C<nn>, found {cond!r}", path, ln, cols[7])
            fields["seams"].append(JobSeam(
                id=toks[1], geometry=toks[2], position=toks[3],
                length_mm=_float(_kv(toks[4], "LEN", cols[4], path, ln), cols[4] + 4, path, ln, "a length (mm)"),
                leg_mm=None if leg == "-" else _float(leg, cols[5] + 4, path, ln, "a leg length (mm)"),
                thickness_mm=_float(_kv(toks[6], "T", cols[6], path, ln), cols[6] + 2, path, ln, "a thickness (mm)"),
                condition=int(cond[1:])))
        else:
            _fail(f"unknown job header keyword {key!r}", path, ln, cols[0])
    if end is None:
        _fail("job header has no END line", path, ln)
    for k in ("block", "robot", "program", "extent_mm", "placement"):
        if k not in fields:
            _fail(f"job header lacks {k.split('_')[0].upper()}", path, end)
    rest = lines[end:]
    sections: dict[str, tuple[int, list[str]]] = {}
    current = None
    for i, raw in enumerate(rest, start=end + 1):
        m = re.fullmatch(r":(\S+)\.(pgm|rpy|rule)", raw.strip())
        if m:
            current = m.group(2)
            if current in sections:
                _fail(f"second .{current} section", path, i)
            sections[current] = (i, [raw])
        elif current is None:
            if raw.strip():
                _fail("expected a ':<name>.pgm' section after END", path, i)
        else:
            sections[current][1].append(raw)
    parsed = {}
    for ext, parse in (("pgm", parse_pgm), ("rpy", parse_rpy), ("rule", parse_rule)):
        if ext not in sections:
            _fail(f"job has no .{ext} section", path, len(lines))
        start, body = sections[ext]
        try:
            parsed[ext] = parse("\n".join(body), path)
        except ProgramFileError as e:  # re-anchor the line number to the job file
            raise ProgramFileError(e.message, path=path, line=(e.line or 1) + start - 1, column=e.column) from None
    std = StandardProgram(name=parsed["pgm"].name, pgm=parsed["pgm"], rpy=parsed["rpy"], rule=parsed["rule"])
    return JobProgram(name=name, standard=std, **fields)


def read_job_program(path: str | Path) -> JobProgram:
    path = Path(path)
    return parse_job(_read_text(path), path)
