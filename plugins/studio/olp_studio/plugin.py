"""Hook implementations of olp-studio (imports stay inside the hooks: `olp --help` stays fast)."""

from __future__ import annotations

from olp_core import hookimpl


@hookimpl
def olp_register_commands(app):
    from olp_studio.commands import add_commands

    add_commands(app)
