"""Fuzz the FANUC .LS parser and the controller checks: bytes → program → problems (with
the M-6iB model), and the writer on what parsed: its text must parse again, and after
one pass writing and reading must change nothing.

Only :class:`~olp_core.errors.ProgramFileError` is an expected outcome; anything else is
a crash. ``python bench/fuzz/fuzz_ls.py --seconds 180``.
"""

from __future__ import annotations

import atheris
import pydantic  # noqa: F401 - imported before instrumentation: not fuzzed

from _harness import main

with atheris.instrument_imports(include=["olp_fanuc.ls_parser", "olp_fanuc.checks", "olp_fanuc.instructions",
                                         "olp_fanuc.ls_format", "olp_fanuc.ls_writer"]):
    from olp_core.errors import ProgramFileError
    from olp_fanuc.checks import check_program
    from olp_fanuc.ls_parser import parse_ls, parse_ls_bytes
    from olp_fanuc.ls_writer import ls_text
    from olp_fanuc.robot_models import fanuc_m6ib

ROBOT = fanuc_m6ib()


def one_input(data: bytes) -> None:
    try:
        parsed = parse_ls_bytes(data, "fuzz.LS")
    except ProgramFileError:
        return
    check_program(parsed, ROBOT)
    try:
        first = ls_text(parsed.program)
    except ValueError:  # more program lines than the writer numbers (MAX_LINES)
        return
    # what the writer writes, the parser reads; after one pass (values rounded to the
    # controller's 3 decimals) writing and reading again changes nothing
    second = ls_text(parse_ls(first, "rewritten.LS").program)
    third = ls_text(parse_ls(second, "rewritten-2.LS").program)
    if third != second:
        raise AssertionError("writing the parsed program again changed its text")


if __name__ == "__main__":
    main("ls", one_input)
