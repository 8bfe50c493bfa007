"""CLI command groups contributed by the core, and the helpers plugins use: shared groups, one-line errors."""

from __future__ import annotations

import sys
from typing import NoReturn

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


def exit_with_error(exc: Exception) -> NoReturn:
    """End a command on ``exc``: one line ``error: <exc>`` on stderr, exit code
    ``exc.exit_code`` for an :class:`~olp_core.errors.OlpError` (2 for bad input), else 1."""
    from olp_core.errors import OlpError

    print(f"error: {exc}", file=sys.stderr)
    raise typer.Exit(exc.exit_code if isinstance(exc, OlpError) else 1) from None
