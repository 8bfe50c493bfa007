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
  ``implementation(options)`` and calls its stage method.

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
    "olp_register_geometry_classifiers",
    "olp_register_sequencers",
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
        :class:`olp_core.stages.CadReader`. ``cls(options).read(path, ctx)`` receives
        the CAD file's path and a :class:`~olp_core.context.StageContext` and returns an
        :class:`olp_core.domain.Block` in the object frame {O}, mm. ``cls.sniff(head)``
        receives the file's first 4 KiB as bytes and returns True when it recognises
        the format (used by ``olp inspect`` without ``--reader``). Bad input raises
        :class:`olp_core.errors.CadFileError` with file, line and column.
    """


@hookspec
def olp_register_geometry_classifiers(register: Register) -> None:
    """Register geometry classifiers (stage ``classify``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.GeometryClassifier`. ``cls(options).classify(block, ctx)``
        receives the :class:`~olp_core.domain.Block` and returns a
        :class:`~olp_core.domain.SeamSet`: one :class:`~olp_core.domain.Seam` per weld
        with its simple-geometry class, torch case and teaching points in {W} (mm, deg).
    """


@hookspec
def olp_register_sequencers(register: Register) -> None:
    """Register sequencers (stage ``sequence``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.Sequencer`. ``cls(options).sequence(seams, ctx)``
        receives the :class:`~olp_core.domain.SeamSet` (and the cell in ``ctx.cell``,
        the seed in ``ctx.seed``) and returns a :class:`~olp_core.domain.Sequence`:
        every seam exactly once, assigned to one robot, with its direction. The same
        inputs and seed must give the same sequence.
    """


@hookspec
def olp_register_checkers(register: Register) -> None:
    """Register checkers (stage ``check``): reachability, collision, motion timing.

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.Checker`. ``cls(options).check(ctx)`` reads the
        block, seams and sequence from ``ctx.state`` and returns a
        :class:`~olp_core.stages.CheckReport`. Problems found (unreachable points,
        collisions) are reported in it, not raised.
    """


@hookspec
def olp_register_program_writers(register: Register) -> None:
    """Register program writers (stage ``write``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.ProgramWriter`. ``cls(options).write(programs, ctx)``
        receives the list of :class:`~olp_core.domain.NeutralProgram` (one per robot
        with seams), writes files only through ``ctx.output_path(...)`` and returns a
        :class:`~olp_core.domain.ProgramSet`. Same input → byte-identical files.
    """


@hookspec
def olp_register_controller_links(register: Register) -> None:
    """Register controller links (stage ``link``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.ControllerLink`. ``cls(options).send(programs, ctx)``
        receives the :class:`~olp_core.domain.ProgramSet` of the write stage, transfers
        the files to the controller(s), runs them when the link can, and returns a
        :class:`~olp_core.stages.LinkReport`. A controller that never answers raises
        :class:`olp_core.errors.ControllerError`.
    """


@hookspec
def olp_register_scene_exporters(register: Register) -> None:
    """Register scene exporters (stage ``scene``).

    :param register: call ``register(name, cls)`` with ``cls`` a subclass of
        :class:`olp_core.stages.SceneExporter`. ``cls(options).export(ctx)`` reads what
        it needs from ``ctx.state``, writes files through ``ctx.output_path(...)`` and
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
def olp_before_stage(stage: "StageSpec", ctx: "StageContext") -> None:
    """Called right before a stage runs, after its options were validated.

    :param stage: the job's stage entry (``stage``, ``use``, ``options``).
    :param ctx: the run's context; ``ctx.state`` holds the artifacts so far.
    """


@hookspec
def olp_after_stage(stage: "StageSpec", ctx: "StageContext", artifact: "BaseModel", seconds: float) -> None:
    """Called after a stage succeeded, before its artifact is saved.

    :param stage: the job's stage entry.
    :param ctx: the run's context.
    :param artifact: the stage's result (already stored in ``ctx.state``).
    :param seconds: wall time the stage took.
    """


@hookspec
def olp_on_stage_error(stage: "StageSpec", ctx: "StageContext", error: BaseException) -> None:
    """Called when a stage raised; the signature of ``olp_before_stage`` plus the error.

    :param stage: the job's stage entry.
    :param ctx: the run's context.
    :param error: the exception the stage raised (it is re-raised as a
        :class:`olp_core.errors.StageError` after this hook).
    """
