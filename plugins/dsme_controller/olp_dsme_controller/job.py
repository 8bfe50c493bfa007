"""The DSME job program (``<name>.job``): a header naming block, robot, seams, the block's
extent and the welding conditions, followed by the three sections of the standard program,
with the ``ARCON`` lines carrying the condition values (see the plugin README).

Units: mm for positions and lengths, mm/s for speeds, deg for angles; A, V, m/min for the
welding conditions.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from olp_core.errors import ProgramFileError
from olp_dsme_controller.grammar import check_number, fail, header_name, split_lines, tokens_with_columns
from olp_dsme_controller.number_format import format_mm
from olp_dsme_controller.standard import (
    FrozenModel,
    StandardProgram,
    parse_pgm,
    parse_rpy,
    parse_rule,
    standard_program_texts,
)


class JobCondition(FrozenModel):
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


class JobSeam(FrozenModel):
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


class JobProgram(FrozenModel):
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
        fail(f"expected {key}=<value>, found {tok!r}", path, ln, col)
    return tok[len(key) + 1:]


def _float(tok: str, col: int, path, ln, what: str) -> float:
    check_number(tok, col, path, ln, what)
    return float(tok)


def parse_job(text: str, path: str | Path | None = None) -> JobProgram:
    """Parse a ``.job`` file written by :func:`format_job` (errors name path, line, column)."""
    lines = split_lines(text)
    name = header_name(lines, "job", path)
    fields: dict[str, Any] = {"seams": [], "conditions": []}
    ln = 1
    end = None
    for ln, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        toks, cols = tokens_with_columns(raw)
        key = toks[0]
        if key == "END":
            end = ln
            break
        rest = raw[cols[1] - 1:].rstrip() if len(toks) > 1 else ""
        if key in ("BLOCK", "ROBOT", "PROGRAM"):
            if not rest:
                fail(f"{key} needs a value", path, ln)
            fields[key.lower()] = rest
        elif key in ("EXTENT", "PLACEMENT"):
            n = 6 if key == "EXTENT" else 4
            if len(toks) != n + 1:
                fail(f"{key} takes {n} numbers, found {len(toks) - 1}", path, ln)
            vals = tuple(_float(t, c, path, ln, "a number") for t, c in zip(toks[1:], cols[1:]))
            fields["extent_mm" if key == "EXTENT" else "placement"] = vals
        elif key == "COND":
            if len(toks) < 2 or not re.fullmatch(r"C\d{2,}", toks[1]):
                fail("expected COND C<nn> ...", path, ln, cols[1] if len(toks) > 1 else None)
            kv: dict[str, Any] = {"number": int(toks[1][1:])}
            names = {"A": "current_a", "V": "voltage_v", "S": "speed_mm_s", "F": "wire_feed_m_min",
                     "W": "weave_mm", "PASS": "passes", "KEY": "key", "SRC": "source"}
            for t, c in zip(toks[2:], cols[2:]):
                k, _, v = t.partition("=")
                if k not in names or not v:
                    fail(f"unexpected {t!r} in COND", path, ln, c)
                if k in ("KEY", "SRC"):
                    kv[names[k]] = v
                elif k == "PASS":
                    check_number(v, c, path, ln, "an integer pass count", integer=True)
                    if int(v) < 1:
                        fail(f"COND: PASS= must be at least 1, found {v}", path, ln, c)
                    kv[names[k]] = int(v)
                else:
                    value = _float(v, c + len(k) + 1, path, ln, f"a number after {k}=")
                    if value < 0 or (value == 0 and k != "W"):
                        fail(f"COND: {k}= must be {'at least 0' if k == 'W' else 'positive'}, found {v}", path, ln,
                             c + len(k) + 1)
                    kv[names[k]] = value
            for k in ("current_a", "voltage_v", "speed_mm_s"):
                if k not in kv:
                    fail(f"COND lacks {[a for a, b in names.items() if b == k][0]}=", path, ln)
            fields["conditions"].append(JobCondition(**kv))
        elif key == "SEAM":
            if len(toks) != 8:
                fail(f"SEAM takes 7 fields (id class position LEN= LEG= T= C<nn>), found {len(toks) - 1}", path, ln)
            leg = _kv(toks[5], "LEG", cols[5], path, ln)
            cond = toks[7]
            if not re.fullmatch(r"C\d{2,}", cond):
                fail(f"expected a condition number C<nn>, found {cond!r}", path, ln, cols[7])
            fields["seams"].append(JobSeam(
                id=toks[1], geometry=toks[2], position=toks[3],
                length_mm=_float(_kv(toks[4], "LEN", cols[4], path, ln), cols[4] + 4, path, ln, "a length (mm)"),
                leg_mm=None if leg == "-" else _float(leg, cols[5] + 4, path, ln, "a leg length (mm)"),
                thickness_mm=_float(_kv(toks[6], "T", cols[6], path, ln), cols[6] + 2, path, ln, "a thickness (mm)"),
                condition=int(cond[1:])))
        else:
            fail(f"unknown job header keyword {key!r}", path, ln, cols[0])
    if end is None:
        fail("job header has no END line", path, ln)
    for k in ("block", "robot", "program", "extent_mm", "placement"):
        if k not in fields:
            fail(f"job header lacks {k.split('_')[0].upper()}", path, end)
    rest = lines[end:]
    sections: dict[str, tuple[int, list[str]]] = {}
    current = None
    for i, raw in enumerate(rest, start=end + 1):
        m = re.fullmatch(r":(\S+)\.(pgm|rpy|rule)", raw.strip())
        if m:
            current = m.group(2)
            if current in sections:
                fail(f"second .{current} section", path, i)
            sections[current] = (i, [raw])
        elif current is None:
            if raw.strip():
                fail("expected a ':<name>.pgm' section after END", path, i)
        else:
            sections[current][1].append(raw)
    parsed = {}
    for ext, parse in (("pgm", parse_pgm), ("rpy", parse_rpy), ("rule", parse_rule)):
        if ext not in sections:
            fail(f"job has no .{ext} section", path, len(lines))
        start, body = sections[ext]
        try:
            parsed[ext] = parse("\n".join(body), path)
        except ProgramFileError as e:  # re-anchor the line number to the job file
            raise ProgramFileError(e.message, path=path, line=(e.line or 1) + start - 1, column=e.column) from None
    std = StandardProgram(name=parsed["pgm"].name, pgm=parsed["pgm"], rpy=parsed["rpy"], rule=parsed["rule"])
    return JobProgram(name=name, standard=std, **fields)
