"""The ``simple-geometry`` classifier: seed 1 §4.1–4.2 (Kim, Hong, Han 2005).

Each weld of the block becomes one :class:`~olp_core.domain.Seam` (file order) with

- its simple-geometry class (hole, scallop, horizontal curve, vertical line,
  horizontal line; rules in ``docs/classification.md``);
- its torch case (eqs. 1–9 on the weld's vertex chain; case 3 seams stay in the set
  with the note ``"case 3: indeterminate, not weldable by the robot"``);
- teaching points in {W} through the block placement ``^W T_O`` (eqs. 10, 13).

This module is imported when plugins register: numpy and the geometry modules are
imported inside :meth:`SimpleGeometryClassifier.classify`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from typing import Literal

from pydantic import Field, model_validator

from olp_core.stages import GeometryClassifier, Options

if TYPE_CHECKING:
    from olp_core.stages import ClassifyInputs
    from olp_core.context import StageContext
    from olp_core.domain import SeamSet

CASE3_NOTE = "case 3: indeterminate, not weldable by the robot"
"""The note a case-3 seam carries; the writer skips such seams with a warning."""

_VERTICAL_CODES = ["V", "VU", "VD", "3F", "3G", "PF", "PG"]
_HORIZONTAL_CODES = ["H", "F", "O", "OH", "1F", "2F", "4F", "1G", "2G", "4G", "PA", "PB", "PC", "PD", "PE"]


class SimpleGeometryOptions(Options):
    """Options of the ``simple-geometry`` classifier."""

    clearance_mm: float = Field(
        default=100.0, ge=0.0,
        description="approach/retreat offset back along the torch axis from the seam's start/end, mm")
    thin_mm: float = Field(
        default=20.0, gt=0.0, description="plate-thickness limit of seed 1's torch cases (eqs. 8-9), mm")
    long_mm: float = Field(
        default=200.0, gt=0.0, description="minimum weldable length of seed 1's torch cases, mm")
    vertical_deg: float = Field(
        default=30.0, ge=0.0, le=90.0,
        description="largest angle from vertical (Z) of a vertical line, degrees")
    horizontal_deg: float = Field(
        default=30.0, ge=0.0, le=90.0,
        description="largest angle from the horizontal plane of a horizontal line (and of a leg on the plate), "
                    "degrees; lines in between are classified by their position code")
    scallop_max_radius_mm: float = Field(
        default=60.0, gt=0.0, description="largest arc radius of a scallop, mm")
    scallop_max_wrap_mm: float = Field(
        default=50.0, ge=0.0, description="longest straight wrap segment of a scallop, mm")
    join_tol_mm: float = Field(
        default=1.0, gt=0.0,
        description="largest gap between points that still join (segments of a weld, neighbouring welds, "
                    "closed paths), mm")
    corner_min_deg: float = Field(
        default=10.0, ge=0.0, le=180.0,
        description="smallest turn between two straight legs for seed 1's torch cases to apply, degrees")
    torch_from_cases: bool = Field(
        default=True,
        description="use the eq. 8/9 torch direction at case 1/2 corners (false: keep the CAD torch vector)")
    length_tol_mm: float = Field(
        default=1.0, ge=0.0,
        description="a declared weld length differing from the geometry by more than this gets a note, mm")
    torch_roll: Literal["work_plane", "travel"] = Field(
        default="work_plane",
        description="tool x axis: 'work_plane' = down, normal to the torch (the gooseneck's bend in the torch's "
                    "vertical plane, flange above the torch axis); 'travel' = along the travel direction")
    travel_angle_deg: float = Field(
        default=10.0, ge=-30.0, le=30.0,
        description="torch tilt along the travel on lines and curves (push > 0, drag < 0), degrees")
    wall_angle_deg: float = Field(
        default=25.0, ge=0.0, le=45.0,
        description="at a seam end with a plate right beyond it, the torch leans away from it by this angle, "
                    "degrees (0: no wall rule)")
    wall_probe_mm: float = Field(
        default=50.0, gt=5.0, description="how far beyond a seam end a plate counts as a wall, mm")
    open_side_check: bool = Field(
        default=True, description="drop an eq. 8/9 torch whose horizontal part points the other way than the "
                                  "carried CAD torch (into the plate from its closed side)")
    split_at_zones: bool = Field(
        default=True, description="split a straight seam that crosses the border between two robots' zones "
                                  "there, into two passes each welded by its zone's robot (ids <id>/1, <id>/2)")
    scallop_torch: bool = Field(
        default=True, description="scallops get one downward torch per arc (false: carry the CAD torch)")
    vertical_codes: list[str] = Field(
        default_factory=lambda: list(_VERTICAL_CODES), description="position codes meaning a vertical weld")
    horizontal_codes: list[str] = Field(
        default_factory=lambda: list(_HORIZONTAL_CODES),
        description="position codes meaning a flat, horizontal or overhead weld")

    @model_validator(mode="after")
    def _consistent(self) -> "SimpleGeometryOptions":
        if not self.thin_mm < self.long_mm:
            raise ValueError(f"thin_mm ({self.thin_mm}) must be smaller than long_mm ({self.long_mm})")
        if self.vertical_deg + self.horizontal_deg > 90.0:
            raise ValueError(
                f"vertical_deg + horizontal_deg ({self.vertical_deg} + {self.horizontal_deg}) must not exceed 90")
        both = sorted({c.upper() for c in self.vertical_codes} & {c.upper() for c in self.horizontal_codes})
        if both:
            raise ValueError(f"position codes listed as both vertical and horizontal: {', '.join(both)}")
        return self


class SimpleGeometryClassifier(GeometryClassifier):
    """Seed 1 simple geometries, torch cases (eqs. 1-10) and teaching points in {W}."""

    Options = SimpleGeometryOptions

    def run(self, inputs: "ClassifyInputs", ctx: "StageContext") -> "SeamSet":
        """One seam per weld, in file order.

        Parameters
        ----------
        inputs : olp_core.stages.ClassifyInputs
            ``inputs.block``: welds in {O}, mm.
        ctx : olp_core.context.StageContext
            ``ctx.cell.placement`` gives ``^W T_O`` (eq. 13).

        Returns
        -------
        olp_core.domain.SeamSet
            Teaching points in {W}, mm and degrees.

        Raises
        ------
        olp_core.errors.CadFileError
            A weld that cannot be a path (zero-length or unjoined segments, collinear
            arc points, zero torch vector, an id repeated within a joint).
        """
        from olp_core.classify._build import seams_from_block

        out = seams_from_block(inputs.block, ctx.cell.placement, self.options, classifier="simple-geometry")
        if self.options.split_at_zones:
            from olp_core.classify.zone_split import split_at_zone_borders

            out = out.model_copy(update={"seams": split_at_zone_borders(out.seams, ctx.cell)})
        return out
