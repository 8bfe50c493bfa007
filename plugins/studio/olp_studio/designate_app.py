"""The designation screen in viser: the camera image as a clickable plane, seen square on; a
click adds a target (or a polygon vertex) at the clicked pixel; markers show what was clicked;
Undo and Save. The logic lives in :mod:`olp_studio.designate`; this module only wires it.

GUI (labels the end-to-end tests use): dropdown "Click adds" (``target`` / ``polygon``), text
"Next label", markdown readout starting "**Clicks**", buttons "Undo" and "Save", markdown
status line starting "**File**".
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from olp_studio.designate import DesignationSession, ImagePlane

TARGET_RGB = (230, 40, 40)
POLYGON_RGB = (40, 210, 90)


def read_image_rgb(path: str | Path) -> np.ndarray:
    """The image at ``path`` as an (h, w, 3) uint8 array (any format Pillow reads)."""
    from PIL import Image

    with Image.open(path) as img:
        return np.asarray(img.convert("RGB"), dtype=np.uint8)


def clicks_markdown(session: DesignationSession) -> str:
    """The readout: how many targets and polygon vertices, and the last few clicks in pixels."""
    lines = [f"**Clicks** camera {session.camera}: {len(session.targets())} targets, "
             f"{len(session.polygon())} polygon vertices"]
    for c in session.clicks[-6:]:
        lines.append(f"- {c.kind} {c.label}: u {c.u_px:.1f} px, v {c.v_px:.1f} px")
    return "\n".join(lines)


@dataclass
class DesignateScreen:
    """The handles of one designation screen (the tests and the CLI read them)."""

    session: DesignationSession
    plane: ImagePlane
    out_path: Path
    image: object
    mode: object
    label: object
    readout: object
    status: object
    undo: object
    save: object


def build_designate_screen(server, image_rgb: np.ndarray, session: DesignationSession,
                           out_path: str | Path) -> DesignateScreen:
    """Put the image, its click handler and the designation GUI on ``server`` (a ViserServer)."""
    h, w = image_rgb.shape[:2]
    plane = ImagePlane(width_px=w, height_px=h, render_width=1.0)
    lock = threading.Lock()
    server.scene.set_up_direction("-y")
    server.scene.world_axes.visible = False
    cam = plane.viewing_camera()
    server.initial_camera.position = cam["position"]
    server.initial_camera.look_at = cam["look_at"]
    server.initial_camera.up = cam["up"]
    server.initial_camera.fov = cam["fov"]
    image = server.scene.add_image("/designate/image", image_rgb, plane.render_width, plane.render_height,
                                   format="png", position=plane.position, wxyz=plane.wxyz,
                                   cast_shadow=False, receive_shadow=False)
    mode = server.gui.add_dropdown("Click adds", ("target", "polygon"), initial_value="target")
    label = server.gui.add_text("Next label", session.next_label())
    readout = server.gui.add_markdown(clicks_markdown(session))
    undo = server.gui.add_button("Undo")
    save = server.gui.add_button("Save")
    status = server.gui.add_markdown(f"**File** {Path(out_path).name}: not saved")
    screen = DesignateScreen(session, plane, Path(out_path), image, mode, label, readout, status, undo, save)

    def redraw() -> None:
        readout.content = clicks_markdown(session)
        label.value = session.next_label()
        lift = np.asarray(plane.viewing_camera()["position"]) - np.asarray(plane.position)
        lift = 0.002 * lift / np.linalg.norm(lift)  # markers just in front of the image
        for kind, rgb in (("target", TARGET_RGB), ("polygon", POLYGON_RGB)):
            pts = [plane.point_from_pixel(c.u_px, c.v_px) + lift for c in session.clicks if c.kind == kind]
            name = f"/designate/{kind}s"
            if not pts:
                server.scene.remove_by_name(name)
                continue
            server.scene.add_point_cloud(name, np.array(pts, np.float32), rgb, point_size=0.012,
                                         point_shape="circle")
        poly = [plane.point_from_pixel(c.u_px, c.v_px) + lift for c in session.polygon()]
        if len(poly) >= 2:
            seg = np.array([[poly[i], poly[(i + 1) % len(poly)]] for i in range(len(poly))], np.float32)
            server.scene.add_line_segments("/designate/polygon_edges", seg, POLYGON_RGB, thickness=3.0,
                                           thickness_units="screen")
        else:
            server.scene.remove_by_name("/designate/polygon_edges")

    @image.on_click
    def _(event) -> None:
        uv = plane.pixel_from_ray(event.ray_origin, event.ray_direction)
        if uv is None:
            return
        with lock:
            try:
                session.add(mode.value, uv[0], uv[1], label=label.value if mode.value == "target" else None)
            except ValueError as exc:
                status.content = f"**File** {screen.out_path.name}: {exc}"
                return
            redraw()

    @undo.on_click
    def _(_event) -> None:
        with lock:
            session.undo()
            redraw()

    @save.on_click
    def _(_event) -> None:
        with lock:
            try:
                session.save(screen.out_path)
            except (ValueError, OSError) as exc:
                status.content = f"**File** {screen.out_path.name}: not saved: {exc}"
                return
            status.content = (f"**File** {screen.out_path.name}: saved {len(session.targets())} targets, "
                              f"{len(session.polygon())} polygon vertices")

    return screen
