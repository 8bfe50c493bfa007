"""Fuzz the loader of saved artifacts (``olp run --from``): bytes → ``artifacts/<stage>.json``
→ :func:`~olp_core.artifacts.load_artifact` with the read, classify or sequence stage's model
(chosen by the input's first byte): UTF-8, strict JSON, finite numbers, the model.

Only :class:`~olp_core.errors.UserInputError` (a ``SavedArtifactError``) is an expected
outcome; anything else is a crash. ``python bench/fuzz/fuzz_artifact.py --seconds 180``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import atheris
import pydantic  # noqa: F401 - imported before instrumentation: not fuzzed
import pydantic_core  # noqa: F401

from _harness import main

with atheris.instrument_imports(include=["olp_core.artifacts", "olp_core.domain"]):
    from olp_core.artifacts import artifact_model, load_artifact
    from olp_core.errors import UserInputError

STAGES = ("read", "classify", "sequence")
MODELS = [artifact_model(s) for s in STAGES]
FILE = Path(tempfile.mkdtemp(prefix="olp-fuzz-artifact-")) / "artifact.json"


def one_input(data: bytes) -> None:
    model = MODELS[data[0] % len(MODELS)] if data else MODELS[0]
    FILE.write_bytes(data)
    try:
        load_artifact(FILE, model)
    except UserInputError:
        pass


if __name__ == "__main__":
    main("artifact", one_input)
