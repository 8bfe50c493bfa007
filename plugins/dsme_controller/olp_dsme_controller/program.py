"""The DSME standard program (seed 1 §2, Fig. 3) and the job program built from it.

A *standard program* is three text files sharing one name (``.pgm`` instructions, ``.rpy``
torch orientations, ``.rule`` position rules); a *job program* (``<name>.job``) is a header
naming block, robot, seams, extent and welding conditions followed by the three sections.
The code lives in modules of one concern each; this module gathers their public names:

- :mod:`olp_dsme_controller.grammar` — the instruction grammar (:data:`INSTRUCTIONS`,
  :class:`Operand`, :data:`TEACHING_POINT`, :data:`REGISTER`, :data:`FRAMES`);
- :mod:`olp_dsme_controller.number_format` — canonical number spellings
  (:func:`format_mm`, :func:`format_deg`, :func:`format_compact`, :func:`format_speed`);
- :mod:`olp_dsme_controller.standard` — the standard program's models
  (:class:`StandardProgram`, :class:`PgmFile`, :class:`Instruction`, :class:`RpyEntry`,
  :class:`RuleEntry`, ...), :func:`parse_pgm`/:func:`parse_rpy`/:func:`parse_rule` and
  :func:`format_pgm`/:func:`format_rpy`/:func:`format_rule`;
- :mod:`olp_dsme_controller.job` — the job program (:class:`JobProgram`,
  :class:`JobCondition`, :class:`JobSeam`, :func:`parse_job`, :func:`format_job`);
- :mod:`olp_dsme_controller.program_files` — files and received bytes
  (:func:`read_standard_program`, :func:`write_standard_program`,
  :func:`read_job_program`, :func:`program_from_texts`).

Units: mm for positions and distances, mm/s for linear speeds, percent of the maximum
for joint speeds, degrees for angles, A, V, m/min for welding conditions.
"""

from __future__ import annotations

from olp_dsme_controller.grammar import FRAMES, INSTRUCTIONS, REGISTER, TEACHING_POINT, Operand
from olp_dsme_controller.job import JobCondition, JobProgram, JobSeam, format_job, parse_job
from olp_dsme_controller.number_format import format_compact, format_deg, format_mm, format_speed
from olp_dsme_controller.program_files import (
    program_from_texts,
    read_job_program,
    read_standard_program,
    write_standard_program,
)
from olp_dsme_controller.standard import (
    RULE_CODES,
    Instruction,
    PgmFile,
    RpyEntry,
    RpyFile,
    RuleEntry,
    RuleFile,
    StandardProgram,
    format_pgm,
    format_rpy,
    format_rule,
    parse_pgm,
    parse_rpy,
    parse_rule,
    standard_program_texts,
)

__all__ = [
    "FRAMES", "INSTRUCTIONS", "REGISTER", "RULE_CODES", "TEACHING_POINT", "Instruction", "JobCondition", "JobProgram",
    "JobSeam", "Operand", "PgmFile", "RpyEntry", "RpyFile", "RuleEntry", "RuleFile", "StandardProgram",
    "format_compact", "format_deg", "format_job", "format_mm", "format_pgm", "format_rpy", "format_rule",
    "format_speed", "parse_job", "parse_pgm", "parse_rpy", "parse_rule", "program_from_texts", "read_job_program",
    "read_standard_program", "standard_program_texts", "write_standard_program",
]
