"""The controller of one robot (:class:`RobotController`) and one run of a program on it (:class:`Execution`).

A controller is built from a robot model; :meth:`RobotController.for_mount` looks the
model up by name with the lookup it is given (the ``link`` stage passes
``ctx.robot_model``; ``olp controller serve dsme`` the registry of the plugins it loaded),
by default among the DSME plugin's own models (:func:`~olp_dsme_controller.robot_models.dsme_robot_model`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Iterator

from olp_dsme_controller.controller_kinematics import ControllerKinematics
from olp_dsme_controller.runtime import Sample, TouchRecord

if TYPE_CHECKING:
    from olp_core.domain.cell import Gantry, RobotMount
    from olp_core.robots import RobotModel
    from olp_dsme_controller.standard import StandardProgram
    from olp_dsme_controller.touch import BlockWorld


class RobotController:
    """The controller of one robot: its model, mount and the interpreter.

    Parameters
    ----------
    name : str
        The robot's name in the cell.
    robot : RobotModel
        Its registered model (the DSME model has four gantry axes before the arm).
    mount : RobotMount, optional
        Zone along the gantry and home override.
    gantry : Gantry, optional
        Axis ranges of the gantry (mm, deg).
    collision : {"stop", "report", "off"}
        Collisions (robot vs the real block, robot vs itself) along the run: stop the
        program with a ``collision`` error, or list them in the run's report (the first
        per program line) and go on, or do not check.
    """

    def __init__(self, name: str, robot: "RobotModel", mount: "RobotMount | None" = None,
                 gantry: "Gantry | None" = None, collision: str = "stop") -> None:
        if collision not in ("stop", "report", "off"):
            raise ValueError(f"collision mode must be stop, report or off, not {collision!r}")
        from olp_core.motion.trajectory import SAMPLE_S

        self.name = name
        self.robot = robot
        self.mount = mount
        self.gantry = gantry
        self.collision = collision
        self.model_name = robot.name
        self.joint_names = tuple(robot.joint_names)
        self.dt_s = SAMPLE_S
        self._kinematics: ControllerKinematics | None = None

    @classmethod
    def for_mount(cls, mount: "RobotMount", gantry: "Gantry | None" = None, *,
                  robot_model: "Callable[[str], RobotModel] | None" = None, **kw: Any) -> "RobotController":
        """The controller of robot ``mount`` (its model looked up by ``mount.model``).

        ``robot_model``: name → :class:`~olp_core.robots.RobotModel` (e.g.
        ``ctx.robot_model``); default: the DSME plugin's own models. ``kw``: ``collision``.

        Raises :class:`~olp_core.errors.UserInputError` for a model the lookup does not know.
        """
        if robot_model is None:
            from olp_dsme_controller.robot_models import dsme_robot_model as robot_model
        return cls(mount.name, robot_model(mount.model), mount, gantry, **kw)

    # -- programs --------------------------------------------------------------------
    def program_from_parts(self, name: str, parts: dict[str, bytes]) -> "StandardProgram":
        """Parse a program received as bytes (see :func:`~olp_dsme_controller.program_files.program_from_texts`)."""
        from olp_dsme_controller.program_files import program_from_texts

        return program_from_texts(name, parts)

    @staticmethod
    def program_lines(program: "StandardProgram") -> int:
        """The number of instructions of ``program``."""
        return len(program.pgm.instructions)

    # -- running ---------------------------------------------------------------------
    def kinematics(self) -> ControllerKinematics:
        """This controller's own kinematics (Pinocchio data is not shared between robots)."""
        if self._kinematics is None:
            self._kinematics = ControllerKinematics(self.robot, self.mount, self.gantry)
        return self._kinematics

    def execute(self, program: "StandardProgram", *, world: "BlockWorld | None" = None,
                stop: Any = None) -> "Execution":
        """An :class:`Execution` of ``program``; iterate it to run."""
        return Execution(self, program, world, stop)


class Execution:
    """One run of a program: iterate it to get its 16 ms samples.

    ``lines_executed`` counts instructions completed; :meth:`report` summarises
    touches, registers and arc time.
    """

    def __init__(self, controller: RobotController, program: "StandardProgram", world: "BlockWorld | None",
                 stop: Any) -> None:
        self.controller = controller
        self.program = program
        self.world = world
        self.stop = stop
        self.lines_executed = 0
        self.touches: list[TouchRecord] = []
        self.registers: dict[str, tuple[float, float, float]] = {}
        self.arc_s = 0.0
        self.collisions: list[dict[str, Any]] = []
        self.arcs: list[dict[str, Any]] = []
        self._iter: Iterator[Sample] | None = None

    def __iter__(self) -> Iterator[Sample]:
        if self._iter is None:
            from olp_dsme_controller.instructions import run_program

            self._iter = run_program(self)
        return self._iter

    def report(self) -> dict[str, Any]:
        """What the run did: ``lines_executed``, ``arc_time_s`` (s), ``registers`` (mm),
        ``touches``, ``collisions`` and ``arcs`` (the ARCON lines with their values)."""
        return {
            "lines_executed": self.lines_executed,
            "arc_time_s": round(self.arc_s, 6),
            "registers": {k: [round(c, 4) for c in v] for k, v in sorted(self.registers.items())},
            "touches": [dict(t.__dict__) for t in self.touches],
            "collisions": list(self.collisions),
            "arcs": list(self.arcs),
        }
