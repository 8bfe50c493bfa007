"""Fuzz the job-file loader (``olp run``, ``olp validate``): bytes → a job file →
:func:`~olp_core.jobs.load_job` (UTF-8, YAML without aliases bombs or tags, depth, the job
model with its lines).

Only :class:`~olp_core.errors.UserInputError` (a ``JobFileError``) is an expected outcome;
anything else is a crash. The input is written to one scratch file under the work folder
(``load_job`` reads a path). ``python bench/fuzz/fuzz_job_yaml.py --seconds 180``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import atheris
import pydantic  # noqa: F401 - imported before instrumentation: not fuzzed
import yaml  # noqa: F401

from _harness import main

with atheris.instrument_imports(include=["olp_core.jobs", "olp_core.domain.cell"]):
    from olp_core.errors import UserInputError
    from olp_core.jobs import load_job

JOB = Path(tempfile.mkdtemp(prefix="olp-fuzz-job-")) / "job.yaml"


def one_input(data: bytes) -> None:
    JOB.write_bytes(data)
    try:
        load_job(JOB)
    except UserInputError:
        pass


if __name__ == "__main__":
    main("job_yaml", one_input)
