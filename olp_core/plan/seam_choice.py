"""Per seam visit, the choices the step pattern leaves open: gantry mode and station, and
the approach configuration (IK branch and wrist turns) that carries the whole seam.

They are found by simulating the robot's program in order
(:func:`olp_core.simulate.record_program`): for each seam the simulator
tries the station rules, the gantry modes (``hold`` before ``track``) and the approach
configurations nearest the configuration the robot arrives in, and keeps the first with
which every Cartesian move of the seam stays inside the joint limits, away from
singularities and without branch jumps (:class:`~olp_core.simulate.ProgramSimulator`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

from olp_core.domain.plan import GantryStation, MotionSettings, SeamPlan, StationRule

if TYPE_CHECKING:
    from olp_core.check.program_motion import SeamResult
    from olp_core.domain import Cell, NeutralProgram, RobotMount, Seam
    from olp_core.robots import RobotModel


def _seam_plan(res: "SeamResult", reversed_: bool, touched: bool) -> SeamPlan:
    station = res.gantry.get("station")
    heading = res.gantry.get("heading_deg")
    issues = [f"{point}: {e.reason}: {e}" for point, e in res.issues]
    return SeamPlan(
        seam=res.seam, reversed=reversed_, mode=res.mode,  # type: ignore[arg-type]
        rule=None if res.rule is None else StationRule(standoff_mm=res.rule[0], height_mm=res.rule[1]),
        station=None if station is None else GantryStation(x_mm=float(station[0]), y_mm=float(station[1]),
                                                           z_mm=float(station[2]), heading_deg=float(station[3])),
        heading_deg=None if heading is None else float(heading),
        approach_joints=[float(x) for x in res.q_approach],
        touch=touched, candidates_tried=res.candidates_tried, issues=issues)


def seam_plans_of_program(program: "NeutralProgram", seams: dict[str, "Seam"], reversed_: dict[str, bool],
                          model: "RobotModel", mount: "RobotMount", cell: "Cell", motion: MotionSettings,
                          on_seam: "Callable[[int, int], None] | None" = None) -> list[SeamPlan]:
    """The :class:`SeamPlan` of every seam visit of ``program``, in program order.

    ``seams``: seam id → Seam; ``reversed_``: seam id → welded from its end; ``model``,
    ``mount``, ``cell``: the robot; ``motion``: how motion is planned. A seam no
    configuration can weld gets mode ``fallback`` (or ``unreachable``) with its issues.
    ``on_seam(done, total)`` is told the progress."""
    import numpy as np

    from olp_core.motion.planner import TrajectoryRecorder
    from olp_core.simulate import record_program, robot_simulator

    sim = robot_simulator(model, mount, cell, motion, seams)
    home = sim.solver.home()
    out = record_program(sim, program, np.asarray(home, float), TrajectoryRecorder(home), on_seam=on_seam)
    touched = {st.seam for st in program.steps if st.kind == "touch"}
    return [_seam_plan(res, reversed_.get(res.seam, False), res.seam in touched) for res in out["seams"]]
