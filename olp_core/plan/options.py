"""Options of the standard planner (mm, mm/s, % of maximum joint speed, degrees)."""

from __future__ import annotations

from pydantic import Field, model_validator

from olp_core.domain.plan import MotionSettings
from olp_core.stages import Options


class TorchWindow(Options):
    """The freedoms the planner may use where a seam's nominal torch attitude collides
    (degrees, mm; :mod:`olp_core.plan.torch_variants`): roll about the wire axis, the
    welding procedure's work-angle and travel-angle windows, extra via heights."""

    roll_step_deg: float = Field(30.0, gt=0, le=180, description="roll about the torch's wire axis in steps of, deg")
    roll_limit_deg: float = Field(180.0, ge=0, le=180, description="roll at most this far either way, deg")
    work_window_deg: float = Field(15.0, ge=0, le=45, description="work angle within ± this of the nominal "
                                   "(e.g. 45° ± 15° on a fillet), deg")
    work_step_deg: float = Field(7.5, gt=0, description="work angle in steps of, deg")
    travel_window_deg: tuple[float, float] = Field((-5.0, 20.0), description="travel angle (push positive, "
                                                   "drag negative) within, deg")
    travel_step_deg: float = Field(5.0, gt=0, description="travel angle in steps of, deg")
    travel_ease_deg: list[float] = Field(default_factory=lambda: [5.0, 10.0], description="each point's own "
                                         "travel angle (e.g. the lean away from a wall at a seam end) made this "
                                         "much smaller, tried in turn, deg")
    trim_mm: list[float] = Field(default_factory=lambda: [10.0, 20.0, 40.0], description="where no attitude "
                                 "welds a seam whole, leave this much of its start, its end or both to the welders "
                                 "(the manual-welding list), tried in turn; [] never, mm")
    max_variants: int = Field(16, ge=1, le=2000, description="most attitudes tried per seam visit")
    alternatives: int = Field(3, ge=1, le=100, description="per attitude, most ways to weld the seam from one "
                              "configuration tried (gantry station rule and mode, IK branch and wrist turns)")
    max_attempts: int = Field(32, ge=1, le=10000, description="most attempts (attitude × way) per seam visit")

    @model_validator(mode="after")
    def _window(self) -> "TorchWindow":
        lo, hi = self.travel_window_deg
        if not (-45.0 <= lo <= 0.0 <= hi <= 45.0):
            raise ValueError(f"travel_window_deg ({lo}, {hi}) must hold 0 and lie within -45..45 deg")
        return self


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
    via_lifts_mm: list[float] = Field(default_factory=lambda: [300.0], description="extra heights of the via "
                                      "points tried around a visit that collides, mm")

    @model_validator(mode="after")
    def _reachable(self) -> "PlanOptions":
        if self.touch_standoff_mm >= self.touch_distance_mm:
            raise ValueError(f"touch_standoff_mm ({self.touch_standoff_mm}) must be below touch_distance_mm "
                             f"({self.touch_distance_mm}) or the search cannot reach the plate")
        if self.touch_backoff_mm >= self.touch_standoff_mm:
            raise ValueError(f"touch_backoff_mm ({self.touch_backoff_mm}) must be below touch_standoff_mm "
                             f"({self.touch_standoff_mm})")
        return self
