"""Options of the standard planner (mm, mm/s, % of maximum joint speed, degrees)."""

from __future__ import annotations

from pydantic import Field, model_validator

from olp_core.domain.plan import MotionSettings
from olp_core.stages import Options


class PlanOptions(Options):
    """Options of the planner (mm, mm/s, % of maximum joint speed, degrees); ``motion``: how
    motion is planned and simulated to choose each seam's gantry station and IK branch."""

    clearance_mm: float = Field(100.0, gt=0, description="height of the via points above the highest point of the "
                                "two seams, mm")
    travel_speed_pct: float = Field(30.0, gt=0, le=100, description="joint moves (home, via, approach), % of maximum")
    approach_speed_mm_s: float = Field(80.0, gt=0, description="linear moves to the touch start, weld start and "
                                       "retreat, mm/s")
    touch: bool = Field(True, description="touch-sense the plates before welding where the geometry allows")
    touch_speed_mm_s: float = Field(35.0, gt=0, description="search speed of a touch, mm/s")
    touch_distance_mm: float = Field(100.0, gt=0, description="longest search of a touch, mm")
    touch_standoff_mm: float = Field(30.0, gt=0, description="distance of the touch start from each plate, mm")
    touch_backoff_mm: float = Field(10.0, gt=0, description="back-off from the web after touching it, mm")
    touch_inset_mm: float = Field(0.0, ge=0, description="touch the plates this far inside the seam from its "
                                  "entry point (at most half the first path segment), so a search at a plate's "
                                  "end still meets the plate when the block lies a few mm off the drawing, mm")
    touch_tolerance_mm: float = Field(5.0, ge=0, description="how far the real block may lie off the drawing "
                                      "along X, Y and Z; with the block given, a touch pair is planned only where "
                                      "both searches meet the seam's plates for every such offset (other insets "
                                      "are tried, else the seam is welded untouched, with a warning), mm")
    shift_speed_mm_s: float = Field(30.0, gt=0, description="speed of the back-off move, mm/s")
    touch_axis_snap_deg: float = Field(5.0, ge=0, lt=45, description="snap a search direction to an axis within "
                                       "this angle, deg")
    weld_speed_mm_s: float = Field(6.0, gt=0, description="weld travel speed when a seam has no conditions, mm/s")
    via_corridor_mm: float = Field(300.0, ge=0, description="half width of the corridor between via points whose "
                                   "plates the via height clears (needs the block), mm")
    motion: MotionSettings = Field(default_factory=MotionSettings, description="how motion is planned and "
                                   "simulated to choose each seam's gantry station and IK branch")

    @model_validator(mode="after")
    def _reachable(self) -> "PlanOptions":
        if self.touch_standoff_mm >= self.touch_distance_mm:
            raise ValueError(f"touch_standoff_mm ({self.touch_standoff_mm}) must be below touch_distance_mm "
                             f"({self.touch_distance_mm}) or the search cannot reach the plate")
        if self.touch_backoff_mm >= self.touch_standoff_mm:
            raise ValueError(f"touch_backoff_mm ({self.touch_backoff_mm}) must be below touch_standoff_mm "
                             f"({self.touch_standoff_mm})")
        return self
