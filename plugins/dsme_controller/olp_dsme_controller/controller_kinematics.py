"""The kinematics of one DSME controller: the core's solver with the checker's settings.

Built on :func:`olp_core.simulate.robot_solver` with :class:`~olp_core.simulate.MotionSettings`
(the ``check`` stage's gantry station rules and thresholds), so the controller places the
gantry and picks IK branches exactly as the checker planned them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from olp_dsme_controller.runtime import CONTROLLER_SINGULAR_FRACTION

if TYPE_CHECKING:
    from olp_core.domain.cell import Gantry, RobotMount
    from olp_core.robots import RobotModel


class ControllerKinematics:
    """Kinematics of one controller: its own Pinocchio model and data (never shared
    between robots, so robots running in parallel threads cannot disturb each other),
    IK in {W}, and the gantry rule of :mod:`olp_core.kinematics.gantry`.

    Joint values are controller values: deg (mm for the gantry's linear axes).

    Attributes
    ----------
    settings : MotionSettings
        The checker's station rules and thresholds (the seams are re-planned with them).
    solver : RobotSolver
    kin : Kinematics
        The solver's own Pinocchio model.
    n : int
        Joints, gantry axes included.
    gantry_axes : int
        4 for a robot hanging from a gantry, else 0.
    """

    def __init__(self, robot: "RobotModel", mount: "RobotMount | None", gantry: "Gantry | None") -> None:
        from olp_core.domain.cell import Cell, RobotMount
        from olp_core.simulate import MotionSettings, robot_solver

        mount = mount or RobotMount(name="R1", model=robot.name)
        cell = Cell(gantry=gantry, robots=[mount]) if gantry is not None else None
        self.settings = MotionSettings()
        # The controller stops only at half the checker's singularity threshold: the checker
        # plans with that margin, so a block lying a few mm off the drawing still runs.
        self.solver = robot_solver(robot, mount, cell, self.settings,
                                   singular_below=self.settings.singular_below * CONTROLLER_SINGULAR_FRACTION,
                                   own_kinematics=True)
        self.kin = self.solver.kin
        self.n = self.kin.n
        self.gantry_axes = 4 if self.solver.gantry is not None else 0

    def home(self) -> Any:
        """The start configuration (controller values)."""
        return self.solver.home()

    def tcp(self, q) -> Any:
        """TCP pose in {W} (4×4, mm) at controller values ``q``."""
        return self.solver.tcp_world(q)
