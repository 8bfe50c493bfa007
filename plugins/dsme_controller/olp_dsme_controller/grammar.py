"""The lexical rules and the operand grammar of the DSME robot language (seed 1 §2, Fig. 3).

:data:`INSTRUCTIONS` gives the operand slots of every mnemonic; :func:`operand_values`
checks the operand tokens of one instruction and returns their values (mm, mm/s, % of the
maximum joint speed, s, A, V, m/min). The helpers below split a file into lines, read its
``:<name>.<ext>`` header and tokens with their columns, and raise
:class:`~olp_core.errors.ProgramFileError` naming the file, line and column
(:func:`fail`). Numbers are decimal without exponent (``-12.5``); a value that is not a
finite number, a speed that is not positive or a dwell that is negative is refused here,
so the interpreter never receives one.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, NoReturn

from olp_core.errors import ProgramFileError

NUMBER = r"[-+]?\d+(?:\.\d+)?"
"""A number as the language writes it: optional sign, digits, optional decimals."""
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


_PCT = Operand("speed_pct", rf"V=({NUMBER})\(%\)", float, "V=<speed, % of maximum>(%) e.g. V=030.0(%)")
_MMS = Operand("speed_mm_s", rf"V=?({NUMBER})", float, "V=<speed mm/s> e.g. V=080.0")
_MMS_EQ = Operand("speed_mm_s", rf"V=({NUMBER})", float, "V=<speed mm/s> e.g. V=035.0")
# ``PLO`` (letter O) occurs in the real data of Fig. 3 and means positioning level 0.
_PL = Operand("pl", r"PL=?(\d+|O)", lambda s: 0 if s == "O" else int(s), "PL=<positioning level 0-9>")
_DWELL = Operand("dwell_s", rf"D({NUMBER})", float, "D<dwell s>", optional=True)
_TP = Operand("point", r"(T\d{2,})", str, "a teaching point T<nn>")
_TP_MID = Operand("via", r"(T\d{2,})", str, "a mid teaching point T<nn>")
_REG = Operand("register", r"(P\d{2})", _reg, "a register P<nn>")
_CRD = Operand("frame", r"CRD=(BASE|WORLD|TOOL)", _frame, "CRD=BASE, CRD=WORLD or CRD=TOOL")


def _num(key: str, prefix: str, expected: str, optional: bool = False) -> Operand:
    return Operand(key, rf"{re.escape(prefix)}({NUMBER})", float, expected, optional)


def _inc(axis: str) -> Operand:
    # the real data writes x= y= z= in lower case; upper case is accepted as well
    return Operand(f"d{axis}_mm", rf"[{axis}{axis.upper()}]=({NUMBER})", float, f"{axis}=<offset mm>")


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
    "ARCON": (),  # special: C<nn> [A= V= S= F= W=], see :func:`operand_values`
    "ARCOF": (),
    "END": (),
}
"""Operand grammar of every mnemonic (``ARCON`` is parsed by its own rule)."""

_ARCON_KEYS = {"A": "current_a", "V": "voltage_v", "S": "speed_mm_s", "F": "wire_feed_m_min", "W": "weave_mm"}


def fail(msg: str, path: str | Path | None, line: int | None, column: int | None = None) -> NoReturn:
    """Raise :class:`ProgramFileError` ``msg`` at ``path``:``line``:``column``."""
    raise ProgramFileError(msg, path=path, line=line, column=column)


def _parse_arcon(tokens, cols, path, line) -> dict[str, Any]:
    if not tokens:
        fail("ARCON needs a condition number C<nn>", path, line)
    m = re.fullmatch(r"C(\d{2,})", tokens[0])
    if m is None:
        fail(f"expected a condition number C<nn>, found {tokens[0]!r}", path, line, cols[0])
    out: dict[str, Any] = {"condition": int(m.group(1))}
    for tok, col in zip(tokens[1:], cols[1:]):
        m = re.fullmatch(rf"([AVSFW])=({NUMBER})", tok)
        if m is None:
            fail(f"expected A=, V=, S=, F= or W=<number>, found {tok!r}", path, line, col)
        key = _ARCON_KEYS[m.group(1)]
        if key in out:
            fail(f"{m.group(1)}= given twice", path, line, col)
        value = float(m.group(2))
        if not math.isfinite(value):
            fail(f"ARCON: {m.group(1)}= is not a finite number", path, line, col)
        if value < 0 or (value == 0 and key != "weave_mm"):
            fail(f"ARCON: {m.group(1)}= must be {'at least 0' if key == 'weave_mm' else 'positive'}, found {tok!r}",
                 path, line, col)
        out[key] = value
    given = [k for k in ("current_a", "voltage_v", "speed_mm_s") if k in out]
    if len(tokens) > 1 and len(given) != 3:
        missing = [k for k, v in _ARCON_KEYS.items() if v in ("current_a", "voltage_v", "speed_mm_s") and v not in out]
        fail(f"ARCON with values needs A=, V= and S=; missing {', '.join(m_ + '=' for m_ in missing)}", path, line)
    return out


def operand_values(mnemonic: str, tokens: list[str], cols: list, path, line) -> dict[str, Any]:
    """The values of one instruction's operand ``tokens`` keyed by name (see
    :data:`INSTRUCTIONS`); ``cols`` are the tokens' columns for errors (None when unknown).

    Raises :class:`ProgramFileError` at ``path``:``line`` for a missing, unexpected or
    malformed operand, a joint speed outside 0 < V <= 100 %, a Cartesian speed that is not
    positive, a negative dwell, a search length that is not positive, a zero search
    direction, a positioning level above 9 or a number too large to be finite.
    """
    if mnemonic == "ARCON":
        return _parse_arcon(tokens, cols, path, line)
    specs = INSTRUCTIONS[mnemonic]
    out: dict[str, Any] = {}
    i = 0
    for spec in specs:
        if i >= len(tokens):
            if spec.optional:
                continue
            fail(f"{mnemonic}: missing operand, expected {spec.expected}", path, line,
                 (cols[-1] + len(tokens[-1]) + 1) if tokens and cols[-1] else None)
        value = spec.match(tokens[i])
        if value is None:
            if spec.optional:
                continue
            fail(f"{mnemonic}: expected {spec.expected}, found {tokens[i]!r}", path, line, cols[i])
        out[spec.key] = value
        i += 1
    if i < len(tokens):
        fail(f"{mnemonic}: unexpected operand {tokens[i]!r}", path, line, cols[i])
    for key, value in out.items():
        if isinstance(value, float) and not math.isfinite(value):
            fail(f"{mnemonic}: {key} is not a finite number", path, line)
    if "speed_mm_s" in out and not out["speed_mm_s"] > 0:
        fail(f"{mnemonic}: speed must be positive, found V={out['speed_mm_s']:g} mm/s", path, line)
    if "dwell_s" in out and out["dwell_s"] < 0:
        fail(f"{mnemonic}: dwell must be at least 0 s, found D{out['dwell_s']:g}", path, line)
    if "pl" in out and out["pl"] > 9:
        fail(f"{mnemonic}: positioning level must be 0-9, found PL={out['pl']}", path, line)
    if "speed_pct" in out and not 0 < out["speed_pct"] <= 100:
        fail(f"{mnemonic}: speed {out['speed_pct']} % is outside 0 < V <= 100", path, line)
    if "distance_mm" in out and out["distance_mm"] <= 0:
        fail(f"{mnemonic}: search length must be positive, found {out['distance_mm']}", path, line)
    if mnemonic == "RTOUCH" and out["dir_x"] == out["dir_y"] == out["dir_z"] == 0:
        fail("RTOUCH: search direction X0 Y0 Z0 is zero", path, line)
    return out


def tokens_with_columns(text: str) -> tuple[list[str], list[int]]:
    """The whitespace-separated tokens of a line and their 1-based columns."""
    toks, cols = [], []
    for m in re.finditer(r"\S+", text):
        toks.append(m.group(0))
        cols.append(m.start() + 1)
    return toks, cols


def split_lines(text: str) -> list[str]:
    """The lines of ``text`` (LF, CRLF or CR line ends)."""
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def header_name(lines: list[str], ext: str, path) -> str:
    """The program name of the header line ``:<name>.<ext>`` (the first of ``lines``)."""
    first = lines[0].strip() if lines else ""
    m = re.fullmatch(rf":(\S+)\.{ext}", first)
    if m is None:
        fail(f"missing header line ':<name>.{ext}', found {first[:40]!r}", path, 1, 1)
    return m.group(1)


def check_number(tok: str, col: int, path, ln, what: str, integer: bool = False) -> None:
    """Refuse ``tok`` unless it is a (finite) number, or an integer with ``integer``."""
    pat = r"[-+]?\d+" if integer else NUMBER
    if not re.fullmatch(pat, tok):
        fail(f"expected {what}, found {tok!r}", path, ln, col)
    if not integer and not math.isfinite(float(tok)):
        fail(f"expected {what}, found {tok[:20]!r}... (not a finite number)", path, ln, col)


def check_point_name(tok: str, col: int, path, ln, seen: dict[str, int]) -> None:
    """Refuse ``tok`` unless it is a teaching point name not in ``seen`` (name → line); record it."""
    if not TEACHING_POINT.match(tok):
        fail(f"expected a teaching point name T<nn>, found {tok!r}", path, ln, col)
    if tok in seen:
        fail(f"duplicate teaching point {tok} (first on line {seen[tok]})", path, ln, col)
    seen[tok] = ln

