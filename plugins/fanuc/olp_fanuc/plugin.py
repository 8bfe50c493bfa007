"""Hook implementations of olp-fanuc (imports stay inside the hooks)."""

from __future__ import annotations

from olp_core import hookimpl


@hookimpl
def olp_register_robot_models(register):
    from olp_fanuc.robot_models import MODELS

    for name, factory in MODELS.items():
        register(name, factory)
