"""Robot models: a URDF plus the metadata a controller needs.

Units at this surface: joint angles in degrees (prismatic joints in mm), speeds in
deg/s (mm/s), accelerations in deg/s² (mm/s²), the TCP as (x, y, z) mm and (w, p, r)
degrees relative to the flange. Inside, kinematics work in SI (metres, radians) as
Pinocchio does.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator


class RobotModel(BaseModel):
    """One registered robot model.

    ``urdf`` is the URDF XML text (links in metres, as URDF requires). ``joint_names``
    lists the actuated joints in controller order; the per-joint lists below follow it.
    ``convention`` names how the controller reports joints at the user's surface:
    ``"urdf"`` (as the URDF) or ``"fanuc"`` (J3 measured against the horizontal:
    J3_fanuc = J3_urdf + J2_urdf).
    """

    model_config = ConfigDict(extra="forbid")

    name: str
    description: str = ""
    urdf: str
    joint_names: list[str] = Field(min_length=1)
    lower_deg: list[float]
    upper_deg: list[float]
    max_speed_deg_s: list[float]
    max_accel_deg_s2: list[float]
    home_deg: list[float]
    base_link: str = "base_link"
    flange_link: str = "flange"
    tcp: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    convention: str = "urdf"
    mount: str = Field(default="floor", description="floor or hanging")
    tool_speed_max_mm_s: float | None = None

    @model_validator(mode="after")
    def _lengths(self) -> "RobotModel":
        n = len(self.joint_names)
        for field in ("lower_deg", "upper_deg", "max_speed_deg_s", "max_accel_deg_s2", "home_deg"):
            if len(getattr(self, field)) != n:
                raise ValueError(f"{field} has {len(getattr(self, field))} values for {n} joints")
        for i, (lo, hi) in enumerate(zip(self.lower_deg, self.upper_deg)):
            if not lo < hi:
                raise ValueError(f"joint {self.joint_names[i]}: lower limit {lo} >= upper limit {hi}")
        return self

    @property
    def dof(self) -> int:
        return len(self.joint_names)
