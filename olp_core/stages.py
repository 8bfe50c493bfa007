"""Stage interfaces. Every implementation derives from one of these base classes and
carries a nested pydantic ``Options`` model (``extra="forbid"``) validated from the
job's ``options`` before anything runs.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

from pydantic import BaseModel, ConfigDict, Field

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.domain import Block, NeutralProgram, ProgramSet, SeamSet, Sequence


class Options(BaseModel):
    """Base of every implementation's options: unknown keys are errors, and so are
    numbers that are not finite (NaN, infinity)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class Implementation(ABC):  # noqa: B024 - common base of the stage ABCs; the abstract methods live in the subclasses
    """Common base: holds validated options."""

    Options: ClassVar[type[Options]] = Options
    summary_line: ClassVar[str] = ""
    """One line shown by ``olp stages``; defaults to the first docstring line."""

    def __init__(self, options: Options | None = None) -> None:
        self.options = options if options is not None else self.Options()

    @classmethod
    def describe(cls) -> str:
        if cls.summary_line:
            return cls.summary_line
        doc = (cls.__doc__ or "").strip().splitlines()
        return doc[0] if doc else ""


class CadReader(Implementation):
    """Reads one CAD file into a :class:`~olp_core.domain.Block` ({O}, mm)."""

    @classmethod
    def sniff(cls, head: bytes) -> bool:
        """True when ``head`` (the first 4 KiB of a file) looks like this reader's format."""
        return False

    @abstractmethod
    def read(self, path: Path, ctx: "StageContext | None" = None) -> "Block": ...


class GeometryClassifier(Implementation):
    """Classifies a block's welds into seams with teaching points."""

    @abstractmethod
    def classify(self, block: "Block", ctx: "StageContext") -> "SeamSet": ...


class Sequencer(Implementation):
    """Orders seams per robot and picks each seam's direction."""

    @abstractmethod
    def sequence(self, seams: "SeamSet", ctx: "StageContext") -> "Sequence": ...


class Checker(Implementation):
    """Checks reachability, collisions and motion time of the sequenced seams."""

    @abstractmethod
    def check(self, ctx: "StageContext") -> "CheckReport": ...


class ProgramWriter(Implementation):
    """Writes vendor programs from neutral programs."""

    @abstractmethod
    def write(self, programs: list["NeutralProgram"], ctx: "StageContext") -> "ProgramSet": ...


class ControllerLink(Implementation):
    """Transfers written programs to a controller and, where it can, runs them."""

    @abstractmethod
    def send(self, programs: "ProgramSet", ctx: "StageContext") -> "LinkReport": ...


class SceneExporter(Implementation):
    """Exports the cell, block, seams and motion as a scene."""

    @abstractmethod
    def export(self, ctx: "StageContext") -> "SceneReport": ...


# --------------------------------------------------------------------------------------
# Artifacts of the later stages (the earlier ones live in olp_core.domain)
# --------------------------------------------------------------------------------------


class PointIssue(BaseModel):
    """A problem at one teaching point or motion: ``reason`` is a short code
    (out_of_reach, joint_limit, singular, collision, ...)."""

    model_config = ConfigDict(extra="forbid")

    seam: str | None
    point: str | None = None
    reason: str
    detail: str = ""


class RobotCheck(BaseModel):
    """Per-robot result of a check: counts, problems, cycle time (s), joint travel (deg)."""

    model_config = ConfigDict(extra="forbid")

    robot: str
    points: int = 0
    reachable: int = 0
    unreachable: list[PointIssue] = Field(default_factory=list)
    collisions: list[PointIssue] = Field(default_factory=list)
    cycle_time_s: float | None = None
    joint_travel_deg: float | None = None
    extra: dict[str, Any] = Field(default_factory=dict)


class CheckReport(BaseModel):
    """The checker's artifact."""

    model_config = ConfigDict(extra="forbid")

    checker: str
    robots: list[RobotCheck]
    files: list[str] = Field(default_factory=list)
    extra: dict[str, Any] = Field(default_factory=dict)


class RobotRun(BaseModel):
    """What a controller reported for one robot's program."""

    model_config = ConfigDict(extra="forbid")

    robot: str
    program: str
    transferred: bool = False
    executed: bool = False
    cycle_time_s: float | None = None
    lines_executed: int | None = None
    errors: list[str] = Field(default_factory=list)
    trace_file: str | None = None
    extra: dict[str, Any] = Field(default_factory=dict)


class LinkReport(BaseModel):
    """The controller link's artifact."""

    model_config = ConfigDict(extra="forbid")

    link: str
    endpoint: str = ""
    robots: list[RobotRun]
    extra: dict[str, Any] = Field(default_factory=dict)


class SceneReport(BaseModel):
    """The scene exporter's artifact: files written, relative to the output folder."""

    model_config = ConfigDict(extra="forbid")

    exporter: str
    files: list[str]
    extra: dict[str, Any] = Field(default_factory=dict)
