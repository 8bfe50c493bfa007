"""Hook implementations of olp-csm (imports stay inside the hooks)."""

from __future__ import annotations

from olp_core import hookimpl


@hookimpl
def olp_register_cad_readers(register):
    from olp_csm.reader import CsmRigReader

    register("csm-rig", CsmRigReader)


@hookimpl
def olp_register_commands(app):
    from olp_csm.commands import add_commands

    add_commands(app)
