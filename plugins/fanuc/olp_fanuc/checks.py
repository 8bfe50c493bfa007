"""The checks a FANUC controller makes when it loads or runs an .LS program.

- **program name**: letters, digits and ``_``, starting with a letter, at most
  ``max_name_length`` characters (36 by default: R-30iA/B controllers take long names, a
  20-character program is in the digest's real export; set 8 for old R-J controllers —
  the exact limit is not published, digest §1.1);
- **positions used but not defined** in /POS (the pendant cannot run to them), positions
  defined twice (caught by the parser), positions defined but never used (a warning);
- **motion groups**: each position's groups must be active in ``DEFAULT_GROUP``;
- **frames**: ``UFRAME_NUM`` 0..9 and ``UTOOL_NUM`` 1..10 (``UTOOL_NUM=11`` is refused
  with ASBN-092, digest §1.6);
- **joint values** of joint-form positions of group 1 inside the robot model's limits
  (degrees, FANUC convention: J3 against the horizontal);
- **welding**: every ``Arc Start`` closed by an ``Arc End`` (a warning otherwise).

Each problem is a :class:`LsProblem` with the file line (and column) it concerns.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

from olp_core.errors import ProgramFileError
from olp_fanuc.ls_format import POSITION_REF

if TYPE_CHECKING:
    from olp_core.robots import RobotModel
    from olp_fanuc.ls_parser import ParsedLs

NAME_RULE = re.compile(r"^[A-Z][A-Z0-9_]*$")
DEFAULT_MAX_NAME_LENGTH = 36


@dataclass(frozen=True)
class LsProblem:
    """One finding: ``severity`` error or warning, a short ``code``, the message, where."""

    severity: str
    code: str
    message: str
    line: int | None = None
    column: int | None = None

    def format(self, path: str) -> str:
        where = path + (f":{self.line}" if self.line else "") + (f":{self.column}" if self.line and self.column else "")
        return f"{where}: {self.severity}: {self.message} [{self.code}]"


def program_name_problems(name: str, max_name_length: int = DEFAULT_MAX_NAME_LENGTH) -> list[str]:
    """Why ``name`` is not a valid program name (empty list when it is)."""
    out = []
    if not NAME_RULE.match(name):
        out.append(f"program name {name!r} must be upper-case letters, digits and '_', starting with a letter")
    if len(name) > max_name_length:
        out.append(f"program name {name!r} has {len(name)} characters, at most {max_name_length} are allowed")
    return out


def check_program(parsed: "ParsedLs", robot: "RobotModel | None" = None, *,
                  max_name_length: int = DEFAULT_MAX_NAME_LENGTH) -> list[LsProblem]:
    """Every problem of a parsed program, in file order.

    Parameters
    ----------
    parsed : the result of :func:`olp_fanuc.ls_parser.parse_ls`.
    robot : the robot model whose joint limits (deg, controller convention) apply to group 1;
        ``None`` skips the limit check.
    max_name_length : longest allowed program name.
    """
    prog = parsed.program
    out: list[LsProblem] = []
    for msg in program_name_problems(prog.name, max_name_length):
        out.append(LsProblem("error", "name", msg, 1, 8))
    defined = {p.number for p in prog.positions}
    used: set[int] = set()
    arc_open: int | None = None
    for idx, line in enumerate(prog.lines):
        n = parsed.mn_line[idx]
        pieces = [line.text, *line.continuations]
        for k, piece in enumerate(pieces):
            for m in POSITION_REF.finditer(piece):
                num = int(m.group(1))
                used.add(num)
                if num not in defined:
                    out.append(LsProblem("error", "undefined-position",
                                         f"line {idx + 1} uses P[{num}], which /POS does not define", n + k,
                                         parsed.column_of(n + k, m.group(0))))
            for m in re.finditer(r"\b(UFRAME_NUM|UTOOL_NUM)\s*=\s*(\d+)", piece):
                v = int(m.group(2))
                lo, hi = (0, 9) if m.group(1) == "UFRAME_NUM" else (1, 10)
                if not lo <= v <= hi:
                    out.append(LsProblem("error", "frame", f"{m.group(1)}={v} is out of range {lo}..{hi}", n + k))
            if re.search(r"\bArc Start\b", piece):
                arc_open = idx + 1
            if re.search(r"\bArc End\b", piece):
                arc_open = None
    if arc_open is not None:
        out.append(LsProblem("warning", "arc", f"Arc Start on line {arc_open} is never followed by Arc End",
                             parsed.mn_line[arc_open - 1]))
    active = set(prog.attr.active_groups())
    for p in prog.positions:
        line = parsed.pos_line.get(p.number)
        if p.number not in used:
            out.append(LsProblem("warning", "unused-position", f"P[{p.number}] is defined but never used", line))
        for g in p.groups:
            if g.group not in active:
                out.append(LsProblem("error", "group", f"P[{p.number}] has data for GP{g.group}, which "
                                     f"DEFAULT_GROUP = {prog.attr.default_group} does not activate", line))
            if robot is not None and g.group == 1 and g.joints is not None:
                if len(g.joints) != robot.dof:
                    out.append(LsProblem("error", "joint-count", f"P[{p.number}] has {len(g.joints)} joint values, "
                                         f"robot model {robot.name!r} has {robot.dof} joints", line))
                    continue
                for j, v in enumerate(g.joints):
                    lo, hi = robot.lower_deg[j], robot.upper_deg[j]
                    if not lo - 1e-9 <= v <= hi + 1e-9:
                        ln, col = parsed.joint_where.get((p.number, 1, j), (line, None))
                        out.append(LsProblem("error", "joint-limit",
                                             f"P[{p.number}] J{j + 1} = {v:.3f} deg is outside the limits "
                                             f"[{lo:g}, {hi:g}] of {robot.name}", ln, col))
    out.sort(key=lambda q: (q.line or 0, q.column or 0))
    return out


def raise_on_errors(parsed: "ParsedLs", problems: list[LsProblem]) -> None:
    """Raise a :class:`ProgramFileError` for the first error among ``problems``."""
    for q in problems:
        if q.severity == "error":
            raise ProgramFileError(q.message, path=parsed.path, line=q.line, column=q.column)
