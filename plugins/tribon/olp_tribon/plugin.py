"""Hook implementations of olp-tribon (imports stay inside the hooks)."""

from __future__ import annotations

from olp_core import hookimpl


@hookimpl
def olp_register_cad_readers(register):
    from olp_tribon.reader import TribonReader

    register("tribon", TribonReader)


@hookimpl
def olp_register_commands(app):
    from olp_tribon.commands import add_commands

    add_commands(app)
