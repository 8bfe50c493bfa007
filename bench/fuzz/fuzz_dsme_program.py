"""Fuzz the DSME program parsers: a ``.job`` file, or the three parts of a standard program
(``.pgm``, ``.rpy``, ``.rule``, split at the first two NUL bytes of the input), as
``olp controller send dsme`` and the emulator read them; a parsed program is formatted and
parsed again: after one pass through the writer (which spells numbers canonically) formatting and
reading must change nothing.

Only :class:`~olp_core.errors.ProgramFileError` is an expected outcome; anything else is a
crash. ``python bench/fuzz/fuzz_dsme_program.py --seconds 180``.
"""

from __future__ import annotations

import atheris
import numpy  # noqa: F401 - imported before instrumentation: not fuzzed
import pydantic  # noqa: F401

from _harness import main

with atheris.instrument_imports(include=["olp_dsme_controller.grammar", "olp_dsme_controller.standard",
                                         "olp_dsme_controller.job", "olp_dsme_controller.program_files",
                                         "olp_dsme_controller.number_format"]):
    from olp_core.errors import ProgramFileError
    from olp_dsme_controller.job import format_job, parse_job
    from olp_dsme_controller.program_files import program_from_texts
    from olp_dsme_controller.standard import standard_program_texts


def one_input(data: bytes) -> None:
    try:
        if data[:1] == b":" and b"\x00" not in data:
            text = data.decode("utf-8")
            # the writer spells numbers canonically (0.1 mm: W=0.2222 is written W=0.2), so one pass
            # through it normalises; after that, formatting and reading must change nothing
            once = parse_job(format_job(parse_job(text, "FUZZ.job")), "FUZZ.job")
            assert parse_job(format_job(once), "FUZZ.job") == once, "a formatted .job reads back differently"
            return
        pgm, _, rest = data.partition(b"\x00")
        rpy, _, rule = rest.partition(b"\x00")
        program = program_from_texts("FUZZ", {"pgm": pgm, "rpy": rpy, "rule": rule})
        again = program_from_texts("FUZZ", {k: v.encode() for k, v in standard_program_texts(program).items()})
        assert again == program, "a formatted program reads back differently"
    except UnicodeDecodeError:
        pass  # program_from_texts names non-UTF-8 parts; a bare .job's decoding is the file reader's
    except ProgramFileError:
        pass


if __name__ == "__main__":
    main("dsme_program", one_input)
