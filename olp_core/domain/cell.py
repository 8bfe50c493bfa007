"""The robot cell of a job: gantry, robots, their zones and the block's placement.

Lengths in mm, angles in degrees. The world frame {W} is the yard floor frame; the
gantry runs along X.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class Placement(_Model):
    """The block's object frame {O} in {W}: translation in mm, rotation about Z in degrees
    (seed 1 eq. 13). Comes from the block arrangement; ``markers`` may refine it."""

    x_mm: float = 0.0
    y_mm: float = 0.0
    z_mm: float = 0.0
    rz_deg: float = 0.0


class Zone(_Model):
    """A robot's working zone along the gantry's X axis, mm in {W}."""

    x_min_mm: float
    x_max_mm: float

    @model_validator(mode="after")
    def _ordered(self) -> "Zone":
        if not self.x_max_mm > self.x_min_mm:
            raise ValueError(f"zone x_max_mm ({self.x_max_mm}) must be greater than x_min_mm ({self.x_min_mm})")
        return self

    def contains(self, x_mm: float) -> bool:
        return self.x_min_mm <= x_mm <= self.x_max_mm


class Gantry(_Model):
    """A four-axis gantry (X, Y, Z travel and rotation about Z) carrying robots.

    ``span_x_mm``/``span_y_mm``/``span_z_mm`` are the axis ranges in {W}; ``rotation_deg``
    is the range of the rotary axis. The gantry's kinematics come from each robot's model
    (e.g. ``dsme_gantry_robot``, ``fanuc_m6ib_gantry``), so the gantry itself has no model.
    """

    span_x_mm: tuple[float, float] = (0.0, 20000.0)
    span_y_mm: tuple[float, float] = (-4000.0, 4000.0)
    span_z_mm: tuple[float, float] = (1500.0, 3500.0)
    rotation_deg: tuple[float, float] = (-180.0, 180.0)
    speed_mm_s: float = Field(default=500.0, gt=0, description="travel speed of the linear axes")

    @model_validator(mode="after")
    def _ranges(self) -> "Gantry":
        for name in ("span_x_mm", "span_y_mm", "span_z_mm", "rotation_deg"):
            lo, hi = getattr(self, name)
            if not hi > lo:
                raise ValueError(f"{name} [{lo}, {hi}]: expected [min, max] with max greater than min")
        return self


class RobotMount(_Model):
    """One robot of the cell: its name, its registered model, where it sits.

    A robot on a gantry has ``gantry: true`` and a ``zone``; a floor robot gives its
    base pose ``base`` = (x_mm, y_mm, z_mm, rz_deg) in {W}.
    """

    name: str = Field(pattern=r"^[A-Za-z][A-Za-z0-9_-]{0,31}$")
    model: str
    gantry: bool = False
    zone: Zone | None = None
    base: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    home_deg: list[float] | None = None


class KeepOut(_Model):
    """A rectangle of the floor no block may cover (a pillar, a walkway), mm in the floor
    frame, with a ``label`` the messages name."""

    label: str = Field(min_length=1, max_length=64)
    x_mm: tuple[float, float]
    y_mm: tuple[float, float]

    @model_validator(mode="after")
    def _ordered(self) -> "KeepOut":
        for name in ("x_mm", "y_mm"):
            lo, hi = getattr(self, name)
            if not hi > lo:
                raise ValueError(f"keep-out {self.label!r} {name} [{lo}, {hi}]: expected [min, max] with max "
                                 "greater than min")
        return self


class Floor(_Model):
    """The work floor the blocks of a job lie on: its ``x_mm`` and ``y_mm`` ranges in the
    floor frame (the frame the job's block placements are given in; ``cell.placement``
    maps it into {W}) and the ``keep_out`` rectangles, mm."""

    x_mm: tuple[float, float]
    y_mm: tuple[float, float]
    keep_out: list[KeepOut] = Field(default_factory=list)

    @model_validator(mode="after")
    def _ranges(self) -> "Floor":
        for name in ("x_mm", "y_mm"):
            lo, hi = getattr(self, name)
            if not hi > lo:
                raise ValueError(f"floor {name} [{lo}, {hi}]: expected [min, max] with max greater than min")
        labels = [k.label for k in self.keep_out]
        dup = sorted({n for n in labels if labels.count(n) > 1})
        if dup:
            raise ValueError(f"keep-out labels must be unique, repeated: {', '.join(dup)}")
        return self


class Vision(_Model):
    """The gantry's vision sensor that finds each block's markers (seed 1 §5.1):
    ``offset_mm`` its offset from the robot base along x (eq. 11: 300 mm) and
    ``tolerance_mm`` the largest residual a marker may have after the rigid fit before its
    block is left off the floor."""

    offset_mm: float = 300.0
    tolerance_mm: float = Field(default=1.0, gt=0)


class Cell(_Model):
    """The cell: a gantry (optional), one or more robots, the block placement, and for jobs
    of several blocks the ``floor`` they lie on and the ``vision`` sensor that measures
    them."""

    gantry: Gantry | None = None
    robots: list[RobotMount] = Field(min_length=1)
    placement: Placement = Field(default_factory=Placement)
    floor: Floor | None = None
    vision: Vision = Field(default_factory=Vision)

    @model_validator(mode="after")
    def _check(self) -> "Cell":
        names = [r.name for r in self.robots]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"robot names must be unique, repeated: {', '.join(dup)}")
        zoned = [r for r in self.robots if r.gantry]
        if zoned and self.gantry is None:
            raise ValueError("robots with gantry: true need a 'gantry' section")
        zones = sorted((r.zone.x_min_mm, r.zone.x_max_mm, r.name) for r in zoned if r.zone)
        for (a0, a1, an), (b0, b1, bn) in zip(zones, zones[1:]):
            if b0 < a1:
                raise ValueError(f"zones of {an} and {bn} overlap ({a0}..{a1} and {b0}..{b1} mm)")
        if self.gantry is not None:
            lo, hi = self.gantry.span_x_mm
            for r in zoned:
                if r.zone and (r.zone.x_min_mm < lo or r.zone.x_max_mm > hi):
                    raise ValueError(f"zone of {r.name} lies beyond the gantry span {lo}..{hi} mm")
        return self

    def robot(self, name: str) -> RobotMount:
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(name)
