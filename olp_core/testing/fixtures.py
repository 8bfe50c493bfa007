"""pytest fixtures over :mod:`olp_core.testing`; import them into a ``conftest.py``::

    from olp_core.testing.fixtures import toy_job, toy_plugins, write_job  # noqa: F401
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from olp_core import testing


@pytest.fixture
def toy_plugins():
    """Plugins with only the core's built-ins and the toy plugin (no entry points)."""
    return testing.toy_plugins()


@pytest.fixture
def toy_job(tmp_path):
    """A job folder with a toy CAD file; returns the job path."""
    return testing.write_toy_job(tmp_path)


@pytest.fixture
def write_job(tmp_path):
    """``write(text, name="job.yaml")``: write a (dedented) job file into the test's folder."""
    def write(text: str, name: str = "job.yaml") -> Path:
        p = tmp_path / name
        p.write_text(textwrap.dedent(text))
        return p

    return write
