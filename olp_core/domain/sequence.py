"""A welding sequence: per robot, the seams in order, each with its direction."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field


class SeamVisit(BaseModel):
    """One seam in the order; ``reversed`` welds it from its end point to its start."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    seam: str
    reversed: bool = False


class RobotSequence(BaseModel):
    """The ordered seams of one robot, with weld length and travel between seams (mm)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    robot: str
    visits: list[SeamVisit] = Field(default_factory=list)
    weld_mm: float = 0.0
    travel_mm: float = 0.0


class Sequence(BaseModel):
    """The sequencer's artifact.

    ``cost`` is in the unit of ``metric`` (mm for ``euclidean``, degrees for joint
    metrics, seconds for ``time``); ``optimal`` is True when an exact solver proved the
    order optimal, False when it is a heuristic's, None when the sequencer does not say;
    ``files`` lists the files the sequencer wrote (relative to the output folder);
    ``details`` carries sequencer-specific data that only the sequencer itself reads
    (its report sections).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    sequencer: str
    metric: str = "euclidean"
    cost: float = 0.0
    robots: list[RobotSequence]
    optimal: bool | None = None
    files: list[str] = Field(default_factory=list)
    details: dict[str, Any] = Field(default_factory=dict)

    def for_robot(self, name: str) -> RobotSequence:
        for r in self.robots:
            if r.robot == name:
                return r
        raise KeyError(name)
