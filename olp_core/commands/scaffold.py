"""``olp new-plugin NAME [--dest DIR]``: write a plugin skeleton (see :mod:`olp_core.scaffold`)."""

from __future__ import annotations

from pathlib import Path

import typer

from olp_core.commands import exit_with_error


def add_commands(app: typer.Typer) -> None:
    """Add ``new-plugin`` to the root app."""
    app.command("new-plugin")(new_plugin)


def new_plugin(
    name: str = typer.Argument(..., help="plugin name: lower-case letters, digits and '_' (package olp_<name>)"),
    dest: Path = typer.Option(Path("."), "--dest", help="folder to create olp-<name>/ in"),
) -> None:
    """Write a minimal plugin (pyproject with the entry point, hooks, a writer, a link, a test)."""
    from olp_core.errors import OlpError
    from olp_core.scaffold import write_plugin_skeleton

    try:
        files = write_plugin_skeleton(name, dest)
    except OlpError as exc:
        exit_with_error(exc)
    root = files[0].parent
    for f in files:
        print(f.relative_to(root.parent))
    print(f"next: pip install -e {root}  then  olp plugins")
