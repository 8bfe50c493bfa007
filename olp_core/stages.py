"""Stage interfaces.

Every implementation derives from one of the base classes below and carries a nested
pydantic ``Options`` model (``extra="forbid"``) validated from the job's ``options``
before anything runs. Every stage has the same method shape::

    artifact = implementation.run(inputs, ctx)

``inputs`` is the stage's frozen ``…Inputs`` dataclass: its fields are the artifacts of
earlier stages the stage receives (named as :data:`olp_core.pipeline.STAGES` names them:
``cad``, ``block``, ``seams``, ``sequence``, ``plan``, ``check``, ``programs``, ``link``) — a stage
sees nothing else of the run. ``ctx`` (:class:`~olp_core.context.StageContext`) gives the
cell, the seed, the output folder, robot models, warnings and progress.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

from pydantic import BaseModel, ConfigDict, Field

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.domain import Block, BlockSet, Plan, ProgramSet, SeamSet, Sequence
    from olp_core.sections import ReportSection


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

    def report_sections(self, artifact: BaseModel) -> list["ReportSection"]:
        """Sections this implementation adds to the report and ``summary.json`` about its
        own ``artifact`` (the one its ``run`` returned, or the saved one on ``--from``).
        Default: none. Read only ``artifact`` and ``self.options``."""
        return []


# --------------------------------------------------------------------------------------
# Inputs: one frozen dataclass per stage; its fields are the artifacts the stage receives
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ReadInputs:
    """``path``: the CAD file named by the job's ``input`` (resolved against the job file)."""

    path: Path


@dataclass(frozen=True)
class ArrangeInputs:
    """``cad``: the read stage's blocks, each in its own {O}, with the job's placement and
    marker file of each."""

    cad: "BlockSet"


@dataclass(frozen=True)
class ClassifyInputs:
    """``block``: the arrange stage's block ({O}, mm): the block as read, or the floor of
    several blocks."""

    block: "Block"


@dataclass(frozen=True)
class SequenceInputs:
    """``seams``: the classified seams (teaching points in {W}, mm, deg)."""

    seams: "SeamSet"


@dataclass(frozen=True)
class PlanInputs:
    """``block`` (plates for via points and touch checks), ``seams``, and the
    ``sequence`` to plan."""

    block: "Block"
    seams: "SeamSet"
    sequence: "Sequence"


@dataclass(frozen=True)
class CheckInputs:
    """``block``, ``seams``, the ``sequence`` the plan was made from, and the ``plan`` to
    verify."""

    block: "Block"
    seams: "SeamSet"
    sequence: "Sequence"
    plan: "Plan"


@dataclass(frozen=True)
class WriteInputs:
    """``plan`` (its programs are written) and ``seams`` (their welding data)."""

    plan: "Plan"
    seams: "SeamSet"


@dataclass(frozen=True)
class LinkInputs:
    """``programs`` (the files the write stage wrote) and ``block`` (what a controller's
    sensors meet)."""

    programs: "ProgramSet"
    block: "Block"


@dataclass(frozen=True)
class SceneInputs:
    """``block`` and ``seams``; ``sequence``, ``plan``, ``check`` and ``link`` when the job
    has those stages (``None`` otherwise): the motion shown is the controller's trace when
    there is one, else the check's trajectory."""

    block: "Block"
    seams: "SeamSet"
    sequence: "Sequence | None" = None
    plan: "Plan | None" = None
    check: "CheckReport | None" = None
    link: "LinkReport | None" = None


# --------------------------------------------------------------------------------------
# Base classes, one per stage kind
# --------------------------------------------------------------------------------------


class CadReader(Implementation):
    """Reads one CAD file into a :class:`~olp_core.domain.Block` ({O}, mm)."""

    @classmethod
    def sniff(cls, head: bytes) -> bool:
        """True when ``head`` (the first 4 KiB of a file) looks like this reader's format."""
        return False

    @abstractmethod
    def run(self, inputs: ReadInputs, ctx: "StageContext | None" = None) -> "Block": ...

    def read(self, path: Path, ctx: "StageContext | None" = None) -> "Block":
        """``run(ReadInputs(path), ctx)``: read one file (for library use)."""
        return self.run(ReadInputs(Path(path)), ctx)


class Arranger(Implementation):
    """Arranges the job's blocks on the floor and merges them into one
    :class:`~olp_core.domain.Block` (the floor, its {O} the floor frame); a job of one
    block gets that block. Ends with :func:`olp_core.floor.place.placed_floor` (markers,
    merge, layout check). Its report has the ``floor`` section
    (:func:`olp_core.floor.report.floor_sections`)."""

    @abstractmethod
    def run(self, inputs: ArrangeInputs, ctx: "StageContext") -> "Block": ...

    def report_sections(self, artifact: BaseModel) -> list["ReportSection"]:
        from olp_core.floor.report import floor_sections

        return floor_sections(artifact)  # type: ignore[arg-type]


class GeometryClassifier(Implementation):
    """Classifies a block's welds into seams with teaching points."""

    @abstractmethod
    def run(self, inputs: ClassifyInputs, ctx: "StageContext") -> "SeamSet": ...

    def classify(self, block: "Block", ctx: "StageContext") -> "SeamSet":
        """``run(ClassifyInputs(block), ctx)`` (for library use)."""
        return self.run(ClassifyInputs(block), ctx)


class Sequencer(Implementation):
    """Orders seams per robot and picks each seam's direction."""

    @abstractmethod
    def run(self, inputs: SequenceInputs, ctx: "StageContext") -> "Sequence": ...

    def sequence(self, seams: "SeamSet", ctx: "StageContext") -> "Sequence":
        """``run(SequenceInputs(seams), ctx)`` (for library use)."""
        return self.run(SequenceInputs(seams), ctx)


class Planner(Implementation):
    """Plans the robot programs of a sequence: steps, via points, touch sensing, gantry
    stations and IK branches."""

    @abstractmethod
    def run(self, inputs: PlanInputs, ctx: "StageContext") -> "Plan": ...


class Checker(Implementation):
    """Verifies a plan: reachability, collisions and motion time."""

    @abstractmethod
    def run(self, inputs: CheckInputs, ctx: "StageContext") -> "CheckReport": ...


class ProgramWriter(Implementation):
    """Writes vendor programs from the plan's neutral programs."""

    @abstractmethod
    def run(self, inputs: WriteInputs, ctx: "StageContext") -> "ProgramSet": ...


class ControllerLink(Implementation):
    """Transfers written programs to a controller and, where it can, runs them."""

    @abstractmethod
    def run(self, inputs: LinkInputs, ctx: "StageContext") -> "LinkReport": ...


class SceneExporter(Implementation):
    """Exports the cell, block, seams and motion as a scene."""

    @abstractmethod
    def run(self, inputs: SceneInputs, ctx: "StageContext") -> "SceneReport": ...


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
    """What a controller reported for one robot's program.

    ``transferred``: the controller has the program; ``executed``: it ran to its end;
    ``lines_executed``: how many lines it executed (``None`` when the link only transfers,
    so ``lines_executed`` set and ``executed`` false means the program stopped before its
    end); ``errors``: what the controller refused or stopped at (``file:line: message``);
    ``collisions``: the program lines on which the controller found a collision and, set
    to report collisions, ran on (a collision it stopped at is in ``errors``). The core's run status
    (:mod:`olp_core.run_status`) reads these fields, never ``extra``."""

    model_config = ConfigDict(extra="forbid")

    robot: str
    program: str
    transferred: bool = False
    executed: bool = False
    cycle_time_s: float | None = None
    lines_executed: int | None = None
    errors: list[str] = Field(default_factory=list)
    collisions: int = Field(0, ge=0)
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
