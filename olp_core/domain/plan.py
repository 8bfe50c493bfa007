"""The plan: per robot, the neutral program and how each seam visit is carried out.

The ``plan`` stage turns the sequence into one :class:`~olp_core.domain.NeutralProgram`
per robot (every step), and decides for every seam visit what the steps leave open: the
gantry mode and station, and the arm's configuration (IK branch and wrist turns) at the
approach point that carries the whole seam. The ``check`` stage verifies exactly this plan,
the ``write`` stage writes its programs; nothing plans twice.

Units: mm and degrees; joint values in the controller convention (mm for the gantry's
linear axes, degrees for the rotary ones).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from olp_core.domain.program import NeutralProgram

GantryMode = Literal["hold", "track", "floor", "fallback", "unreachable"]
"""How a seam is welded: ``hold`` — the gantry stands at ``station`` while the arm welds;
``track`` — the gantry follows the TCP at the heading ``heading_deg``; ``floor`` — a robot
without a gantry; ``fallback`` — no configuration welds the whole seam (its moves are
simulated joint-interpolated where the Cartesian ones fail, and it is reported);
``unreachable`` — not even the approach point is reachable."""


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class GantryStation(_Frozen):
    """Where a gantry stands: its linear axes (mm) and its heading (deg) in {W}."""

    x_mm: float
    y_mm: float
    z_mm: float
    heading_deg: float


class StationRule(_Frozen):
    """The gantry station rule a seam was planned with: the mount ``standoff_mm`` behind
    and ``height_mm`` above the seam (:mod:`olp_core.kinematics.gantry`)."""

    standoff_mm: float
    height_mm: float


class SkippedSeam(_Frozen):
    """A seam of the sequence the plan leaves out of the robot programs (or welds
    without touch sensing), and why."""

    seam: str
    robot: str
    reason: str


class SeamPlan(_Frozen):
    """How one seam visit is carried out.

    ``approach_joints`` is the configuration at the approach point (controller
    convention: mm for the gantry's linear axes, degrees for the rotary ones): the IK
    branch and the wrist turns that carry the whole seam; with the gantry ``station``
    (``hold``) or ``heading_deg`` (``track``) and the station ``rule`` it fixes every move
    of the seam. ``touch``: the visit touch-senses its plates. ``issues`` are the
    planning problems of a ``fallback``/``unreachable`` seam (``point: reason``)."""

    seam: str
    reversed: bool = False
    mode: GantryMode
    rule: StationRule | None = None
    station: GantryStation | None = None
    heading_deg: float | None = None
    approach_joints: list[float] = Field(default_factory=list)
    touch: bool = False
    candidates_tried: int = 0
    issues: list[str] = Field(default_factory=list)
    attitude: str | None = None
    """The torch attitude and via height the visit was planned with, relative to the
    classifier's (``nominal``, ``roll +60°, work -10°``, ``via +300 mm``); None when the
    plan was not verified for collisions."""
    attempts: int = 0
    """How many attitudes were tried before this one passed (0: not verified)."""
    trim_mm: tuple[float, float] = (0.0, 0.0)
    """The seam's first and last mm (in its forward direction, whatever way the visit
    runs) the program does not weld: no torch attitude reaches them with the tool's
    clearances (e.g. the corner where the seam runs into a wall). They go on the
    manual-welding list."""
    trim_reason: str | None = None
    """Why the seam could not be welded whole (its nominal attempt's first problem)."""
    alternative: int = Field(1, ge=1)
    """Which of the simulator's ways to weld the seam from one configuration this is, in
    its order (:meth:`~olp_core.simulate.ProgramSimulator.seam_alternatives`: station
    rules, ``hold`` before ``track``, IK candidates nearest the arriving configuration
    first); 1, the first, is what a controller choosing by the same rule takes. A writer
    whose language carries a configuration writes it (the DSME ``.rpy`` flag of the
    seam's approach point)."""


class RobotPlan(_Frozen):
    """One robot's plan: its program and its seam visits in program order."""

    robot: str
    program: NeutralProgram
    seams: list[SeamPlan] = Field(default_factory=list)


class MotionSettings(_Frozen):
    """How motion is planned and simulated (the plan stage records the settings it
    planned with; the check stage verifies with the same ones).

    - ``accel_mm_s2``: TCP acceleration of linear moves, mm/s²;
    - ``path_step_mm``: IK grid spacing along linear and circular moves, mm;
    - ``singular_below``: singularity measure below which a pose counts as singular;
    - ``gantry_standoff_mm`` / ``gantry_height_mm``: the default station rule, mm;
    - ``gantry_stations_mm``: (standoff, height) rules tried per seam before the default;
    - ``gantry_zone_margin_mm``: the gantry's X kept this far inside the robot's zone, mm;
    - ``home_at_end``: the program ends at home;
    - ``gantry_touch_aligned``: a seam with a horizontal touch search is first tried with the
      gantry turned so the search runs along the arm's X or Y axis (``azimuth + k·90°``
      nearest the station rule's heading), then at the rule's heading.
    """

    accel_mm_s2: float = Field(2000.0, gt=0, description="TCP acceleration of linear moves, mm/s²")
    path_step_mm: float = Field(2.0, gt=0, description="IK grid spacing along linear/circular moves, mm")
    singular_below: float = Field(0.01, ge=0, description="singularity measure threshold (docs/robots.md)")
    gantry_standoff_mm: float = Field(1000.0, description="gantry station: mount behind the TCP, mm")
    gantry_height_mm: float = Field(1500.0, description="gantry station: mount above the TCP, mm")
    gantry_stations_mm: list[tuple[float, float]] = Field(
        default_factory=lambda: [(500.0, 1900.0), (700.0, 1700.0)],
        description="(standoff, height) of the gantry station tried per seam before the default one, mm: "
                    "close behind and high above the seam first, so the elbow stays above the plates")
    gantry_zone_margin_mm: float = Field(450.0, ge=0, description="keep the gantry's X this far inside the "
                                         "robot's zone (half the bridge/carriage width along X), mm")
    home_at_end: bool = Field(True, description="end every program at home")
    gantry_touch_aligned: bool = Field(
        False, description="gantry robots: a seam with a horizontal touch search is first tried at the heading "
        "(search azimuth + k·90°) that puts the search along an axis of the arm's frame, for controllers that "
        "search along their frame's axes")


class LibraryUse(_Frozen):
    """What the program library (:mod:`olp_core.plan.library`) did for one block of a plan.

    ``reuse``: ``exact`` (the seams equal a stored block's up to a rigid motion: every
    seam's stored attitude tried first), ``variable form`` (same seam topology, other
    sizes: the stored attitudes tried first on the matched seams) or ``new``;
    ``hinted``: seams given a stored attitude; ``kept_first``: of those, kept at the
    first simulated attempt; ``left_from_library``: seams left to the welders without a
    search (the same block at the same place, cell and options); ``plan_s``: the plan
    stage's seconds for this block now, ``stored_plan_s`` the stored block's when it was
    searched, ``saved_s`` their difference (s); ``stored``: this plan was added to the library."""

    block: str
    reuse: Literal["exact", "variable form", "new"]
    stored_block: str | None = None
    stored_id: int | None = None
    seams: int = 0
    hinted: int = 0
    kept_first: int = 0
    left_from_library: int = 0
    plan_s: float = 0.0
    stored_plan_s: float | None = None
    saved_s: float | None = None
    stored: bool = False


class Plan(_Frozen):
    """The plan stage's artifact.

    ``robots``: per robot with seams to weld, its program and seam visits (the cell's
    robot order); ``skipped``: seams left out of every program (seed 1's case 3);
    ``untouched``: seams welded without touch sensing; ``motion``: the settings the
    plan was made with."""

    planner: str
    block: str
    robots: list[RobotPlan]
    skipped: list[SkippedSeam] = Field(default_factory=list)
    untouched: list[SkippedSeam] = Field(default_factory=list)
    motion: MotionSettings = Field(default_factory=MotionSettings)
    library: list[LibraryUse] | None = Field(None, exclude_if=lambda v: v is None)
    """Per block what the program library did (only with the planner's ``library`` option)."""

    @property
    def programs(self) -> list[NeutralProgram]:
        """The robots' programs, in the plan's robot order."""
        return [r.program for r in self.robots]

    def for_robot(self, name: str) -> RobotPlan:
        for r in self.robots:
            if r.robot == name:
                return r
        raise KeyError(name)
