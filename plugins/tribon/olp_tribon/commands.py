"""CLI commands of olp-tribon: ``olp tribon synth`` (a stiffened panel as a .wld + .wrl pair).
Commands parse arguments and call library functions; the module top imports typer only."""

from __future__ import annotations

from pathlib import Path

import typer

from olp_core.commands import command_group


def add_commands(app: typer.Typer) -> None:
    """Add ``tribon synth`` to ``app``."""
    tribon = command_group(app, "tribon", "TRIBON welding information files: generate test blocks.")
    tribon.command("synth")(synth)


def synth(
    length_mm: float = typer.Option(6000.0, "--length-mm", help="Deck plate length along X (mm)."),
    width_mm: float = typer.Option(3000.0, "--width-mm", help="Deck plate width along Y (mm)."),
    longitudinals: int = typer.Option(4, "--longitudinals", min=1, help="Flat-bar longitudinals along X."),
    webs: int = typer.Option(3, "--webs", min=0, help="Transverse webs along Y, slotted round the longitudinals."),
    name: str = typer.Option("PANEL", "--name", help="Block name (also the files' stem)."),
    plate_t_mm: float = typer.Option(12.0, "--plate-t-mm", help="Deck plate thickness (mm)."),
    long_h_mm: float = typer.Option(200.0, "--long-h-mm", help="Longitudinal height (mm)."),
    out: Path = typer.Option(..., "-o", "--out", help="Folder to write NAME.wld and NAME.wrl into."),
) -> None:
    """Write a stiffened panel (deck plate, longitudinals, slotted webs, their fillet welds) as a
    TRIBON welding information file and its VRML geometry; print the welds' count and length."""
    from olp_tribon.synth import PanelSpec, expected_totals, write_panel

    spec = PanelSpec(name=name, length_mm=length_mm, width_mm=width_mm, longitudinals=longitudinals, webs=webs,
                     plate_t_mm=plate_t_mm, long_h_mm=long_h_mm)
    wld, wrl = write_panel(spec, out)
    t = expected_totals(spec)
    print(f"{wld}, {wrl}: {t['welds']} welds, {t['total_mm']:.1f} mm of weld")
