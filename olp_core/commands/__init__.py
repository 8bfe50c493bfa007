"""CLI command groups contributed by the core, and the helper plugins use to share groups."""

from __future__ import annotations

import typer


def command_group(app: typer.Typer, name: str, help: str) -> typer.Typer:
    """The sub-app ``name`` of ``app``: the one already registered, or a new one.

    Plugins add their commands under shared groups with it (``olp controller send dsme``
    beside ``olp controller send fanuc``) without knowing which plugin came first.
    """
    for info in app.registered_groups:
        inst = info.typer_instance
        if inst is not None and (info.name or inst.info.name) == name:
            return inst
    sub = typer.Typer(name=name, help=help, no_args_is_help=True)
    app.add_typer(sub, name=name, help=help)
    return sub
