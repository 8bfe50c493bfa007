"""``olp csm designate``: write the designation file of the rig's 130 dots (clicked on one
camera) and, with ``--images``, the PNG of each camera's view."""

from __future__ import annotations

from pathlib import Path

import typer


def designate(out: Path = typer.Argument(..., help="designation CSV to write"),
              seed: int = typer.Option(2, help="rig seed"),
              surface: str = typer.Option("plane", help="plane or curved"),
              cameras: int = typer.Option(3, help="2 or 3 cameras"),
              noise_px: float = typer.Option(0.3, help="click noise, px (1 sigma)"),
              camera: int = typer.Option(1, help="the camera clicked on, 1-based"),
              images: Path | None = typer.Option(None, help="folder for cameraN.png")) -> None:
    """The 130 dot centres of seed 2's sheet as clicked on one camera, and the polygon."""
    from olp_core.commands import exit_with_error
    from olp_core.errors import UserInputError

    from olp_csm.clicks import dot_designation_text
    from olp_csm.rig import RigSpec, build_rig

    try:
        if not 1 <= camera <= cameras:
            raise UserInputError(f"--camera must be 1..{cameras}, not {camera}")
        try:
            rig = build_rig(RigSpec(seed=seed, surface=surface, cameras=cameras, noise_px=noise_px))
        except ValueError as exc:
            raise UserInputError(str(exc)) from None
        out.write_text(dot_designation_text(rig, camera - 1), encoding="utf-8")
        if images is not None:
            from olp_csm.images import camera_image_png

            images.mkdir(parents=True, exist_ok=True)
            for j in range(cameras):
                camera_image_png(rig, j, images / f"camera{j + 1}.png",
                                 rig.operator_polygon(camera - 1) if j == camera - 1 else None)
    except UserInputError as exc:
        exit_with_error(exc)
    typer.echo(str(out))


def add_commands(app) -> None:
    from olp_core.commands import command_group

    csm = command_group(app, "csm", "camera-space manipulation on the simulated rig (seed 2)")
    csm.command("designate")(designate)
