"""PNG images of what each camera of the rig sees (Pillow): the panel's outline, seed 2's
dots, the laser spots the camera sees and, on the polygon's camera, the operator's polygon.
Drawn from the true (noise-free) projections; same rig, same bytes."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def camera_image_png(rig, camera: int, path: Path, polygon_px=None) -> None:
    """Write camera ``camera``'s (0-based) view as a PNG file at ``path``."""
    from PIL import Image, ImageDraw

    cam = rig.cameras[camera]
    w, h = cam.size_px
    img = Image.new("RGB", (w, h), (40, 40, 44))
    draw = ImageDraw.Draw(img)
    outline, _ = cam.project(rig.panel.outline(0.0, per_edge=24))
    draw.polygon([(float(u), float(v)) for u, v in outline], fill=(190, 170, 140), outline=(230, 230, 230))
    _, dots, _ = rig.dots()
    uv, seen = cam.project(dots)
    scale = cam.focal_px / np.linalg.norm(np.asarray(cam.position_mm) - dots.mean(axis=0))
    r = max(1.0, 0.5 * rig.sheet.diameter_mm * scale)
    for (u, v), s in zip(uv, seen):
        if s:
            draw.ellipse([u - r, v - r, u + r, v + r], fill=(10, 10, 10))
    _, spots, _ = rig.laser_spots()
    suv, sseen = cam.project(spots)
    sseen &= ~rig.occluded(cam, spots)
    for (u, v), s in zip(suv, sseen):
        if s:
            draw.ellipse([u - 1.5, v - 1.5, u + 1.5, v + 1.5], fill=(255, 40, 40))
    if polygon_px is not None and len(polygon_px) >= 3:
        pts = [(float(u), float(v)) for u, v in polygon_px]
        draw.line(pts + [pts[0]], fill=(60, 220, 90), width=1)
    draw.text((6, 4), cam.name, fill=(255, 255, 255))
    img.save(path, format="PNG")
