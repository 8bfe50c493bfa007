"""Vendor-neutral robot programs and the files a writer produced.

A :class:`NeutralProgram` is what the core plans from a sequence: named points in
{W} (mm, roll-pitch-yaw in degrees) and steps that refer to them. A program writer
turns it into a vendor's language (DSME .pgm/.rpy/.rule, FANUC .LS, ...).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from olp_core.domain.block import Vec3, WeldingConditions

StepKind = Literal["home", "move_joint", "move_linear", "move_circular", "touch", "shift", "arc_on", "arc_off"]


class ProgramPoint(BaseModel):
    """A named point: position in {W} (mm) and torch orientation (roll, pitch, yaw, deg)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    name: str
    position: Vec3
    rpy_deg: Vec3
    role: Literal["via", "approach", "start", "mid", "end", "retreat"]
    seam: str | None = None


class Step(BaseModel):
    """One step of a neutral program.

    - ``home``: joint move to the robot's home configuration.
    - ``move_joint``: joint-interpolated move to ``point`` at ``speed_pct`` % of maximum.
    - ``move_linear``: linear TCP move to ``point`` at ``speed_mm_s``.
    - ``move_circular``: circular move through ``via`` to ``point`` at ``speed_mm_s``.
    - ``touch``: touch-sensing search along unit ``direction`` for at most ``distance_mm``.
    - ``shift``: relative linear move by ``offset_mm`` (x, y, z) in the base frame.
    - ``arc_on`` / ``arc_off``: welding arc on with ``conditions`` / off.

    ``seam`` names the seam a step belongs to (``None`` for travel between seams).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    kind: StepKind
    point: str | None = None
    via: str | None = None
    speed_pct: float | None = Field(default=None, gt=0, le=100)
    speed_mm_s: float | None = Field(default=None, gt=0)
    direction: Vec3 | None = None
    distance_mm: float | None = Field(default=None, gt=0)
    offset_mm: Vec3 | None = None
    conditions: WeldingConditions | None = None
    seam: str | None = None


class NeutralProgram(BaseModel):
    """The planned program of one robot: its points and steps, in execution order."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    name: str
    robot: str
    block: str
    points: list[ProgramPoint]
    steps: list[Step]

    def point(self, name: str) -> ProgramPoint:
        for p in self.points:
            if p.name == name:
                return p
        raise KeyError(name)


class WrittenProgram(BaseModel):
    """Files a writer produced for one robot, paths relative to the output folder."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    robot: str
    name: str
    files: list[str]


class ProgramSet(BaseModel):
    """The writer's artifact: the neutral programs and the files written from them."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    writer: str
    neutral: list[NeutralProgram]
    written: list[WrittenProgram]
