"""Minimum clearances per body: how close each part of a robot may come to the block and
to another robot (mm), and the required clearance of each collision geometry.

A program that grazes a plate at 0.1 mm is not collision-free in a yard: the block is not
where the drawing says to within a few millimetres, the torch cable swings and the arm
deflects. So each body keeps a clearance to the plates (issue 11):

======================  =======  ==========================================================
body                    default  which geometries
======================  =======  ==========================================================
``arm``                 25 mm    robot links moved by a revolute joint (the arm)
``gantry``              25 mm    links moved by linear axes only, or fixed (the gantry)
``torch_body``          10 mm    the torch neck / body (``torch_neck``, and the geometries
                                 of a link the robot model mounts beyond the flange, its
                                 torch, except its nozzle)
``gas_nozzle``          3 mm     the gas nozzle / cup (``torch_nozzle``, and a torch-link
                                 geometry within the stick-out plus the nozzle's length
                                 and radius of the TCP)
``wire_tip``            0 mm     the wire's stick-out (``torch_tip``) off the lines where
                                 it is meant to touch; on those lines (weld, touch, the
                                 last approach and first retreat) it is left out
``robot_robot``         25 mm    between any two geometries of two robots
``links``               {}       per link name, overriding the above (e.g. ``link_6: 15``)
======================  =======  ==========================================================

Self-collision (a robot against itself) stays a contact test. ``clearance_mm: 0`` in a
job (or :meth:`Clearances.contact_only`) sets every clearance to 0: the check then reports
contacts only, exactly as the contact checker did.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

if TYPE_CHECKING:
    import numpy as np

    from olp_core.collision.robot_instance import RobotInstance


class Clearances(BaseModel):
    """Minimum clearances per body, mm (a number sets them all)."""

    model_config = ConfigDict(extra="forbid")

    arm: float = Field(25.0, ge=0, description="arm links (moved by a revolute joint) to the plates, mm")
    gantry: float = Field(25.0, ge=0, description="gantry links (moved by linear axes only, or fixed) to the plates, "
                          "mm")
    torch_body: float = Field(10.0, ge=0, description="torch neck / body to the plates, mm")
    gas_nozzle: float = Field(3.0, ge=0, description="gas nozzle (cup) to the plates, mm")
    gas_nozzle_sensing: float | None = Field(None, ge=0, description="gas nozzle to the plates during a touch "
                                             "search, where the wire is meant to touch the plate and the nozzle's "
                                             "rim comes within a few mm of it (a shipyard system's 'cup during "
                                             "sensing'); None: as gas_nozzle, mm")
    wire_tip: float = Field(0.0, ge=0, description="wire stick-out to the plates off the lines where it is meant to "
                            "touch (there it is left out), mm")
    robot_robot: float = Field(25.0, ge=0, description="between two robots' geometries, mm")
    links: dict[str, float] = Field(default_factory=dict,
                                    description="per link name (e.g. link_6, torch_nozzle), overriding the above, mm")

    @model_validator(mode="before")
    @classmethod
    def _number_sets_all(cls, value: Any) -> Any:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            v = float(value)
            return {k: v for k in ("arm", "gantry", "torch_body", "gas_nozzle", "gas_nozzle_sensing", "wire_tip",
                                   "robot_robot")}
        return value

    @model_validator(mode="after")
    def _links_not_negative(self) -> "Clearances":
        for name, v in self.links.items():
            if v < 0:
                raise ValueError(f"links.{name}: a clearance must be at least 0 mm, got {v}")
        return self

    @classmethod
    def contact_only(cls) -> "Clearances":
        """Every clearance 0: contacts only."""
        return cls.model_validate(0.0)

    @property
    def is_contact_only(self) -> bool:
        return (max(self.arm, self.gantry, self.torch_body, self.gas_nozzle, self.nozzle_sensing_mm, self.wire_tip,
                    self.robot_robot) == 0.0 and not any(self.links.values()))

    @property
    def nozzle_sensing_mm(self) -> float:
        """The gas nozzle's clearance during a touch search, mm."""
        return self.gas_nozzle if self.gas_nozzle_sensing is None else self.gas_nozzle_sensing

    def body_of(self, link: str, moved_by_revolute: bool) -> str:
        """The body group of a geometry on ``link`` (``torch_neck``, ``torch_nozzle``,
        ``torch_tip`` or a URDF link name): ``torch_body``, ``gas_nozzle``, ``wire_tip``,
        ``arm`` or ``gantry``."""
        from olp_core.collision.robot_instance import TORCH_NECK, TORCH_NOZZLE, TORCH_TIP

        return {TORCH_NECK: "torch_body", TORCH_NOZZLE: "gas_nozzle", TORCH_TIP: "wire_tip"}.get(
            link, "arm" if moved_by_revolute else "gantry")

    def of_link(self, link: str, moved_by_revolute: bool, sensing: bool = False) -> float:
        """The clearance (mm) of a geometry on ``link`` (``sensing``: during a touch search)."""
        if link in self.links:
            return float(self.links[link])
        body = self.body_of(link, moved_by_revolute)
        return float(self.nozzle_sensing_mm if sensing and body == "gas_nozzle" else getattr(self, body))


def geometry_clearances_m(inst: "RobotInstance", labels: list[str], joints: list[int],
                          clearances: Clearances, nozzle_reach_mm: float = 84.0, sensing: bool = False
                          ) -> "np.ndarray":
    """The required clearance (m) of each collision geometry of robot ``inst``, in
    collision-model order; ``labels`` are ``robot/link`` names, ``joints`` the geometries'
    Pinocchio joints. A geometry of a URDF link mounted beyond the flange (the torch's own
    link) is ``gas_nozzle`` when it lies within ``nozzle_reach_mm`` of the TCP (the wire's
    stick-out plus the nozzle's length and radius), else ``torch_body``; a link a revolute
    joint moves is ``arm``; the others are ``gantry``. ``sensing``: the clearances during a
    touch search (the gas nozzle's is ``gas_nozzle_sensing``)."""
    import numpy as np

    pm = inst.pin_model
    flange = inst.flange_frame
    tcp_in_joint = (pm.frames[flange].placement.homogeneous @ inst.tcp_in_flange)[:3, 3]

    def near_tcp(go) -> bool:
        g = go.geometry
        g.computeLocalAABB()
        c = go.placement.translation + go.placement.rotation @ np.asarray(g.aabb_center, float)
        return 1000.0 * (float(np.linalg.norm(c - tcp_in_joint)) + float(g.aabb_radius)) <= nozzle_reach_mm + 1.0

    def revolute_above(j: int) -> bool:
        while j > 0:
            if not pm.joints[j].shortname().startswith("JointModelP"):
                return True
            j = pm.parents[j]
        return False

    def beyond_flange(frame: int) -> bool:
        f = pm.frames[frame].parentFrame
        while f != frame and str(pm.frames[frame].type).endswith(("BODY", "FIXED_JOINT")):
            if f == flange:
                return True
            frame, f = f, pm.frames[f].parentFrame
        return False

    out = []
    for go, lab, j in zip(inst.collision_model.geometryObjects, labels, joints):
        link = lab.split("/", 1)[1]
        if link not in clearances.links and link == pm.frames[go.parentFrame].name and beyond_flange(go.parentFrame):
            same_joint = int(go.parentJoint) == int(pm.frames[flange].parentJoint)
            nozzle = clearances.nozzle_sensing_mm if sensing else clearances.gas_nozzle
            out.append(nozzle if same_joint and near_tcp(go) else clearances.torch_body)
        else:
            out.append(clearances.of_link(link, revolute_above(j), sensing))
    return np.array(out, float) / 1000.0
