"""The ``usd`` scene exporter: an animated OpenUSD scene of the cell, a GLB of the
static scene and a PNG preview.

This module is imported when plugins load, so it imports nothing heavy; the work is in
:mod:`olp_core.scene.build` (numpy, pxr, pinocchio, trimesh, matplotlib).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pydantic import Field, field_validator

from olp_core.stages import Options, SceneExporter, SceneReport

if TYPE_CHECKING:
    from olp_core.stages import SceneInputs
    from olp_core.context import StageContext


class UsdSceneExporter(SceneExporter):
    """Animated USD scene (block, seams, teaching points, robots) plus GLB and PNG preview."""

    class Options(Options):
        """Options of the ``usd`` scene exporter.

        - ``usd_name``: file name of the scene in ``scene/``; ``.usdc`` (binary, for big
          programs) or ``.usda`` (text).
        - ``glb``/``png``: also write ``scene/scene.glb`` (static scene, robots at home,
          Y-up) and ``scene/preview.png`` (top and isometric views).
        - ``max_samples``: keep at most about this many samples per robot (every k-th
          sample, k = ceil(n / max_samples), plus the last); time codes stay true sample
          indices. ``None`` (default) keeps every 16 ms sample.
        - ``seam_width_mm``: drawn diameter of the seam curves; ``axis_mm``: length of the
          teaching-point axes.
        - ``torch_radius_mm``, ``tip_radius_mm``, ``tip_length_mm``: the torch capsules
          drawn on the flange (the same ones the collision check uses).
        """

        usd_name: str = "scene.usdc"
        glb: bool = True
        png: bool = True
        max_samples: int | None = Field(default=None, ge=2)
        seam_width_mm: float = Field(default=8.0, gt=0)
        axis_mm: float = Field(default=60.0, gt=0)
        torch_radius_mm: float = Field(default=12.0, gt=0)
        tip_radius_mm: float = Field(default=8.0, gt=0)
        tip_length_mm: float = Field(default=20.0, ge=0)

        @field_validator("usd_name")
        @classmethod
        def _usd_name(cls, v: str) -> str:
            if "/" in v or "\\" in v or v.startswith(".") or not v.endswith((".usda", ".usdc", ".usd")):
                raise ValueError("usd_name must be a plain file name ending in .usda, .usdc or .usd")
            return v

    def run(self, inputs: "SceneInputs", ctx: "StageContext") -> SceneReport:
        """Write the scene files through ``ctx.output_path("scene", ...)``; return them."""
        from olp_core.scene.build import export_scene

        return export_scene(inputs, ctx, self.options)
