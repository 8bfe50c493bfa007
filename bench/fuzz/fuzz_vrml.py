"""Fuzz the VRML97 geometry reader: bytes (gzip-compressed too) → text → meshes.

Only :class:`~olp_core.errors.CadFileError` is an expected outcome; anything else is a
crash. ``python bench/fuzz/fuzz_vrml.py --seconds 180``.
"""

from __future__ import annotations

import atheris
import numpy  # noqa: F401 - imported before instrumentation: not fuzzed
import pydantic  # noqa: F401
import trimesh  # noqa: F401

from _harness import main

with atheris.instrument_imports(include=["olp_tribon", "olp_core.limits"]):
    from olp_core.errors import CadFileError
    from olp_core.limits import MAX_VRML_BYTES, gunzip_capped
    from olp_tribon.decoding import text_from_bytes
    from olp_tribon.vrml import meshes_from_vrml_text


def one_input(data: bytes) -> None:
    try:
        if data[:2] == b"\x1f\x8b":
            data = gunzip_capped(data, max_bytes=MAX_VRML_BYTES, source="fuzz.wrl.gz", what="VRML",
                                 error=CadFileError)
        text = text_from_bytes(data, source="fuzz.wrl", expected="a VRML97 file")
        meshes_from_vrml_text(text, source="fuzz.wrl")
    except CadFileError:
        pass


if __name__ == "__main__":
    main("vrml", one_input)
