"""The FANUC ASCII program (.LS) as a model, and the controller's number formats.

An .LS file has the sections ``/PROG``, ``/ATTR``, an optional ``/APPL``, ``/MN`` (the
numbered program lines), ``/POS`` (the positions ``P[n]``) and ``/END`` (FANUC digest §1).
:class:`LsProgram` holds one program; :mod:`olp_fanuc.ls_writer` turns it into text,
:mod:`olp_fanuc.ls_parser` reads text back into it.

Units: X, Y, Z in mm; W, P, R in degrees (fixed-axis X-Y-Z, ``R = Rz(R) Ry(P) Rx(W)``);
joint values in degrees (``mm`` for a linear axis) in FANUC's own convention (J3 against
the horizontal).

Pure Python (no numpy): imported when the writer's module loads.
"""

from __future__ import annotations

import math
import re
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

Xyzwpr = tuple[float, float, float, float, float, float]

MOTION_TYPES = ("J", "L", "C", "A", "S")
"""Motion letters that start a motion line directly after ``n:`` (digest §1.4–1.5)."""

_MOTION = re.compile(r"^(J|L|C|A|S) ")

DATE_PATTERN = r"^\d\d-\d\d-\d\d \d\d:\d\d:\d\d$"
"""``yy-mm-dd hh:mm:ss``, written as ``DATE yy-mm-dd  TIME hh:mm:ss`` in /ATTR."""


def fanuc_number(value: float, width: int) -> str:
    """A number as the controller writes it in /POS: 3 decimals, no leading zero for
    |v| < 1 (``-.758``, ``.369``), ``0.000`` for an exact zero, ``-.000`` / ``.000`` for a
    tiny non-zero value (and ``-.000`` for ``-0.0``); right-aligned in ``width`` characters.

    >>> fanuc_number(-0.758, 9), fanuc_number(0.0, 9), fanuc_number(2901.607, 9)
    ('    -.758', '    0.000', ' 2901.607')
    """
    if value == 0:
        # +0.0 is an exact zero; -0.0 stands for a tiny negative value (as parsed from
        # "-.000"): writers normalise computed values with ``round(v, 3) + 0.0``
        s = "-.000" if math.copysign(1.0, value) < 0 else "0.000"
    else:
        s = f"{value:.3f}"
        if s.startswith("0."):
            s = s[1:]
        elif s.startswith("-0."):
            s = "-" + s[2:]
    return s.rjust(width)


class FanucConfig(BaseModel):
    """A CONFIG string ``'<F|N> <U|D> <T|B>, t1, t4, t6'`` (digest §2.2).

    ``flip``: wrist flipped (F, J5 > 0) or not (N); ``up``: elbow up (U) or down (D);
    ``top``: wrist centre in front of the J1 axis (T) or behind it (B); ``turns``: the
    turn numbers of J1, J4 and J6.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    flip: bool = False
    up: bool = True
    top: bool = True
    turns: tuple[int, int, int] = (0, 0, 0)

    def text(self) -> str:
        """``'N U T, 0, 0, 0'`` without the quotes."""
        t1, t4, t6 = self.turns
        return f"{'F' if self.flip else 'N'} {'U' if self.up else 'D'} {'T' if self.top else 'B'}, {t1}, {t4}, {t6}"

    @classmethod
    def from_text(cls, text: str) -> "FanucConfig":
        """Parse ``N U T, 0, 0, 0`` (also the compact ``N U T,0,0,-1``); ValueError if malformed."""
        m = re.fullmatch(r"\s*([FN])\s+([UD])\s+([TB])\s*,\s*(-?[0-9]+)\s*,\s*(-?[0-9]+)\s*,\s*(-?[0-9]+)\s*", text)
        if not m:
            raise ValueError(f"CONFIG {text!r} is not of the form 'N U T, 0, 0, 0'")
        return cls(flip=m.group(1) == "F", up=m.group(2) == "U", top=m.group(3) == "T",
                   turns=(int(m.group(4)), int(m.group(5)), int(m.group(6))))


class GroupPosition(BaseModel):
    """The data of one motion group of a position: Cartesian (``xyzwpr`` + ``config``)
    or joint form (``joints`` with ``joint_units``)."""

    model_config = ConfigDict(extra="forbid")

    group: int = Field(1, ge=1, le=8)
    uf: int = Field(0, ge=0, le=9, description="user frame number (0 = world)")
    ut: int = Field(1, ge=0, le=10, description="tool frame number")
    config: FanucConfig | None = None
    xyzwpr: Xyzwpr | None = None
    joints: list[float] | None = None
    joint_units: list[Literal["deg", "mm"]] | None = None

    @model_validator(mode="after")
    def _one_form(self) -> "GroupPosition":
        if (self.xyzwpr is None) == (self.joints is None):
            raise ValueError("a group position is either Cartesian (xyzwpr) or joint form (joints)")
        if self.xyzwpr is not None and self.config is None:
            raise ValueError("a Cartesian position needs a CONFIG")
        if self.joints is not None:
            if not self.joints:
                raise ValueError("a joint-form position needs at least one joint value")
            if self.joint_units is None:
                self.joint_units = ["deg"] * len(self.joints)
            elif len(self.joint_units) != len(self.joints):
                raise ValueError(f"{len(self.joints)} joint values but {len(self.joint_units)} units")
        return self

    @property
    def is_joint(self) -> bool:
        return self.joints is not None


class LsPosition(BaseModel):
    """``P[number(:comment)]`` with one :class:`GroupPosition` per active motion group."""

    model_config = ConfigDict(extra="forbid")

    number: int = Field(ge=1)
    comment: str | None = None
    groups: list[GroupPosition] = Field(min_length=1)


class LsLine(BaseModel):
    """One instruction of /MN: its text after ``n:`` (motion lines start with the motion
    letter, other instructions without the two-space indent) and its continuation lines
    (motion options such as ``Arc Start[1]``, or the end point of a ``C`` move), without
    the final `` ;``. An empty text is an empty line."""

    model_config = ConfigDict(extra="forbid")

    text: str
    continuations: list[str] = Field(default_factory=list)

    @property
    def is_motion(self) -> bool:
        return bool(_MOTION.match(self.text))


class LsAttributes(BaseModel):
    """The /ATTR block, as a controller exports it (digest §1.2)."""

    model_config = ConfigDict(extra="forbid")

    owner: str = "MNEDITOR"
    comment: str = ""
    prog_size: int = 0
    create: str = Field("00-01-01 00:00:00", pattern=DATE_PATTERN)
    modified: str = Field("00-01-01 00:00:00", pattern=DATE_PATTERN)
    file_name: str = ""
    version: int = 0
    line_count: int = 0
    memory_size: int = 0
    protect: Literal["READ_WRITE", "READ"] = "READ_WRITE"
    tcd: list[tuple[str, int]] = Field(default_factory=lambda: [
        ("STACK_SIZE", 0), ("TASK_PRIORITY", 50), ("TIME_SLICE", 0), ("BUSY_LAMP_OFF", 0),
        ("ABORT_REQUEST", 0), ("PAUSE_REQUEST", 0)])
    default_group: str = Field("1,*,*,*,*", pattern=r"^[1*](,[1*]){0,7}$")
    control_code: str = "00000000 00000000"
    extra: list[tuple[str, str]] = Field(default_factory=list)
    """Further ``KEY = value;`` fields (e.g. ``LOCAL_REGISTERS``), written after CONTROL_CODE."""

    def active_groups(self) -> list[int]:
        """Motion groups marked ``1`` in DEFAULT_GROUP (1-based)."""
        return [i + 1 for i, c in enumerate(self.default_group.split(",")) if c == "1"]


class LsProgram(BaseModel):
    """One FANUC TP program in ASCII form."""

    model_config = ConfigDict(extra="forbid")

    name: str
    kind: str | None = Field(None, description="text after the name on the /PROG line, e.g. 'Macro'")
    attr: LsAttributes = Field(default_factory=LsAttributes)
    appl: list[str] | None = None
    """The /APPL lines verbatim (``None``: no /APPL section)."""
    lines: list[LsLine] = Field(default_factory=list)
    positions: list[LsPosition] = Field(default_factory=list)

    def position(self, number: int) -> LsPosition:
        for p in self.positions:
            if p.number == number:
                return p
        raise KeyError(number)


POSITION_REF = re.compile(r"(?<![A-Z_])P\[(\d+)(?::[^\]]*)?\]")
"""``P[n]`` or ``P[n:comment]`` in an instruction (not ``PR[n]``)."""
