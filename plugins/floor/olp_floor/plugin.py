"""Hook implementations of olp-floor (imports stay inside the hooks)."""

from __future__ import annotations

from olp_core import hookimpl


@hookimpl
def olp_register_arrangers(register):
    from olp_floor.arranger import PackerArranger

    register("packer", PackerArranger)
