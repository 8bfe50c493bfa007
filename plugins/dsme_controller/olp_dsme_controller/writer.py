"""The ``dsme`` program writer: neutral programs → DSME standard programs and job programs.

For every neutral program (one per robot: ``split_by: robot``) it writes, inside the
output folder's ``<folder>/`` (default ``dsme/``):

- the standard program ``<name>.pgm``, ``<name>.rpy``, ``<name>.rule`` (seed 1 Fig. 3),
  with ``ARCON C<nn>`` naming the welding condition by number;
- the job program ``<name>.job``: a header (block, robot, extent of the block's seams,
  block placement, the welding conditions looked up in the database, the seams) and the
  three sections of the standard program with the ``ARCON`` values filled in (seed 1 §2:
  "the standard program including this information is referred to as a job program").

The welding-condition database is ``<folder>/conditions.sqlite``, created from the CSV
(``conditions`` option, default the bundled one) on every run. ``<name>`` is
``safe_filename(program name)``, so names from CAD files cannot leave the folder.
See the plugin README for the instruction set and the rule codes.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

from pydantic import Field

from olp_core.stages import Options, ProgramWriter

if TYPE_CHECKING:
    from olp_core.stages import WriteInputs
    from olp_core.context import StageContext
    from olp_core.domain import NeutralProgram, ProgramSet, Seam, SeamSet, Step, WeldingConditions
    from olp_dsme_controller.conditions import ConditionDatabase
    from olp_dsme_controller.program import JobProgram, StandardProgram


class DsmeProgramWriter(ProgramWriter):
    """DSME standard programs (.pgm/.rpy/.rule) and job programs (.job) with welding conditions."""

    class Options(Options):
        conditions: str | None = Field(
            None, description="welding-condition CSV (relative to the job file); default: the bundled table")
        split_by: Literal["robot"] = Field(
            "robot", description="one standard program and one job program per robot")
        folder: str = Field("dsme", description="sub-folder of the output folder for the programs")
        use_file_conditions: bool = Field(
            True, description="conditions given in the CAD file win over the database")
        leg_per_thickness: float = Field(
            0.4, gt=0, le=1.0, description="leg length = this x plate thickness when a seam has no leg, mm/mm")
        home_flag: int = Field(1, ge=1, le=9, description="home position number of RHOME (HF=)")

    def run(self, inputs: "WriteInputs", ctx: "StageContext") -> "ProgramSet":
        from olp_core.domain import ProgramSet, WrittenProgram
        from olp_core.errors import UserInputError
        from olp_core.naming import safe_filename
        from olp_dsme_controller.conditions import create_condition_database
        from olp_dsme_controller.program import format_job, standard_program_texts

        o = self.options
        folder = "/".join(safe_filename(p) for p in o.folder.replace("\\", "/").split("/") if p) or "dsme"
        csv_path = ctx.resolve(o.conditions) if o.conditions else None
        db = create_condition_database(ctx.output_path(folder, "conditions.sqlite"), csv_path)
        written = []
        names: dict[str, str] = {}
        programs = inputs.plan.programs
        try:
            for prog in programs:
                name = safe_filename(prog.name)
                if name in names:
                    raise UserInputError(f"programs {names[name]!r} and {prog.name!r} "
                                         f"would both be written as {name!r}")
                names[name] = prog.name
                standard, job = programs_from_neutral(prog, name, ctx, db, o, inputs.seams)
                files = []
                for ext, text in standard_program_texts(standard).items():
                    files.append(self._put(ctx, folder, f"{name}.{ext}", text))
                files.append(self._put(ctx, folder, f"{name}.job", format_job(job)))
                written.append(WrittenProgram(robot=prog.robot, name=name, files=files))
        finally:
            db.close()
        return ProgramSet(writer="dsme", neutral=list(programs), written=written)

    @staticmethod
    def _put(ctx: "StageContext", folder: str, filename: str, text: str) -> str:
        path = ctx.output_path(folder, filename)
        path.write_bytes(text.encode("utf-8"))
        return ctx.relative(path)


# --------------------------------------------------------------------------------------
# neutral program → standard program + job program
# --------------------------------------------------------------------------------------


def _seam_blocks(steps: list["Step"]) -> list[tuple[str | None, list["Step"]]]:
    """Consecutive steps grouped by their ``seam`` (``None`` = travel between seams)."""
    out: list[tuple[str | None, list]] = []
    for s in steps:
        if out and out[-1][0] == s.seam and s.seam is not None:
            out[-1][1].append(s)
        else:
            out.append((s.seam, [s]))
    return out


def conditions_for_seam(seam: "Seam", template, db: "ConditionDatabase", *, use_file_conditions: bool,
                        leg_per_thickness: float) -> tuple["WeldingConditions", int, str, str]:
    """(conditions, passes, key, source) of a seam: the CAD file's when allowed and given,
    else the database's for (position, leg, thickness)."""
    if use_file_conditions and seam.conditions is not None:
        return seam.conditions, seam.passes, "-", "file"
    position = template.condition_position or seam.position
    m = db.lookup(position, seam.leg_mm, seam.thickness_mm, seam_id=seam.id, leg_per_thickness=leg_per_thickness)
    return m.conditions, m.passes, m.key, "database"


def _rule_entries(prog: "NeutralProgram", blocks) -> dict:
    """Rule entry per point name: G52 for via points, A52 relative to the seam's weld
    point for everything that belongs to a seam (so it follows the touch shift)."""
    from olp_dsme_controller.program import RuleEntry

    pos = {p.name: p.position for p in prog.points}
    rules: dict[str, RuleEntry] = {}
    for p in prog.points:
        if p.seam is None:
            rules[p.name] = RuleEntry.g52(p.name, p.position)
    for seam_id, steps in blocks:
        if seam_id is None:
            continue
        kinds = [s.kind for s in steps]
        on, off = kinds.index("arc_on"), kinds.index("arc_off")
        before = [s.point for s in steps[:on] if s.point]
        after = [s.point for s in steps[off + 1:] if s.point]
        weld = [n for s in steps[on + 1: off] for n in (s.via, s.point) if n]
        entry = before[-1]
        exit_ = weld[-1] if weld else entry
        ref = pos[before[0]]  # the approach point: direction of the weld points' A52 line
        path = [entry, *weld]
        for n in path:
            rules.setdefault(n, RuleEntry.a52(n, pos[n], ref, 0.0))
        for names, corner in ((before, entry), (after, exit_)):
            for n in names:
                if n in rules:
                    continue
                s = math.dist(pos[n], pos[corner])
                rules[n] = RuleEntry.a52(n, pos[corner], pos[n], s)
    return rules


def programs_from_neutral(prog: "NeutralProgram", name: str, ctx: "StageContext", db: "ConditionDatabase",
                          o, seamset: "SeamSet | None" = None) -> tuple["StandardProgram", "JobProgram"]:
    """The standard program and the job program of one neutral program; ``seamset``: the
    classified seams (their welding data)."""
    from olp_core.errors import UserInputError
    from olp_dsme_controller.program import (
        Instruction, JobCondition, JobProgram, JobSeam, PgmFile, RpyEntry, RpyFile, RuleFile, StandardProgram,
        format_speed)
    from olp_dsme_controller.templates import seam_instructions, template_for, template_from_steps

    by_id = seamset.by_id() if seamset is not None else {}
    try:
        gantry = ctx.cell.robot(prog.robot).gantry
    except KeyError:
        raise UserInputError(f"program {prog.name!r} is for robot {prog.robot!r}, which the cell lacks") from None

    blocks = _seam_blocks(prog.steps)
    cond_numbers: dict[tuple, int] = {}
    job_conds: list[JobCondition] = []
    job_seams: list[JobSeam] = []
    std_ops: list[tuple[str, tuple[str, ...]]] = []
    job_ops: list[tuple[str, tuple[str, ...]]] = []
    for seam_id, steps in blocks:
        if seam_id is None:
            for s in steps:
                if s.kind == "home":
                    op = ("RHOME", (f"V={format_speed(s.speed_pct or 30.0)}(%)", f"HF={o.home_flag}"))
                elif s.kind == "move_joint":
                    op = ("GMOVJ" if gantry else "RMOVJ",
                          (s.point, f"V={format_speed(s.speed_pct or 30.0)}(%)", "PL=0"))
                else:
                    raise UserInputError(f"program {prog.name}: step {s.kind!r} outside a seam cannot be written")
                std_ops.append(op)
                job_ops.append(op)
            continue
        seam = by_id.get(seam_id)
        arc_on = next(s for s in steps if s.kind == "arc_on")
        if seam is not None:
            template = template_for(seam.geometry_class)
            cond, passes, key, source = conditions_for_seam(
                seam, template, db, use_file_conditions=o.use_file_conditions, leg_per_thickness=o.leg_per_thickness)
        else:
            template = template_from_steps(steps)
            if arc_on.conditions is None:
                raise UserInputError(f"seam {seam_id}: no welding conditions and no seam set to look them up")
            cond, passes, key, source = arc_on.conditions, 1, "-", "file"
        ckey = (cond.current_a, cond.voltage_v, cond.speed_mm_s, cond.wire_feed_m_min, cond.weave_mm)
        if ckey not in cond_numbers:
            cond_numbers[ckey] = len(cond_numbers) + 1
            job_conds.append(JobCondition(number=cond_numbers[ckey], current_a=cond.current_a,
                                          voltage_v=cond.voltage_v, speed_mm_s=cond.speed_mm_s,
                                          wire_feed_m_min=cond.wire_feed_m_min, weave_mm=cond.weave_mm,
                                          passes=passes, key=key, source=source))
        number = cond_numbers[ckey]
        std_ops += seam_instructions(template, seam_id, steps, condition=number, conditions=cond, fill_conditions=False)
        job_ops += seam_instructions(template, seam_id, steps, condition=number, conditions=cond, fill_conditions=True)
        if seam is not None:
            job_seams.append(JobSeam(id="_".join(seam.id.split()), geometry=seam.geometry_class.value,
                                     position=seam.position, length_mm=seam.length_mm, leg_mm=seam.leg_mm,
                                     thickness_mm=seam.thickness_mm, condition=number))
    std_ops.append(("END", ()))
    job_ops.append(("END", ()))

    points = sorted(prog.points, key=lambda p: int(p.name[1:]))
    rules = _rule_entries(prog, blocks)
    rpy = RpyFile(name=name, entries=tuple(RpyEntry.from_values(p.name, p.rpy_deg) for p in points))
    rule = RuleFile(name=name, entries=tuple(rules[p.name] for p in points))

    def standard(ops) -> StandardProgram:
        ins = tuple(Instruction(number=i, mnemonic=m, operands=ops_) for i, (m, ops_) in enumerate(ops, start=1))
        return StandardProgram(name=name, pgm=PgmFile(name=name, instructions=ins), rpy=rpy, rule=rule)

    std = standard(std_ops)
    missing = std.unresolved_points()
    if missing:  # a planner/writer inconsistency, never user input
        raise RuntimeError(f"program {name}: teaching points without rule/rpy entries: {missing}")

    if seamset is not None and seamset.seams:
        every = [tp.position for s in seamset.seams for tp in (*s.points, s.approach, s.retreat)]
    else:
        every = [p.position for p in prog.points]
    lo = [min(p[i] for p in every) for i in range(3)]
    hi = [max(p[i] for p in every) for i in range(3)]
    pl = ctx.cell.placement
    job = JobProgram(name=name, block=" ".join(prog.block.split()) or "-", robot=prog.robot, program=name,
                     extent_mm=(*lo, *hi), placement=(pl.x_mm, pl.y_mm, pl.z_mm, pl.rz_deg),
                     seams=tuple(job_seams), conditions=tuple(job_conds), standard=standard(job_ops))
    return std, job
