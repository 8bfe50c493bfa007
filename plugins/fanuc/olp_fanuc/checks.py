"""The checks a FANUC controller makes when it loads or runs an .LS program.

- **program name**: letters, digits and ``_``, starting with a letter, at most
  ``max_name_length`` characters (36 by default: R-30iA/B controllers take long names, a
  20-character program is in the digest's real export; set 8 for old R-J controllers —
  the exact limit is not published, digest §1.1);
- **positions used but not defined** in /POS (the pendant cannot run to them), positions
  defined twice (caught by the parser), positions defined but never used (a warning);
- **motion groups**: each position's groups must be active in ``DEFAULT_GROUP``, and
  each position carries data for every active group (digest §1.7); with a robot model,
  group 1 is the arm (its last six joints) and group 2 its gantry axes (the joints before
  them), which must be active and written in joint form;
- **frames**: ``UFRAME_NUM`` 0..9 and ``UTOOL_NUM`` 1..10 (``UTOOL_NUM=11`` is refused
  with ASBN-092, digest §1.6);
- **joint values** of joint-form positions inside the robot model's limits, per group:
  group 1 in degrees (FANUC convention: J3 against the horizontal), group 2 in mm for the
  linear gantry axes and degrees for the rotary one (units checked too); the writer
  passes the gantry's limits narrowed to the cell's travel (``cell.gantry``);
- **motion instructions**: a motion line's position is ``P[n]`` or ``PR[n]`` with n >= 1;
  ``J``/``L``/``C`` moves carry a speed in the units of their kind (``%`` for J, 1..100;
  ``mm/sec`` or ``WELD_SPEED`` for L and C, above 0) and a termination ``FINE`` or
  ``CNT0``..``CNT100``;
- **other instructions**: one the controller knows (:mod:`olp_fanuc.instructions`);
  ``FROBNICATE 7`` is refused at load (ASBN-092);
- **CONFIG turn numbers** of Cartesian positions within the reach of J1, J4 and J6
  (turn t holds (-180 + 360 t, 180 + 360 t] deg; MOTN-018 otherwise);
- **welding**: every ``Arc Start`` closed by an ``Arc End`` (a warning otherwise).

Each problem is a :class:`LsProblem` with the file line (and column) it concerns.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

from olp_core.errors import ProgramFileError
from olp_fanuc.instructions import instruction_problem
from olp_fanuc.ls_format import POSITION_REF

if TYPE_CHECKING:
    from olp_core.robots import RobotModel
    from olp_fanuc.ls_parser import ParsedLs

GROUP_ROLE = {1: "the arm", 2: "the gantry axes"}
"""What each motion group of an olp robot model drives."""

NAME_RULE = re.compile(r"^[A-Z][A-Z0-9_]*$")
_MOTION = re.compile(r"^(?P<kind>[JLC])\s+(?P<target>P\[[0-9]+(?::[^\]]*)?\]|PR\[[0-9]+(?::[^\]]*)?\])(?P<rest>.*)$")
_TARGET = re.compile(r"^\s*(?:P|PR)\[[0-9]+(?::[^\]]*)?\](?P<rest>.*)$")
_ANY_TARGET = re.compile(r"^[JLCAS]\s+(?P<reg>PR|P)\[(?P<num>[^\]:]*)(?::[^\]]*)?\]")
_SPEED_TERM = re.compile(r"^\s+(?P<speed>(?:(?P<value>[0-9]+(?:\.[0-9]+)?)|R\[[0-9]+\])"
                         r"(?P<unit>%|mm/sec|cm/min|inch/min|deg/sec|sec|msec)"
                         r"|WELD_SPEED)\s+(?P<term>FINE|CNT\s*(?P<cnt>\d+)|CNT\s*R\[\d+\])(?=\s|$)")
_SPEED_UNITS = {"J": {"%", "sec", "msec"}, "L": {"mm/sec", "cm/min", "inch/min", "deg/sec", "sec", "msec", None},
                "C": {"mm/sec", "cm/min", "inch/min", "deg/sec", "sec", "msec", None}}


def motion_problem(kind: str, rest: str) -> str | None:
    """Why the part of a J/L/C motion after its target is not ``<speed> FINE|CNTn``
    (``None`` when it is); ``WELD_SPEED`` counts as a speed of L and C moves."""
    m = _SPEED_TERM.match(rest)
    want = {"J": "n% (or n sec)", "L": "n mm/sec (or WELD_SPEED)", "C": "n mm/sec (or WELD_SPEED)"}[kind]
    if m is None:
        return f"expected the speed ({want}) and the termination (FINE or CNT0..CNT100), found {rest.strip()!r}"
    unit = m.group("unit")
    if unit not in _SPEED_UNITS[kind] or (kind == "J" and m.group("speed") == "WELD_SPEED"):
        return f"a {kind} move takes its speed as {want}, not {m.group('speed')!r}"
    if m.group("cnt") is not None and not 0 <= int(m.group("cnt")) <= 100:
        return f"CNT{m.group('cnt')}: the termination CNT takes 0..100"
    value = m.group("value")
    if value is not None:
        v = float(value)
        if unit == "%" and not 1 <= v <= 100:
            return f"joint speed {value}%: a J move takes 1..100%"
        if unit != "%" and not v > 0:
            return f"speed {value}{unit}: a move's speed must be above 0"
    return None


def target_problem(text: str) -> str | None:
    """Why the position after the motion letter of a motion line (``J P[-1] ...``) is not
    ``P[n]`` or ``PR[n]`` with n >= 1, or ``None`` when it is (``P[0]`` is left to the
    check of positions /POS defines)."""
    m = _ANY_TARGET.match(text)
    if m is None:
        found = text[2:].split(maxsplit=1)[0] if len(text) > 2 and text[2:].split() else "nothing"
        return f"expected the position P[n] or PR[n] after {text[0]!r}, found {found[:40]!r}"
    reg, num = m.group("reg"), m.group("num")
    if not re.fullmatch(r"[0-9]+|R\[[0-9]+\]", num) or (reg == "PR" and num.isdigit() and int(num) < 1):
        return f"{reg}[{num[:20]}]: position numbers are whole numbers from 1 (or R[n])"
    return None


def turn_problems(config, lower: list[float], upper: list[float], names: list[str]) -> list[str]:
    """Why a CONFIG's turn numbers of J1, J4, J6 cannot be reached within the joints'
    limits (deg): turn t holds the angles in (-180 + 360 t, 180 + 360 t] (digest §2.2);
    the controller refuses an unreachable one (MOTN-018)."""
    out = []
    for t, lo, hi, name in zip(config.turns, lower, upper, names):
        if not (-180 + 360 * t < hi and 180 + 360 * t >= lo):
            out.append(f"CONFIG turn {t} of {name} needs {name} in ({-180 + 360 * t}, {180 + 360 * t}] deg, outside "
                       f"its limits [{lo:g}, {hi:g}]")
    return out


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


def motion_groups(robot: "RobotModel") -> dict[int, list[int]]:
    """Joint indices (controller order) of each motion group of ``robot``: group 1 the arm
    (its last six joints), group 2 the axes before them (a gantry), when there are any."""
    n = robot.dof
    off = n - 6 if n > 6 else 0
    return {1: list(range(off, n)), 2: list(range(off))} if off else {1: list(range(n))}


def joint_kinds(robot: "RobotModel") -> list[str]:
    """URDF type (``revolute``, ``prismatic``, ...) of each of the model's joints, in
    controller order (read from the URDF text with the standard library)."""
    import xml.etree.ElementTree as ET

    types = {j.get("name"): j.get("type") for j in ET.fromstring(robot.urdf).iter("joint")}
    return [types.get(name, "revolute") or "revolute" for name in robot.joint_names]


def check_program(parsed: "ParsedLs", robot: "RobotModel | None" = None, *,
                  max_name_length: int = DEFAULT_MAX_NAME_LENGTH,
                  limits: tuple[list[float], list[float]] | None = None) -> list[LsProblem]:
    """Every problem of a parsed program, in file order.

    Parameters
    ----------
    parsed : the result of :func:`olp_fanuc.ls_parser.parse_ls`.
    robot : the robot model whose motion groups and joint limits (deg, mm for linear
        axes; controller convention) apply: group 1 = the arm, group 2 = its gantry axes
        (:func:`motion_groups`); ``None`` skips the robot's checks.
    max_name_length : longest allowed program name.
    limits : (lower, upper) per joint of ``robot`` (controller order), in place of the
        model's own: e.g. the gantry axes narrowed to the cell's travel.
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
        mm = _MOTION.match(line.text)
        target = target_problem(line.text) if line.is_motion else None
        if target:
            out.append(LsProblem("error", "motion", f"line {idx + 1}: {target}", n))
        elif not line.is_motion and (why := instruction_problem(line.text)):
            out.append(LsProblem("error", "instruction", f"line {idx + 1}: {why}", n))
        elif mm:
            kind, k, rest = mm.group("kind"), 0, mm.group("rest")
            if kind == "C":  # C P[via] ; the continuation holds P[end] <speed> <termination>
                end = _TARGET.match(line.continuations[0]) if line.continuations else None
                k, rest = 1, (end.group("rest") if end else None)
            why = (motion_problem(kind, rest) if rest is not None
                   else "a circular move C P[via] needs its end point, speed and termination on the next line")
            if why:
                out.append(LsProblem("error", "motion", f"line {idx + 1}: {why}", n + k))
        for k, piece in enumerate(pieces):
            for m in POSITION_REF.finditer(piece):
                num = int(m.group(1))
                used.add(num)
                if num not in defined:
                    out.append(LsProblem("error", "undefined-position",
                                         f"line {idx + 1} uses P[{num}], which /POS does not define", n + k,
                                         parsed.column_of(n + k, m.group(0))))
            for m in re.finditer(r"\b(UFRAME_NUM|UTOOL_NUM)\s*=\s*([^\s;]*)", piece):
                lo, hi = (0, 9) if m.group(1) == "UFRAME_NUM" else (1, 10)
                value = m.group(2)
                if re.fullmatch(r"R\[[0-9]+\]", value):
                    continue
                if not re.fullmatch(r"[0-9]+", value):
                    out.append(LsProblem("error", "frame", f"{m.group(1)}={value[:20]!r}: expected a frame number "
                                         f"{lo}..{hi} or R[n]", n + k))
                elif not lo <= int(value) <= hi:
                    out.append(LsProblem("error", "frame", f"{m.group(1)}={int(value)} is out of range {lo}..{hi}",
                                         n + k))
            if re.search(r"\bArc Start\b", piece):
                arc_open = idx + 1
            if re.search(r"\bArc End\b", piece):
                arc_open = None
    if arc_open is not None:
        out.append(LsProblem("warning", "arc", f"Arc Start on line {arc_open} is never followed by Arc End",
                             parsed.mn_line[arc_open - 1]))
    active = set(prog.attr.active_groups())
    groups = motion_groups(robot) if robot is not None else {}
    kinds = joint_kinds(robot) if robot is not None else []
    lower = list(limits[0]) if limits is not None else (list(robot.lower_deg) if robot is not None else [])
    upper = list(limits[1]) if limits is not None else (list(robot.upper_deg) if robot is not None else [])
    for k in sorted(groups):
        if k not in active:
            out.append(LsProblem("error", "group", f"robot model {robot.name!r} drives {GROUP_ROLE[k]} as motion "
                                 f"group {k}, which DEFAULT_GROUP = {prog.attr.default_group} does not activate",
                                 parsed.attr_line))
    for p in prog.positions:
        line = parsed.pos_line.get(p.number)
        if p.number not in used:
            out.append(LsProblem("warning", "unused-position", f"P[{p.number}] is defined but never used", line))
        have = {g.group for g in p.groups}
        for k in sorted(active - have):
            out.append(LsProblem("error", "group-missing", f"P[{p.number}] has no GP{k} data, but DEFAULT_GROUP = "
                                 f"{prog.attr.default_group} activates group {k}", line))
        for g in p.groups:
            if g.group not in active:
                out.append(LsProblem("error", "group", f"P[{p.number}] has data for GP{g.group}, which "
                                     f"DEFAULT_GROUP = {prog.attr.default_group} does not activate", line))
            if robot is None:
                continue
            if g.group not in groups:
                out.append(LsProblem("error", "group", f"P[{p.number}] has data for GP{g.group}; robot model "
                                     f"{robot.name!r} has motion group(s) "
                                     + ", ".join(f"{k} ({GROUP_ROLE[k]})" for k in sorted(groups)), line))
                continue
            idx = groups[g.group]
            if g.joints is None:
                if g.group != 1:
                    out.append(LsProblem("error", "joint-form", f"P[{p.number}] GP{g.group} holds "
                                         f"{GROUP_ROLE[g.group]} of {robot.name}: joint values expected, "
                                         "not X, Y, Z, W, P, R", line))
                elif g.config is not None and len(idx) == 6:
                    turned = [idx[0], idx[3], idx[5]]
                    for why in turn_problems(g.config, [lower[j] for j in turned], [upper[j] for j in turned],
                                             [f"J{j - idx[0] + 1}" for j in turned]):
                        out.append(LsProblem("error", "config", f"P[{p.number}]: {why} on {robot.name}", line))
                continue
            if len(g.joints) != len(idx):
                out.append(LsProblem("error", "joint-count", f"P[{p.number}] GP{g.group} has {len(g.joints)} joint "
                                     f"values, {GROUP_ROLE[g.group]} of robot model {robot.name!r} has {len(idx)}",
                                     line))
                continue
            prefix = f"P[{p.number}]" + ("" if g.group == 1 else f" GP{g.group}")
            for j, (v, unit) in enumerate(zip(g.joints, g.joint_units or [])):
                jj = idx[j]
                ln, col = parsed.joint_where.get((p.number, g.group, j), (line, None))
                want = "mm" if kinds[jj] == "prismatic" else "deg"
                if unit != want:
                    out.append(LsProblem("error", "joint-unit", f"{prefix} J{j + 1} ({robot.joint_names[jj]}) is "
                                         f"in {want}, not {unit}", ln, col))
                    continue
                lo, hi = lower[jj], upper[jj]
                if not lo - 1e-9 <= v <= hi + 1e-9:
                    extra = "" if g.group == 1 else f" ({robot.joint_names[jj]})"
                    out.append(LsProblem("error", "joint-limit",
                                         f"{prefix} J{j + 1}{extra} = {v:.3f} {unit} is outside the limits "
                                         f"[{lo:g}, {hi:g}] of {robot.name}", ln, col))
    out.sort(key=lambda q: (q.line or 0, q.column or 0))
    return out


def raise_on_errors(parsed: "ParsedLs", problems: list[LsProblem]) -> None:
    """Raise a :class:`ProgramFileError` for the first error among ``problems``."""
    for q in problems:
        if q.severity == "error":
            raise ProgramFileError(q.message, path=parsed.path, line=q.line, column=q.column)
