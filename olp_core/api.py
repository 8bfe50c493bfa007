"""The core's public API for plugins: the modules a plugin may import.

A plugin (``plugins/<name>/olp_<name>/``) imports from the core only the modules listed
in :data:`PUBLIC_MODULES`, and from them only names without a leading underscore. It never
imports another plugin: plugins talk to each other through the registry (a job names
their implementations) and the artifacts they exchange. ``tests/test_import_boundary.py``
holds every bundled plugin to this; see ``docs/writing-a-plugin.md``.

Everything else in ``olp_core`` (the runner, the CLI, the registry, the checker's and the
collision sweep's internals, the classifiers, the scene builder, ...) may change without
notice. A plugin that needs something from there asks for it to be made public here.
"""

from __future__ import annotations

PUBLIC_MODULES: tuple[str, ...] = (
    # hooks and errors
    "olp_core",  # hookimpl, __version__
    "olp_core.errors",  # UserInputError, CadFileError, ProgramFileError, ControllerError, UnreachableError, ...
    # the data the stages exchange
    "olp_core.domain",
    "olp_core.domain.block",
    "olp_core.domain.cell",
    "olp_core.domain.plan",
    "olp_core.domain.program",
    "olp_core.domain.seam",
    "olp_core.domain.sequence",
    # implementing a stage
    "olp_core.stages",  # stage base classes, Options, reports
    "olp_core.context",  # StageContext
    "olp_core.naming",  # safe file names
    "olp_core.limits",  # input limits and the checks that enforce them (docs/limits.md)
    "olp_core.robots",  # RobotModel
    "olp_core.sections",  # ReportSection, ReportTable: a stage's own report rows
    "olp_core.testing",  # toy plugin and inputs for a plugin's own tests
    # commands
    "olp_core.commands",  # command_group, exit_with_error
    "olp_core.jobs",  # load_job: a command that reads a job's cell
    "olp_core.plugins",  # load_plugins: a command that needs the registry (robot models)
    "olp_core.runner",  # run_job, default_output: a command that runs a job it was given (olp studio JOB)
    "olp_core.artifacts",  # load_artifact, artifact_path, artifact_model: reading a finished run (olp studio)
    # geometry
    "olp_core.geometry.arcs",
    "olp_core.geometry.raycast",
    "olp_core.geometry.rotations",
    # kinematics
    "olp_core.kinematics",
    "olp_core.kinematics.chain",
    "olp_core.kinematics.conventions",
    "olp_core.kinematics.gantry",
    "olp_core.kinematics.gantry_urdf",
    "olp_core.kinematics.ik",
    "olp_core.kinematics.solver",
    "olp_core.kinematics.urdf",
    # motion and simulation (docs/simulation.md)
    "olp_core.motion",
    "olp_core.motion.io",
    "olp_core.motion.moves",
    "olp_core.motion.planner",
    "olp_core.motion.profiles",
    "olp_core.motion.trajectory",
    "olp_core.simulate",
    # operator edits (docs/overrides.md): the studio edits a seam, re-checks it, saves the edit
    "olp_core.overrides",  # SeamEdit, load_overrides, edited_seam, save_override: the overrides file
    "olp_core.recheck",  # recheck_seam, load_run, SeamRecheck: one seam re-verified as the planner does
    # sequencing helpers
    "olp_core.sequencing.costs",
    "olp_core.sequencing.zones",
    # this list
    "olp_core.api",
)
"""Modules of ``olp_core`` a plugin may import (names without a leading underscore)."""


def is_public_module(name: str) -> bool:
    """Whether a plugin may import the core module ``name`` (e.g. ``"olp_core.simulate"``)."""
    return name in PUBLIC_MODULES
