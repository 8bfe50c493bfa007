"""Fuzz the TRIBON welding-information reader: bytes → text → parser → consistency checks.

Only :class:`~olp_core.errors.CadFileError` is an expected outcome; anything else is a
crash. ``python bench/fuzz/fuzz_tribon.py --seconds 180``.
"""

from __future__ import annotations

import atheris
import numpy  # noqa: F401 - imported before instrumentation: not fuzzed
import pydantic  # noqa: F401

from _harness import main

with atheris.instrument_imports(include=["olp_tribon", "olp_core.limits", "olp_core.geometry"]):
    from olp_core.errors import CadFileError
    from olp_tribon.checks import length_mismatches, segment_gaps
    from olp_tribon.decoding import text_from_bytes
    from olp_tribon.parser import parse_welding_information


def one_input(data: bytes) -> None:
    try:
        text = text_from_bytes(data, source="fuzz.wld", expected="a TRIBON welding information file")
        parsed = parse_welding_information(text, source="fuzz.wld")
        length_mismatches(parsed, 1.0)
        segment_gaps(parsed, 1.0)
    except CadFileError:
        pass


if __name__ == "__main__":
    main("tribon", one_input)
