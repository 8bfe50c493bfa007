"""Classified seams: a weld with its simple-geometry class, torch case and teaching points.

Teaching-point positions are in the world frame {W}, mm; orientations are roll, pitch,
yaw in degrees (fixed-axis X-Y-Z, ``R = Rz(yaw) Ry(pitch) Rx(roll)``, seed 1's R_XYZ(γ, β, α)).
"""

from __future__ import annotations

from enum import Enum
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from olp_core.domain.block import Vec3, WeldingConditions


class GeometryClass(str, Enum):
    """The simple geometries of seed 1 §4.2."""

    HORIZONTAL_LINE = "horizontal_line"
    HORIZONTAL_CURVE = "horizontal_curve"
    VERTICAL_LINE = "vertical_line"
    SCALLOP = "scallop"
    HOLE = "hole"
    SPOT = "spot"
    """A point task (spot weld, drill hole): one teaching point, no weld path (seed 2)."""


class TeachingPoint(BaseModel):
    """A teaching point: TCP position in {W} (mm) and torch orientation (roll, pitch, yaw, deg)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    role: Literal["start", "mid", "end", "approach", "retreat", "via"]
    position: Vec3
    rpy_deg: Vec3
    joints_deg: list[float] | None = None
    """The robot configuration when the task defines it in joint space (seed 2), degrees."""


class Seam(BaseModel):
    """A weld after classification, ready to be sequenced and programmed.

    ``points`` holds the weld path's teaching points in travel order for the
    forward direction (start, [mid ...], end); ``approach``/``retreat`` are the
    clearance points before and after. ``torch_case`` is seed 1's case 1–4 when the
    seam was classified by eqs. 1–10 (``None`` where the rule did not apply).
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    id: str
    joint: str
    position: str
    geometry_class: GeometryClass
    torch_case: int | None = Field(default=None, ge=1, le=4)
    length_mm: float = Field(ge=0)
    thickness_mm: float = Field(gt=0, description="the thinner plate of the joint, mm")
    leg_mm: float | None = None
    passes: int = 1
    torch: Vec3 = Field(description="unit torch direction in {W}")
    points: list[TeachingPoint] = Field(min_length=1)
    approach: TeachingPoint
    retreat: TeachingPoint
    conditions: WeldingConditions | None = None
    segment_kinds: list[Literal["line", "arc"]] = Field(default_factory=list)
    notes: list[str] = Field(default_factory=list)

    @property
    def start(self) -> Vec3:
        return self.points[0].position

    @property
    def end(self) -> Vec3:
        return self.points[-1].position


def point_names(points: list[TeachingPoint]) -> list[str]:
    """Names of a seam's weld points in order, as the check reports them: ``start``,
    ``mid1``, ``mid2``, …, ``end`` (a role that repeats is numbered: ``via1``, …)."""
    out: list[str] = []
    counts: dict[str, int] = {}
    for tp in points:
        if tp.role in ("start", "end"):
            out.append(tp.role)
        else:
            counts[tp.role] = counts.get(tp.role, 0) + 1
            out.append(f"{tp.role}{counts[tp.role]}")
    return out


class SeamSet(BaseModel):
    """The classifier's artifact: all seams of the block in file order."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    block: str
    classifier: str
    seams: list[Seam]

    def by_id(self) -> dict[str, Seam]:
        return {s.id: s for s in self.seams}
