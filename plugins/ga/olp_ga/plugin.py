"""Hook implementations of olp-ga (imports stay inside the hooks)."""

from __future__ import annotations

from olp_core import hookimpl


@hookimpl
def olp_register_sequencers(register):
    from olp_ga.sequencers import SEQUENCERS

    for name, cls in SEQUENCERS.items():
        register(name, cls)


@hookimpl
def olp_register_commands(app):
    from olp_ga.cli import add_commands

    add_commands(app)
