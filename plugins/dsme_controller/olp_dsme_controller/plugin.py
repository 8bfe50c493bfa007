"""Hook implementations of olp-dsme-controller (imports stay inside the hooks)."""

from __future__ import annotations

from olp_core import hookimpl


@hookimpl
def olp_register_program_writers(register):
    from olp_dsme_controller.writer import DsmeProgramWriter

    register("dsme", DsmeProgramWriter)


@hookimpl
def olp_register_robot_models(register):
    from olp_dsme_controller.robot_models import MODELS

    for name, factory in MODELS.items():
        register(name, factory)


@hookimpl
def olp_register_controller_links(register):
    from olp_dsme_controller.link import DsmeControllerLink

    register("dsme", DsmeControllerLink)


@hookimpl
def olp_register_commands(app):
    from olp_dsme_controller.commands import add_commands

    add_commands(app)
