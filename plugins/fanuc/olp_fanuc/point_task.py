"""The ``point-task`` classifier: point tasks given in joint space → SPOT seams.

For every weld of the block that carries a robot configuration (``Weld.joints_deg``, as
the ``joints-csv`` reader makes them) one :class:`~olp_core.domain.Seam` with
``geometry_class = SPOT``, ``length_mm = 0`` and

- one teaching point (role ``start``) at the TCP pose of the configuration in {W}
  (forward kinematics of the robot's model at its mount; position mm, roll-pitch-yaw
  deg), with ``joints_deg`` = the configuration, so a joint metric (seed 2 eq. 5) and a
  joint-form program position reproduce it exactly;
- ``approach`` and ``retreat`` points ``approach_mm`` / ``retreat_mm`` back along the
  tool's z axis (the tool points into the work), same orientation;
- ``torch`` = the tool's z axis in {W}.

Positions are in {W}: the block's frame {O} for joint-space tasks is the base frame of
the robot that recorded them (``Block.info["robot"]``), placed by that robot's mount
``base`` — the block placement does not apply to configurations.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pydantic import Field

from olp_core.stages import GeometryClassifier, Options

if TYPE_CHECKING:
    from olp_core.stages import ClassifyInputs
    from olp_core.context import StageContext
    from olp_core.domain import SeamSet


class PointTaskClassifier(GeometryClassifier):
    """Joint-space point tasks (spot welds, drill holes) as SPOT seams with their configuration."""

    class Options(Options):
        robot: str | None = Field(None, description="cell robot of the configurations "
                                  "(default: the block's, else the first)")
        approach_mm: float = Field(50.0, gt=0, description="approach point distance back along the tool axis, mm")
        retreat_mm: float = Field(50.0, gt=0, description="retreat point distance back along the tool axis, mm")

    def run(self, inputs: "ClassifyInputs", ctx: "StageContext") -> "SeamSet":
        block = inputs.block
        import numpy as np

        from olp_core.domain import Seam, SeamSet
        from olp_core.domain.seam import GeometryClass, TeachingPoint
        from olp_core.errors import UserInputError
        from olp_core.geometry.rotations import rpy_deg_from_matrices
        from olp_core.kinematics.solver import RobotSolver
        from olp_fanuc.joints_reader import robot_for_points

        robot, model = robot_for_points(ctx, self.options.robot or block.info.get("robot"))
        solver = RobotSolver(model, ctx.cell.robot(robot), ctx.cell)
        o = self.options
        seams = []
        for joint in block.joints:
            for w in joint.welds:
                if w.joints_deg is None:
                    raise UserInputError(f"weld {w.id} has no joint configuration: the point-task classifier "
                                         "needs joint-space tasks (read them with joints-csv)",
                                         path=block.source, line=w.source_line)
                if len(w.joints_deg) != model.dof:
                    raise UserInputError(f"weld {w.id} has {len(w.joints_deg)} joint values, model {model.name} "
                                         f"has {model.dof}", path=block.source, line=w.source_line)
                t = solver.tcp_world(w.joints_deg)
                z = t[:3, 2] / np.linalg.norm(t[:3, 2])
                rpy = tuple(round(float(a), 6) + 0.0 for a in rpy_deg_from_matrices(t[:3, :3]))
                pos = t[:3, 3]

                def tp(role: str, p, joints=None) -> TeachingPoint:
                    return TeachingPoint(role=role, position=tuple(round(float(x), 6) + 0.0 for x in p),
                                         rpy_deg=rpy, joints_deg=joints)  # noqa: B023 - called within this iteration

                seams.append(Seam(
                    id=w.id, joint=joint.id, position=w.position, geometry_class=GeometryClass.SPOT,
                    length_mm=0.0, thickness_mm=joint.min_thickness_mm, passes=w.passes,
                    torch=tuple(round(float(x), 9) + 0.0 for x in z),
                    points=[tp("start", pos, list(w.joints_deg))],
                    approach=tp("approach", pos - o.approach_mm * z),
                    retreat=tp("retreat", pos - o.retreat_mm * z),
                    conditions=w.conditions,
                    notes=[f"point task of robot {robot} ({model.name}), configuration from line {w.source_line}"],
                ))
        if not seams:
            raise UserInputError("the block has no point tasks", path=block.source)
        return SeamSet(block=block.name, classifier="point-task", seams=seams)
