"""``olp studio designate IMAGE -o clicks.csv [--port N]``: serve the designation screen for one
camera image until Ctrl-C; its Save button writes the CSM designation file.

The camera number written into the file comes from the image's name: ``cameraN.png`` (what the
CSM reader and ``olp csm designate --images`` write) is camera N, any other image camera 1.
"""

from __future__ import annotations

import re
from pathlib import Path


def camera_of_image(path: Path) -> int:
    """The 1-based camera number of a ``cameraN.*`` image, else 1."""
    m = re.fullmatch(r"camera(\d+)", path.stem, flags=re.IGNORECASE)
    return max(1, int(m.group(1))) if m else 1


def load_image(path: Path):
    """The image as an RGB array; a missing or unreadable file raises UserInputError (one line)."""
    from olp_core.errors import UserInputError

    from olp_studio.designate_app import read_image_rgb

    if not path.is_file():
        raise UserInputError(f"{path}: no such image file")
    try:
        return read_image_rgb(path)
    except Exception as exc:  # Pillow raises several kinds for a file that is not an image
        raise UserInputError(f"{path}: not an image Pillow can read ({type(exc).__name__}: {exc})") from None


def designate(image: str | None, out: Path | None, host: str, port: int) -> None:
    """Serve the designation screen of ``image`` until Ctrl-C (SIGINT)."""
    import time

    import typer
    import viser

    from olp_core.errors import UserInputError

    from olp_studio.designate import DesignationSession
    from olp_studio.designate_app import build_designate_screen

    if image is None or out is None:
        raise UserInputError("olp studio designate: expected `olp studio designate IMAGE -o clicks.csv`")
    path = Path(image)
    rgb = load_image(path)
    if not out.parent.is_dir():
        raise UserInputError(f"{out}: the folder {out.parent} does not exist")
    h, w = rgb.shape[:2]
    session = DesignationSession(width_px=w, height_px=h, camera=camera_of_image(path))
    server = viser.ViserServer(host=host, port=port, verbose=False)
    try:
        build_designate_screen(server, rgb, session, out)
        typer.echo(f"olp studio designate: {path} ({w} x {h} px, camera {session.camera}) on "
                   f"http://{host}:{server.get_port()}; Save writes {out} (Ctrl-C stops it)")
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
