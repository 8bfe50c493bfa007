"""Shared fixtures of the csm tests: the registered FANUC model (through the core's registry,
as the reader gets it) and its solver at the base frame."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def plugins():
    from olp_core.plugins import load_plugins

    return load_plugins()


@pytest.fixture(scope="session")
def solver(plugins):
    from olp_core.kinematics.solver import RobotSolver

    return RobotSolver(plugins.registry.get("robot_model", "fanuc_m6ib").impl())
