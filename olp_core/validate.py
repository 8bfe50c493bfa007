"""Validating a job against the registry before anything runs."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from olp_core.errors import UnknownImplementationError
from olp_core.jobs import JobProblem, JobValidationError, LoadedJob, StageSpec, format_loc
from olp_core.plugins import Plugins, kind_for_stage
from olp_core.registry import Entry


@dataclass(frozen=True)
class BoundStage:
    """A job stage bound to its registered implementation and validated options."""

    spec: StageSpec
    index: int
    entry: Entry
    options: BaseModel

    def instantiate(self) -> Any:
        return self.entry.impl(self.options)


@dataclass(frozen=True)
class ValidJob:
    loaded: LoadedJob
    stages: list[BoundStage]
    overrides: Any = None
    """The job's :class:`~olp_core.overrides.Overrides` (its ``overrides:`` file), or None."""


def _problem(loaded: LoadedJob, loc: tuple, message: str) -> JobProblem:
    return JobProblem(loc=format_loc(loc), line=loaded.line_of(loc), message=message)


def job_problems(loaded: LoadedJob, plugins: Plugins) -> tuple[list[JobProblem], list[BoundStage]]:
    """Every problem of ``loaded`` against the registry: unknown implementations (with the
    registered choices), options that do not validate, missing input files, unknown robot
    models. Returns the problems and the bound stages."""
    problems: list[JobProblem] = []
    bound: list[BoundStage] = []
    job = loaded.job
    reg = plugins.registry
    for i, spec in enumerate(job.stages):
        kind = kind_for_stage(spec.stage)
        assert kind is not None  # the Job model checked the stage name
        try:
            entry = reg.get(kind.name, spec.use)
        except UnknownImplementationError as exc:
            problems.append(_problem(loaded, ("stages", i, "use"), exc.message))
            continue
        try:
            opts = entry.impl.Options.model_validate(spec.options)
        except ValidationError as exc:
            for err in exc.errors():
                loc = ("stages", i, "options", *err.get("loc", ()))
                msg = ("unknown option" if err.get("type") == "extra_forbidden"
                       else err.get("msg", "invalid").removeprefix("Value error, "))
                problems.append(_problem(loaded, loc, f"{msg} (options of {kind.label} {spec.use!r})"))
            continue
        if spec.input is not None:
            p = loaded.resolve(spec.input)
            if not p.is_file():
                problems.append(_problem(loaded, ("stages", i, "input"), _not_an_input_file(p)))
        bound.append(BoundStage(spec, i, entry, opts))
    for i, robot in enumerate(job.cell.robots):
        if robot.model not in reg.names("robot_model"):
            choices = ", ".join(reg.names("robot_model")) or "none"
            problems.append(_problem(loaded, ("cell", "robots", i, "model"),
                                     f"no robot model named {robot.model!r}; registered: {choices}"))
        elif robot.home_deg is not None:
            model = reg.get("robot_model", robot.model).impl()
            if len(robot.home_deg) != model.dof:
                problems.append(_problem(loaded, ("cell", "robots", i, "home_deg"),
                                         f"expected {model.dof} joint value{'s' if model.dof != 1 else ''} "
                                         f"({', '.join(model.joint_names)}) for model {robot.model!r}, "
                                         f"got {len(robot.home_deg)}"))
    return problems, bound


def validate_job(loaded: LoadedJob, plugins: Plugins) -> ValidJob:
    """Validate ``loaded`` completely; raise :class:`JobValidationError` listing every problem."""
    problems, bound = job_problems(loaded, plugins)
    if problems:
        raise JobValidationError(loaded.path, problems)
    overrides = None
    if loaded.job.overrides:
        from olp_core.overrides import load_overrides

        if "classify" not in [b.spec.stage for b in bound]:
            raise JobValidationError(loaded.path, [_problem(loaded, ("overrides",), "an overrides file edits the "
                                                            "classifier's seams: expected a 'classify' stage")])
        overrides = load_overrides(loaded.resolve(loaded.job.overrides))
    return ValidJob(loaded, bound, overrides)


def _not_an_input_file(p: "Path") -> str:
    """Why ``p`` (not a regular file) cannot be a stage's input: missing, a folder, a FIFO, a device."""
    from olp_core.errors import UserInputError
    from olp_core.limits import check_regular_file

    try:
        check_regular_file(p, what="an input file")
    except UserInputError as exc:
        if exc.message != "file not found":
            return f"input {p}: {exc.message}"  # was 'input file not found' for /dev/zero or a FIFO
    return f"input file not found: {p}"
