"""The DSME standard program (seed 1 §2, Fig. 3): its three files as models, parsed and formatted.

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
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

from olp_core.errors import ProgramFileError
from olp_dsme_controller.grammar import (
    INSTRUCTIONS,
    TEACHING_POINT,
    check_number,
    check_point_name,
    fail,
    header_name,
    operand_values,
    split_lines,
    tokens_with_columns,
)
from olp_dsme_controller.number_format import format_deg, format_mm


class FrozenModel(BaseModel):
    """Base of the program models: unknown fields refused, instances immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class Instruction(FrozenModel):
    """One numbered line of a ``.pgm`` file. ``operands`` are the tokens as written."""

    number: int = Field(ge=1)
    mnemonic: str
    operands: tuple[str, ...] = ()
    line: int | None = Field(default=None, exclude=True, repr=False)

    @model_validator(mode="after")
    def _valid(self) -> "Instruction":
        if self.mnemonic not in INSTRUCTIONS:
            raise ProgramFileError(f"unknown mnemonic {self.mnemonic!r}")
        operand_values(self.mnemonic, list(self.operands), [None] * len(self.operands), None, self.line)
        return self

    def args(self) -> dict[str, Any]:
        """The operands as values keyed by name (mm, mm/s, %, s, A, V, m/min).

        Keys per mnemonic: see :data:`INSTRUCTIONS` (``speed_pct``, ``speed_mm_s``,
        ``point``, ``via``, ``pl``, ``register``, ``frame``, ``dir_x`` ...); ``ARCON`` gives
        ``condition`` and, in a job program, ``current_a``, ``voltage_v``, ``speed_mm_s``,
        ``wire_feed_m_min``, ``weave_mm``.
        """
        return operand_values(self.mnemonic, list(self.operands), [None] * len(self.operands), None, None)

    def text(self) -> str:
        return " ".join((f"{self.number:03d}", self.mnemonic, *self.operands))


class PgmFile(FrozenModel):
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


class RpyEntry(FrozenModel):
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


class RuleEntry(FrozenModel):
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


class RpyFile(FrozenModel):
    name: str
    entries: tuple[RpyEntry, ...]


class RuleFile(FrozenModel):
    name: str
    entries: tuple[RuleEntry, ...]


class StandardProgram(FrozenModel):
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


def parse_pgm(text: str, path: str | Path | None = None) -> PgmFile:
    """Parse a ``.pgm`` file. Blank lines are skipped; instruction numbers must run 1, 2, 3, ...

    Raises :class:`~olp_core.errors.ProgramFileError` naming ``path``, line and column for a
    missing header, unknown mnemonic, bad operand or number, or a number out of sequence.
    """
    lines = split_lines(text)
    name = header_name(lines, "pgm", path)
    out: list[Instruction] = []
    for ln, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        toks, cols = tokens_with_columns(raw)
        if not re.fullmatch(r"\d+", toks[0]):
            fail(f"expected an instruction number like 001, found {toks[0]!r}", path, ln, cols[0])
        number = int(toks[0])
        if number != len(out) + 1:
            fail(f"instruction number {toks[0]} out of sequence, expected {len(out) + 1:03d}", path, ln, cols[0])
        if len(toks) < 2:
            fail("missing mnemonic after the instruction number", path, ln, cols[0] + len(toks[0]) + 1)
        mnemonic = toks[1]
        if mnemonic not in INSTRUCTIONS:
            fail(f"unknown mnemonic {mnemonic!r} (known: {', '.join(INSTRUCTIONS)})", path, ln, cols[1])
        operand_values(mnemonic, toks[2:], cols[2:], path, ln)
        out.append(Instruction(number=number, mnemonic=mnemonic, operands=tuple(toks[2:]), line=ln))
    return PgmFile(name=name, instructions=tuple(out))


def _entry_rows(lines: list[str], path: str | Path | None):
    """The entries of a ``.rpy``/``.rule`` file after its header: ``(line, tokens, columns)``
    per non-blank line, each teaching-point name checked (and duplicates rejected) as it comes."""
    seen: dict[str, int] = {}
    for ln, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        toks, cols = tokens_with_columns(raw)
        check_point_name(toks[0], cols[0], path, ln, seen)
        yield ln, toks, cols


def parse_rpy(text: str, path: str | Path | None = None) -> RpyFile:
    """Parse a ``.rpy`` file: ``T<nn> = roll pitch yaw flag flag`` (degrees, integers)."""
    lines = split_lines(text)
    name = header_name(lines, "rpy", path)
    out = []
    for ln, toks, cols in _entry_rows(lines, path):
        if len(toks) < 2 or toks[1] != "=":
            fail("expected '=' after the teaching point name", path, ln, cols[1] if len(toks) > 1 else None)
        if len(toks) != 7:
            fail(f"expected roll pitch yaw flag flag (5 values), found {len(toks) - 2}", path, ln,
                  cols[7] if len(toks) > 7 else None)
        for i, what in enumerate(("roll (deg)", "pitch (deg)", "yaw (deg)")):
            check_number(toks[2 + i], cols[2 + i], path, ln, what)
        for i in (5, 6):
            check_number(toks[i], cols[i], path, ln, "an integer flag", integer=True)
        out.append(RpyEntry(name=toks[0], tokens=tuple(toks[2:]), line=ln))
    return RpyFile(name=name, entries=tuple(out))


def parse_rule(text: str, path: str | Path | None = None) -> RuleFile:
    """Parse a ``.rule`` file: ``T<nn> <code> numbers...`` with codes from :data:`RULE_CODES`."""
    lines = split_lines(text)
    name = header_name(lines, "rule", path)
    out = []
    for ln, toks, cols in _entry_rows(lines, path):
        if len(toks) < 2:
            fail("missing rule code after the teaching point name", path, ln)
        code = toks[1]
        if code not in RULE_CODES:
            fail(f"unknown rule code {code!r} (known: {', '.join(RULE_CODES)})", path, ln, cols[1])
        n = RULE_CODES[code]
        if len(toks) - 2 != n:
            fail(f"rule {code} takes {n} numbers, found {len(toks) - 2}", path, ln,
                  cols[2 + n] if len(toks) > 2 + n else None)
        for tok, col in zip(toks[2:], cols[2:]):
            check_number(tok, col, path, ln, "a number (mm)")
        out.append(RuleEntry(name=toks[0], code=code, tokens=tuple(toks[2:]), line=ln))
    return RuleFile(name=name, entries=tuple(out))


def format_pgm(pgm: PgmFile) -> str:
    """The ``.pgm`` text: header, one instruction per line, LF, final newline."""
    return "\n".join([f":{pgm.name}.pgm", *(i.text() for i in pgm.instructions)]) + "\n"


def format_rpy(rpy: RpyFile) -> str:
    return "\n".join([f":{rpy.name}.rpy", *(e.text() for e in rpy.entries)]) + "\n"


def format_rule(rule: RuleFile) -> str:
    return "\n".join([f":{rule.name}.rule", *(e.text() for e in rule.entries)]) + "\n"


def standard_program_texts(program: StandardProgram) -> dict[str, str]:
    """``{"pgm": text, "rpy": text, "rule": text}``."""
    return {"pgm": format_pgm(program.pgm), "rpy": format_rpy(program.rpy), "rule": format_rule(program.rule)}

