"""The teaching points the studio shows, with what the run's check says of each.

Every seam's points as the check names them — ``approach``, ``start``, ``mid1`` …, ``end``,
``retreat`` — with the seam's class and torch case, the pose in {W} (mm, roll/pitch/yaw deg),
the joint values the plan's configuration reaches it with, and the check's verdict:
reachable or why not, and the collisions found on the seam.

Joint values: the seam's points solved one after the other from the plan's approach
configuration with the plan's gantry mode (``hold`` at its station, ``track`` at its heading),
as :meth:`~olp_core.kinematics.solver.RobotSolver.solve_chain` does for the check; a seam
the plan left out is solved from the robot's home.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from olp_core.domain.seam import point_names  # the check's names: a point of the panel is the check's point

if TYPE_CHECKING:
    from olp_studio.state import StudioState


@dataclass
class TeachPoint:
    """One teaching point (see the module docstring). ``key`` is ``seam/name`` (unique)."""

    seam: str
    name: str
    role: str
    position_mm: tuple[float, float, float]
    rpy_deg: tuple[float, float, float]
    geometry_class: str
    torch_case: int | None
    robot: str | None
    index: int | None = None
    """The weld point's index in the seam's forward order (0 = start), None for approach/retreat."""
    reachable: bool | None = None
    reach_text: str = "not checked"
    collisions: list[str] = field(default_factory=list)
    joints: np.ndarray | None = None
    joints_text: str = ""
    joint_names: list[str] = field(default_factory=list)
    joint_units: list[str] = field(default_factory=list)

    @property
    def key(self) -> str:
        return f"{self.seam}/{self.name}"


def teaching_points(state: "StudioState", *, solve: bool = True) -> list[TeachPoint]:
    """All teaching points of the run, seam by seam in the seam set's order."""
    if state.seams is None:
        return []
    views = {v.id: v for v in state.seam_views}
    plans = {sp.seam: (rp.robot, sp) for rp in (state.plan.robots if state.plan else []) for sp in rp.seams}
    skipped = {s.seam: s.reason for s in (state.plan.skipped if state.plan else [])}
    unreach: dict[tuple[str, str], str] = {}
    coll: dict[str, list[tuple[str | None, str]]] = {}
    for rc in (state.check.robots if state.check else []):
        for i in rc.unreachable:
            unreach[(i.seam or "", i.point or "")] = f"{i.reason}: {i.detail}" if i.detail else i.reason
        for i in rc.collisions:
            coll.setdefault(i.seam or "", []).append((i.point, f"{i.point or 'motion'}: {i.reason}"
                                                      f"{': ' + i.detail if i.detail else ''}"))
    out: list[TeachPoint] = []
    for seam in state.seams.seams:
        tps = [seam.approach, *seam.points, seam.retreat]
        names = ["approach", *point_names(seam.points), "retreat"]
        v = views.get(seam.id)
        robot = v.robot if v is not None else None
        pts = []
        for k, (tp, name) in enumerate(zip(tps, names)):
            p = TeachPoint(seam.id, name, tp.role, tuple(tp.position), tuple(tp.rpy_deg), seam.geometry_class.value,
                           seam.torch_case, robot, k - 1 if 0 < k < len(tps) - 1 else None)
            if seam.id in skipped:
                p.reachable, p.reach_text = False, f"left out of the program: {skipped[seam.id]}"
            elif (seam.id, name) in unreach:
                p.reachable, p.reach_text = False, f"unreachable: {unreach[(seam.id, name)]}"
            elif state.check is not None and seam.id in plans:
                p.reachable, p.reach_text = True, f"reachable (check: {state.check.checker})"
            p.collisions = [text for point, text in coll.get(seam.id, []) if point in (None, name)
                            or not any(point == n for n in names)]
            pts.append(p)
        if solve and robot is not None:
            _solve_seam(state, robot, plans.get(seam.id, (robot, None))[1], tps, pts)
        out.extend(pts)
    return out


def _solve_seam(state: "StudioState", robot: str, seam_plan, tps, pts: list[TeachPoint]) -> None:
    from olp_core.simulate import pose_of_point

    try:
        view = state.robot(robot)
    except KeyError:
        return
    solver = view.solver
    kin = solver.kin
    q0 = np.asarray(seam_plan.approach_joints, float) if seam_plan is not None and seam_plan.approach_joints \
        else solver.home()
    station = heading = None
    how = "from home (the plan left it out)"
    if seam_plan is not None:
        how = f"the plan's configuration ({seam_plan.mode}"
        if seam_plan.mode == "hold" and seam_plan.station is not None:
            st = seam_plan.station
            station = np.array([st.x_mm, st.y_mm, st.z_mm, st.heading_deg])
            how += f" at station x {st.x_mm:.0f}, y {st.y_mm:.0f}, z {st.z_mm:.0f} mm, {st.heading_deg:.1f} deg"
        elif seam_plan.mode == "track" and seam_plan.heading_deg is not None:
            heading = float(seam_plan.heading_deg)
            how += f" at heading {heading:.1f} deg"
        how += ")"
    poses = np.array([pose_of_point(tp) for tp in tps])
    qs, errs = solver.solve_chain(poses, q0, station=station, heading_deg=heading)
    units = ["mm" if p else "deg" for p in kin.prismatic]
    for p, q, e in zip(pts, qs, errs):
        p.joint_names, p.joint_units = list(kin.robot.joint_names), units
        if e is None:
            p.joints = q
            p.joints_text = f"IK from {how}"
        else:
            p.joints_text = f"no IK solution from {how}: {e.reason}: {e}"
