"""Simulating robot programs: the public API shared by the ``check`` stage and controller emulators.

Everything a plugin needs to move a robot exactly as the checker does lives here (see
``docs/simulation.md``):

- :class:`~olp_core.domain.MotionSettings` — how motion is planned: accelerations, IK
  grid, singularity threshold, gantry station rules (the plan stage records the ones it
  planned with in ``plan.json``; the check stage verifies with them);
- :func:`robot_solver` — a :class:`~olp_core.kinematics.solver.RobotSolver` for one robot of
  a cell with those settings (optionally with its own Pinocchio data, for a thread);
- :func:`program_simulator` — a :class:`ProgramSimulator` (one configuration per seam,
  via points above the seams) for a solver and a :class:`~olp_core.motion.planner.MotionPlanner`;
- :func:`robot_simulator` — solver, planner and simulator of one robot of a cell at once;
- :func:`record_program`, :func:`blocks_of_program`, :func:`pose_of_point`,
  :func:`tcp_poses_of_samples`, :data:`CONTACT_KINDS`, :class:`SeamResult` — simulating
  a neutral program into a :class:`~olp_core.motion.planner.TrajectoryRecorder`;
- :func:`point_configurations` — the configuration the simulation reaches at each point of
  a program (what a writer whose language carries configurations writes);
- :func:`collision_probe` — a :class:`CollisionProbe`: collisions and clearances of one
  robot with a block (and itself) at one configuration or along a path;
- :class:`~olp_core.collision.clearance.Clearances` — minimum clearances per body (mm);
- :func:`collision_world`, :func:`path_clearance`, :func:`clearance_issues_at` — the check
  stage's collision sweep with clearances per body for a planner: violations (sample
  ranges, pair, distance, required clearance, mm) along a path or at one configuration;
- :func:`configurations_proven_free` — which of many configurations the compiled bounds
  alone prove free of violations (one call), so :func:`clearance_issues_at` is asked at
  the others only;
- :data:`INTERPOLATION_S` (5 ms) and :data:`SAMPLE_S` (16 ms): the controller's clocks.

Units: mm, mm/s, degrees; joint values in the controller convention (deg, mm for the
gantry's linear axes) unless a name says ``urdf``.

Importing this module imports numpy (not pinocchio or fcl): import it inside the functions
that use it, not at a plugin module's top.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

from olp_core.check.program_motion import (
    CONTACT_KINDS,
    ProgramSimulator,
    SeamResult,
    blocks_of_program,
    pose_of_point,
    record_program,
    tcp_poses_of_samples,
)
from olp_core.collision.clearance import Clearances
from olp_core.domain.plan import MotionSettings
from olp_core.kinematics.gantry import GantryRule
from olp_core.kinematics.solver import RobotSolver
from olp_core.motion.trajectory import INTERPOLATION_S, SAMPLE_S

if TYPE_CHECKING:
    from olp_core.domain import Block, Cell, NeutralProgram, Placement, RobotMount, Seam, SeamPlan
    from olp_core.motion.planner import MotionPlanner
    from olp_core.robots import RobotModel

__all__ = [
    "CONTACT_KINDS", "INTERPOLATION_S", "SAMPLE_S", "Clearances", "CollisionProbe", "GantryRule", "MotionSettings",
    "ProgramSimulator", "RobotSolver", "SeamResult", "blocks_of_program", "clearance_issues_at", "collision_probe",
    "collision_world", "configurations_proven_free", "path_clearance", "point_configurations", "pose_of_point",
    "program_simulator", "record_program", "robot_simulator", "robot_solver", "tcp_poses_of_samples",
]


def _gantry_params(settings: MotionSettings) -> dict[str, float]:
    """The :class:`GantryRule` parameters of ``settings``: ``standoff_mm``, ``height_mm``, ``zone_margin_mm``."""
    return {"standoff_mm": settings.gantry_standoff_mm, "height_mm": settings.gantry_height_mm,
            "zone_margin_mm": settings.gantry_zone_margin_mm}


def robot_solver(robot: "RobotModel", mount: "RobotMount | None" = None, cell: "Cell | None" = None,
                 settings: MotionSettings | None = None, *, singular_below: float | None = None,
                 own_kinematics: bool = False) -> RobotSolver:
    """The solver of one robot of ``cell`` (IK of poses in {W}, gantry station rule).

    Parameters
    ----------
    robot : RobotModel
    mount : RobotMount, optional
        Where the robot is (``base``, ``zone``, ``home_deg``).
    cell : Cell, optional
        For the gantry's spans.
    settings : MotionSettings, optional
        Default: ``MotionSettings()`` (the plan stage's defaults).
    singular_below : float, optional
        Overrides ``settings.singular_below`` (a controller may stop later than the checker plans).
    own_kinematics : bool
        Give the solver a Pinocchio model and data of its own instead of the model's shared
        one: needed when several solvers of one model run in parallel threads.
    """
    from olp_core.kinematics.chain import Kinematics

    s = settings or MotionSettings()
    return RobotSolver(robot, mount, cell, s.singular_below if singular_below is None else singular_below,
                       _gantry_params(s), kinematics=Kinematics(robot) if own_kinematics else None)


def program_simulator(solver: RobotSolver, planner: "MotionPlanner", settings: MotionSettings | None = None,
                      seams: "dict[str, Seam] | None" = None, max_candidates: int = 24) -> ProgramSimulator:
    """A :class:`ProgramSimulator` for ``solver`` and ``planner`` trying ``settings``'
    gantry stations per seam; ``seams`` (id → Seam) names the points in its issues."""
    s = settings or MotionSettings()
    return ProgramSimulator(solver, planner, dict(seams or {}), max_candidates=max_candidates,
                            stations_mm=[tuple(x) for x in s.gantry_stations_mm],
                            touch_aligned_heading=s.gantry_touch_aligned)


def robot_simulator(robot: "RobotModel", mount: "RobotMount", cell: "Cell", settings: MotionSettings | None = None,
                    seams: "dict[str, Seam] | None" = None) -> ProgramSimulator:
    """The simulator of one robot of ``cell`` as the plan and check stages use it: its
    :func:`robot_solver`, a :class:`~olp_core.motion.planner.MotionPlanner` (the model's
    joint speeds, the gantry's linear axes at the cell's travel speed, ``settings``'
    ``accel_mm_s2`` and ``path_step_mm``) and :func:`program_simulator` over them."""
    from olp_core.motion.planner import MotionPlanner

    s = settings or MotionSettings()
    solver = robot_solver(robot, mount, cell, s)
    vmax = solver.kin.vmax.copy()
    if solver.gantry is not None and cell.gantry is not None:
        vmax[:3] = cell.gantry.speed_mm_s  # the cell's travel speed of the linear axes
    planner = MotionPlanner(solver, vmax=vmax, accel_mm_s2=s.accel_mm_s2, path_step_mm=s.path_step_mm, exact=False)
    return program_simulator(solver, planner, s, seams)


class _EndsOnly:
    """A recorder that keeps nothing: :func:`point_configurations` needs the moves' ends only."""

    def add(self, move: Any, **_: Any) -> None:
        pass


def point_configurations(sim: ProgramSimulator, program: "NeutralProgram", home: Any = None,
                         choices: "dict[str, SeamPlan] | None" = None) -> "dict[str, Any]":
    """The configuration (controller convention, (n,) numpy array: deg, mm for a gantry's
    linear axes) at each point of ``program``, simulated exactly as the check stage
    simulates it: :func:`record_program` from ``home`` (default ``sim.solver.home()``)
    with ``choices`` (seam id → the plan's :class:`~olp_core.domain.SeamPlan`; None: the
    simulator chooses, as the check does for a plan without them).

    Keys are the program's point names: each point a move ends at, and the via point of
    each circular move (the configuration where the arc passes it, from the move's IK grid).
    A point reached more than once (a hole's start and end, J6 a turn apart) maps to its
    first arrival, as a writer that defines each point once writes it. A point the
    simulation does not reach (a seam no configuration reaches, a via point without a
    configuration) is absent.
    """
    import numpy as np

    q_home = sim.solver.home() if home is None else np.asarray(home, float)
    out = record_program(sim, program, q_home, _EndsOnly(), choices=choices or None)  # type: ignore[arg-type]
    found: dict[str, Any] = {}
    for i in sorted(out["step_q"]):
        st = program.steps[i]
        if st.kind == "move_circular" and st.via is not None and i in out["circle_via_q"]:
            found.setdefault(st.via, out["circle_via_q"][i])
        if st.point is not None and st.kind in ("move_joint", "move_linear", "move_circular"):
            found.setdefault(st.point, out["step_q"][i])
    return found


class CollisionProbe:
    """Collisions and clearances of one robot against a block and itself, one configuration
    or one path at a time, on the check stage's fast path (compiled lower bounds, python-fcl
    only for the near pairs) with the same clearances per body
    (:class:`~olp_core.collision.clearance.Clearances`).

    Build it with :func:`collision_probe`; :meth:`issues_at` answers for a configuration,
    :meth:`violations_at` and :meth:`path_clearance` give the structured violations.
    """

    def __init__(self, world: Any, robot_name: str) -> None:
        self.world = world
        self.robot_name = robot_name

    def violations_at(self, q_urdf: Sequence[float], *, tip_may_touch: bool | None = None,
                      sensing: bool = False) -> list[Any]:
        """:func:`clearance_issues_at` of this probe's robot at URDF values ``q_urdf``."""
        return clearance_issues_at(self, self.robot_name, q_urdf, tip_may_touch=tip_may_touch, sensing=sensing)

    def free_at(self, q_samples_urdf: Any, *, sensing: bool = False) -> Any:
        """:func:`configurations_proven_free` of this probe's robot: bools (n,), True where
        :meth:`issues_at` (with the same ``sensing``) is proven to find nothing."""
        return configurations_proven_free(self, self.robot_name, q_samples_urdf, sensing=sensing)

    def path_clearance(self, q_samples_urdf: Any, contact_mask: Any = None) -> list[Any]:
        """:func:`path_clearance` of this probe's robot."""
        return path_clearance(self, self.robot_name, q_samples_urdf, contact_mask)

    def issues_at(self, q_urdf: Sequence[float], *, sensing: bool = False) -> list[Any]:
        """The violations at URDF joint values ``q_urdf`` (deg; mm for prismatic joints) as
        :class:`~olp_core.stages.PointIssue` (reason ``collision``, ``self_collision``,
        ``clearance``), touching pairs first; each has a one-line ``detail``. The torch tip
        may touch the plates while the TCP is within the probe's tip tolerance of one (a
        torch at a seam or a touch point)."""
        from olp_core.collision.world import REASONS
        from olp_core.stages import PointIssue

        found = sorted(self.violations_at(q_urdf, sensing=sensing), key=lambda v: not v.touching)
        return [PointIssue(seam=None, reason=REASONS[v.kind] if v.touching else "clearance", detail=v.detail)
                for v in found]


def _world_of(world_or_probe: Any) -> Any:
    return world_or_probe.world if isinstance(world_or_probe, CollisionProbe) else world_or_probe


def collision_world(block: "Block | None", cell: "Cell", robot_model: Any, *, clearance_mm: Any = None,
                    tip_tolerance_mm: float = 2.0) -> Any:
    """The collision world of a cell, as the check stage builds it: ``block`` (meshes in
    {O}, mm) at ``cell.placement`` and the cell's robots (``robot_model(name)`` gives a
    model, e.g. ``ctx.robot_model``), with ``clearance_mm`` (a
    :class:`~olp_core.collision.clearance.Clearances`, a mapping of its fields, a number
    for all, or None for the defaults). None when python-fcl is not installed. Pass it to
    :func:`path_clearance` and :func:`clearance_issues_at`."""
    try:
        from olp_core.collision.clearance import Clearances
        from olp_core.collision.world import CollisionOptions, CollisionWorld
    except ImportError:
        return None
    clr = clearance_mm if isinstance(clearance_mm, Clearances) else \
        Clearances() if clearance_mm is None else Clearances.model_validate(clearance_mm)
    opts = CollisionOptions(tip_tolerance_mm=tip_tolerance_mm, clearance_mm=clr)
    return CollisionWorld.for_cell(block, cell, robot_model, opts)


def path_clearance(world_or_probe: Any, robot: str, q_samples_urdf: Any, contact_mask: Any = None) -> list[Any]:
    """Every sample of a path of ``robot`` checked against the block and itself with the
    world's clearances per body: a list of
    :class:`~olp_core.check.clearance_query.Violation` (``first``/``last`` sample index,
    ``kind`` block/self/robot, bodies ``a``/``b``, ``distance_mm`` the smallest measured,
    0 when touching, ``required_mm``, a one-line ``detail``), in order of ``first``.

    ``world_or_probe``: a :func:`collision_world` or a :class:`CollisionProbe`;
    ``q_samples_urdf`` (n, dof): URDF joint values, deg / mm (``Kinematics.to_urdf``);
    ``contact_mask`` (n bools): the samples where the torch tip is meant to touch (weld,
    touch search, last approach and first retreat: it is left out there); default none.
    Each sample is tested or proven free by conservative advancement, samples in violation
    all tested: the ranges are exact; a range never spans a change of ``contact_mask``.
    """
    from olp_core.check.clearance_query import path_violations

    return path_violations(_world_of(world_or_probe), robot, q_samples_urdf, contact_mask)


def clearance_issues_at(world_or_probe: Any, robot: str, q_urdf: Sequence[float], *,
                        tip_may_touch: bool | None = None, sensing: bool = False) -> list[Any]:
    """The violations (:class:`~olp_core.check.clearance_query.Violation`, sample 0) of
    ``robot`` at one configuration ``q_urdf`` (URDF, deg / mm). ``tip_may_touch``: True
    leaves the torch tip out, False checks it as any body, None (the controller's rule)
    lets it touch while the TCP is within the world's tip tolerance of a plate. ``sensing``: the
    configuration is on a touch search (the gas nozzle keeps ``Clearances.nozzle_sensing_mm``)."""
    from olp_core.check.clearance_query import violations_at

    return violations_at(_world_of(world_or_probe), robot, q_urdf, tip_may_touch=tip_may_touch, sensing=sensing)


def configurations_proven_free(world_or_probe: Any, robot: str, q_samples_urdf: Any, *,
                               tip_may_touch: bool | None = None, sensing: bool = False) -> Any:
    """Which of many configurations of ``robot`` the compiled lower bounds alone prove
    free, in one call: bools (n,) for ``q_samples_urdf`` (n, dof; URDF, deg / mm), True
    where :func:`clearance_issues_at` with the same ``tip_may_touch`` and ``sensing`` is
    proven to return nothing (every geometry–plate and self-pair bound clears its
    clearance, so no pair is left for fcl), False where it must be asked (the bounds are
    conservative: False says nothing about a violation). A caller that checks many
    samples (a controller emulator) asks :func:`clearance_issues_at` only at the False
    rows and gets the same answers at a small part of the cost."""
    from olp_core.check.clearance_batch import free_configurations

    return free_configurations(_world_of(world_or_probe), robot, q_samples_urdf, tip_may_touch=tip_may_touch,
                               sensing=sensing)


def collision_probe(robot_name: str, robot: "RobotModel", mount: "RobotMount | None", block: "Block | None",
                    placement: "Placement | None", *, tip_tolerance_mm: float,
                    clearance_mm: Any = None) -> CollisionProbe | None:
    """A :class:`CollisionProbe` for robot ``robot_name`` (model ``robot``, at ``mount``)
    against ``block`` (its meshes in {O}, mm) placed at ``placement`` in {W}; ``block``
    None: self-collision only. ``tip_tolerance_mm``: the torch tip may touch a plate
    while the TCP is this close to one, mm. ``clearance_mm``: the clearances per body
    (as :func:`collision_world`; default the check stage's defaults). None when collision
    checking (python-fcl) is not installed."""
    try:
        from olp_core.collision.clearance import Clearances
        from olp_core.collision.robot_instance import robot_instance_from_model, world_from_mount
        from olp_core.collision.world import CollisionOptions, CollisionWorld
    except ImportError:
        return None
    clr = clearance_mm if isinstance(clearance_mm, Clearances) else \
        Clearances() if clearance_mm is None else Clearances.model_validate(clearance_mm)
    opts = CollisionOptions(tip_tolerance_mm=tip_tolerance_mm, robot_robot=False, clearance_mm=clr)
    inst = robot_instance_from_model(robot_name, robot, world_from_mount(mount), torch_radius_mm=opts.torch_radius_mm,
                                     tip_radius_mm=opts.tip_radius_mm, tip_length_mm=opts.tip_length_mm,
                                     nozzle_radius_mm=opts.nozzle_radius_mm, nozzle_length_mm=opts.nozzle_length_mm)
    return CollisionProbe(CollisionWorld(block, [inst], placement, opts), robot_name)
