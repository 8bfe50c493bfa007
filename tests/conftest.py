"""Fixtures for the core's tests: the toy plugin of :mod:`olp_core.testing`, registered
for one test only."""

from __future__ import annotations

from olp_core.testing import (TOY_CAD, TOY_JOB, TOY_URDF, ToyClassifier, ToyPlugin, ToyReader,  # noqa: F401
                              ToyWriter, toy_model)
from olp_core.testing.fixtures import toy_job, toy_plugins, write_job  # noqa: F401

JOB = TOY_JOB
CAD = TOY_CAD
