"""A PNG preview of the static scene with matplotlib (Agg: no display, no OpenGL).

Two views side by side: the top view (X right, Y up, in mm of {W}) and an isometric
view (azimuth −60°, elevation 30°). Plates and robot solids are drawn as triangles,
seams as coloured lines, teaching points as dots. Triangles are drawn in painter's
order (crude depth), which is enough for a report thumbnail.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from olp_core.scene.meshes import Part


def write_preview_png(path: Path, parts: Sequence[Part], seams: Sequence[tuple[np.ndarray, tuple]],
                      points_m: np.ndarray, title: str, size_px: tuple[int, int] = (1600, 800)) -> None:
    """Render ``parts`` (meshes in {W}, m), ``seams`` ((polyline (n, 3) m, rgb) pairs) and
    teaching points (shape (k, 3), m) to ``path`` as a PNG of ``size_px`` pixels."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    dpi = 100
    fig = Figure(figsize=(size_px[0] / dpi, size_px[1] / dpi), dpi=dpi)
    fig.suptitle(title)
    top = fig.add_subplot(1, 2, 1)
    iso = fig.add_subplot(1, 2, 2, projection="3d")
    all_pts = [p.mesh.vertices for p in parts] + [s for s, _ in seams] + ([points_m] if len(points_m) else [])
    pts = np.vstack(all_pts) * 1000.0 if all_pts else np.zeros((1, 3))
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    for p in parts:
        tri = p.mesh.triangles * 1000.0
        # top view: faces seen from above, drawn low to high
        order = np.argsort(tri[:, :, 2].mean(axis=1))
        top.add_collection(PolyCollection(tri[order][:, :, :2], facecolors=[p.rgb], edgecolors=[tuple(
            0.7 * c for c in p.rgb)], linewidths=0.2))
        iso.add_collection3d(Poly3DCollection(tri, facecolors=[p.rgb], edgecolors=[tuple(0.6 * c for c in p.rgb)],
                                              linewidths=0.1, alpha=1.0))
    for line, rgb in seams:
        mm = line * 1000.0
        top.plot(mm[:, 0], mm[:, 1], color=rgb, linewidth=1.5)
        iso.add_collection3d(Line3DCollection([mm], colors=[rgb], linewidths=1.5))
    if len(points_m):
        mm = points_m * 1000.0
        top.scatter(mm[:, 0], mm[:, 1], s=3, color="black", zorder=5)
        iso.scatter(mm[:, 0], mm[:, 1], mm[:, 2], s=2, color="black")
    pad = 0.05 * max(float((hi - lo)[:2].max()), 1.0)
    top.set_xlim(lo[0] - pad, hi[0] + pad)
    top.set_ylim(lo[1] - pad, hi[1] + pad)
    top.set_aspect("equal")
    top.set_xlabel("X (mm)")
    top.set_ylabel("Y (mm)")
    top.set_title("top")
    centre, half = (lo + hi) / 2.0, max(float((hi - lo).max()) / 2.0, 1.0)
    iso.set_xlim(centre[0] - half, centre[0] + half)
    iso.set_ylim(centre[1] - half, centre[1] + half)
    iso.set_zlim(centre[2] - half, centre[2] + half)
    iso.set_box_aspect((1, 1, 1))
    iso.view_init(elev=30, azim=-60)
    iso.set_xlabel("X (mm)")
    iso.set_ylabel("Y (mm)")
    iso.set_zlabel("Z (mm)")
    iso.set_title("isometric")
    fig.savefig(path, format="png", dpi=dpi, metadata={"Software": None})
