"""A sampled robot trajectory, as the simulation or a controller's trace delivers it."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

INTERPOLATION_S = 0.005
"""Interpolation period of the controller, s (seed 1 §3)."""
SAMPLE_S = 0.016
"""Sampling period of the simulation and of the state stream, s (seed 1 §3)."""


class TrajectorySegment(BaseModel):
    """One motion (or program line) of a trajectory: ``line`` is the value of
    ``Trajectory.line`` while it runs, ``kind`` joint/linear/circular/dwell, ``seam`` the
    seam it belongs to (None for travel), ``t0_s``/``t1_s`` its start and end time, s."""

    model_config = ConfigDict(extra="forbid")

    line: int
    kind: str
    seam: str | None = None
    t0_s: float
    t1_s: float


class Trajectory(BaseModel):
    """Joint positions of one robot every ``dt_s`` seconds.

    ``positions[k][j]`` is joint ``joint_names[j]`` at ``t = k * dt_s``, in the robot
    model's URDF convention: degrees for revolute joints, mm for prismatic ones.
    ``arc_on[k]`` tells whether the arc is on, ``line[k]`` the program line (or step
    index) executing at sample k.
    """

    model_config = ConfigDict(extra="forbid")

    robot: str
    model: str
    dt_s: float = SAMPLE_S
    joint_names: list[str]
    positions: list[list[float]]
    arc_on: list[bool] = Field(default_factory=list)
    line: list[int] = Field(default_factory=list)
    segments: list[TrajectorySegment] = Field(default_factory=list)
    """Optional: what each ``line`` value means (the checker fills it)."""

    @property
    def duration_s(self) -> float:
        return max(0, len(self.positions) - 1) * self.dt_s
