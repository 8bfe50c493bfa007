"""The plugin contract of olp.

A plugin is a module (or object) with functions marked ``@olp_core.hookimpl`` whose
names are the hooks below. Registration hooks hand the plugin a ``register``
callback; call it once per implementation::

    @hookimpl
    def olp_register_cad_readers(register):
        register("tribon", TribonReader)

``register(name, implementation)`` takes

- ``name``: the name jobs use (``use: tribon``); letters, digits, ``-`` and ``_``;
- ``implementation``: a class derived from the stage's base class in
  :mod:`olp_core.stages` with a nested pydantic ``Options`` model. olp validates the
  job's ``options`` against ``Options`` before any stage runs, then constructs
  ``implementation(options)`` and calls ``run(inputs, ctx)``: ``inputs`` is the stage's
  frozen ``…Inputs`` dataclass holding exactly the artifacts the stage receives (the
  stage table, :data:`olp_core.pipeline.STAGES`, lists them), ``ctx`` a
  :class:`~olp_core.context.StageContext`. It returns the stage's artifact. It may
  override ``report_sections(artifact)`` to add its own rows to the report.

A (kind, name) registered twice is an error naming both plugins.

Lifecycle hooks (``olp_before_stage``, ``olp_after_stage``, ``olp_on_stage_error``)
see every stage of every run; their return values are ignored.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable

import pluggy

if TYPE_CHECKING:
    import typer
    from pydantic import BaseModel

    from olp_core.context import StageContext
    from olp_core.jobs import StageSpec

__all__ = [
    "hookspec",
    "olp_register_cad_readers",
    "olp_register_arrangers",
    "olp_register_geometry_classifiers",
    "olp_register_sequencers",
    "olp_register_planners",
    "olp_register_checkers",
    "olp_register_program_writers",
    "olp_register_controller_links",
    "olp_register_scene_exporters",
    "olp_register_robot_models",
    "olp_register_commands",
    "olp_before_stage",
    "olp_after_stage",
    "olp_on_stage_error",
]

hookspec = pluggy.HookspecMarker("olp")

Register = Callable[[str, Any], None]

# --------------------------------------------------------------------------------------
# Registration: one hook per stage kind
# --------------------------------------------------------------------------------------


@hookspec
def olp_register_cad_readers(register: Register) -> None:
    """Register CAD readers (stage ``read``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.CadReader`. ``cls(options).run(inputs, ctx)`` receives
        :class:`~olp_core.stages.ReadInputs` (``path``: the CAD file) and returns an
        :class:`olp_core.domain.Block` in the object frame {O}, mm. The stage runs it once
        per block of the job (``blocks:``, each with its own options) and delivers the
        :class:`~olp_core.domain.BlockSet` (the stage's artifact ``cad``). ``cls.sniff(head)``
        receives the file's first 4 KiB as bytes and returns True when it recognises
        the format (used by ``olp inspect`` without ``--reader``). Bad input raises
        :class:`olp_core.errors.CadFileError` with file, line and column.
    """


@hookspec
def olp_register_arrangers(register: Register) -> None:
    """Register block arrangers (stage ``arrange``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.Arranger`. ``cls(options).run(inputs, ctx)`` receives
        :class:`~olp_core.stages.ArrangeInputs` (``cad``: the
        :class:`~olp_core.domain.BlockSet` the read stage read, each block in its own {O}
        with the job's placement and marker file) and returns the floor, one
        :class:`olp_core.domain.Block` (its {O} the floor frame, ids ``NAME.ID``,
        ``members`` the placed blocks, ``left_off`` the others); it builds it with
        :func:`olp_core.floor.place.placed_floor` (markers, merge, layout check). A job of
        one ``input`` file gets its block unchanged. A job without an ``arrange`` stage
        runs the built-in ``as-given``.
    """


@hookspec
def olp_register_geometry_classifiers(register: Register) -> None:
    """Register geometry classifiers (stage ``classify``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.GeometryClassifier`. ``cls(options).run(inputs, ctx)``
        receives :class:`~olp_core.stages.ClassifyInputs` (``block``) and returns a
        :class:`~olp_core.domain.SeamSet`: one :class:`~olp_core.domain.Seam` per weld
        with its simple-geometry class, torch case and teaching points in {W} (mm, deg).
    """


@hookspec
def olp_register_sequencers(register: Register) -> None:
    """Register sequencers (stage ``sequence``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.Sequencer`. ``cls(options).run(inputs, ctx)`` receives
        :class:`~olp_core.stages.SequenceInputs` (``seams``; the cell is ``ctx.cell``,
        the seed ``ctx.seed``) and returns a :class:`~olp_core.domain.Sequence`: every
        seam exactly once, assigned to one robot, with its direction. The same inputs
        and seed must give the same sequence.
    """


@hookspec
def olp_register_planners(register: Register) -> None:
    """Register planners (stage ``plan``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.Planner`. ``cls(options).run(inputs, ctx)`` receives
        :class:`~olp_core.stages.PlanInputs` (``block``, ``seams``, ``sequence``) and
        returns a :class:`~olp_core.domain.Plan`: per robot the
        :class:`~olp_core.domain.NeutralProgram` (every step) and, per seam visit, the
        gantry mode and station and the approach configuration (IK branch); the seams
        it leaves out, with their reasons. Same inputs → the same plan.
    """


@hookspec
def olp_register_checkers(register: Register) -> None:
    """Register checkers (stage ``check``): reachability, collision, motion timing.

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.Checker`. ``cls(options).run(inputs, ctx)`` receives
        :class:`~olp_core.stages.CheckInputs` (``block``, ``seams``, ``sequence``,
        ``plan``), verifies
        the plan as planned (it does not plan again) and returns a
        :class:`~olp_core.stages.CheckReport`. Problems found (unreachable points,
        collisions) are reported in it, not raised.
    """


@hookspec
def olp_register_program_writers(register: Register) -> None:
    """Register program writers (stage ``write``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.ProgramWriter`. ``cls(options).run(inputs, ctx)``
        receives :class:`~olp_core.stages.WriteInputs` (``plan``: its programs are
        written; ``seams``: their welding data), writes files only through
        ``ctx.output_path(...)`` and returns a :class:`~olp_core.domain.ProgramSet`.
        Same input → byte-identical files.
    """


@hookspec
def olp_register_controller_links(register: Register) -> None:
    """Register controller links (stage ``link``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.ControllerLink`. ``cls(options).run(inputs, ctx)``
        receives :class:`~olp_core.stages.LinkInputs` (``programs``: the write stage's
        :class:`~olp_core.domain.ProgramSet`; ``block``), transfers the files to the
        controller(s), runs them when the link can, and returns a
        :class:`~olp_core.stages.LinkReport`. A controller that never answers raises
        :class:`olp_core.errors.ControllerError`.
    """


@hookspec
def olp_register_scene_exporters(register: Register) -> None:
    """Register scene exporters (stage ``scene``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.SceneExporter`. ``cls(options).run(inputs, ctx)``
        receives :class:`~olp_core.stages.SceneInputs` (``block``, ``seams``; the
        ``sequence``, ``plan``, ``check`` and ``link`` artifacts when the job has those
        stages, else ``None``), writes files through ``ctx.output_path(...)`` and
        returns a :class:`~olp_core.stages.SceneReport` listing them.
    """


@hookspec
def olp_register_robot_models(register: Register) -> None:
    """Register robot models (not a stage: the cell's ``robots[].model`` names them).

    :param register: call ``register(name, factory)`` with ``factory`` a callable taking
        no arguments and returning an :class:`olp_core.robots.RobotModel` (URDF text and
        metadata: limits in degrees, speeds in deg/s, accelerations in deg/s², home,
        TCP in mm/deg).
    """


@hookspec
def olp_register_commands(app: "typer.Typer") -> None:
    """Add CLI commands. Called once when the CLI starts.

    :param app: the root :class:`typer.Typer`; add commands or sub-apps to it
        (for example ``olp controller serve dsme``). Commands should only parse
        arguments and call library functions.
    """


# --------------------------------------------------------------------------------------
# Job lifecycle
# --------------------------------------------------------------------------------------


@hookspec
def olp_before_stage(stage: "StageSpec", ctx: "StageContext", state: "BaseModel") -> None:
    """Called right before a stage runs, after its options were validated.

    :param stage: the job's stage entry (``stage``, ``use``, ``options``).
    :param ctx: the run's context.
    :param state: the run's :class:`~olp_core.pipeline.PipelineState`: the artifacts so
        far (read them; do not change them).
    """


@hookspec
def olp_after_stage(stage: "StageSpec", ctx: "StageContext", state: "BaseModel", artifact: "BaseModel",
                    seconds: float) -> None:
    """Called after a stage succeeded, before its artifact is saved.

    :param stage: the job's stage entry.
    :param ctx: the run's context.
    :param state: the run's :class:`~olp_core.pipeline.PipelineState` (the artifact is
        already in it).
    :param artifact: the stage's result.
    :param seconds: wall time the stage took.
    """


@hookspec
def olp_on_stage_error(stage: "StageSpec", ctx: "StageContext", state: "BaseModel", error: BaseException) -> None:
    """Called when a stage raised; the signature of ``olp_before_stage`` plus the error.

    :param stage: the job's stage entry.
    :param ctx: the run's context.
    :param state: the run's :class:`~olp_core.pipeline.PipelineState`.
    :param error: the exception the stage raised (it is re-raised as a
        :class:`olp_core.errors.StageError` after this hook).
    """
