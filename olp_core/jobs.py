"""Job files: YAML, safe-loaded, validated by pydantic with unknown keys rejected.

A job names registered implementations (``use: tribon``), never import paths. Paths
inside a job are relative to the job file's folder.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from olp_core.domain.cell import Cell
from olp_core.errors import JobFileError

STAGE_ORDER = ("read", "classify", "sequence", "check", "write", "link", "scene")
NEEDS = {
    "classify": ("read",),
    "sequence": ("classify",),
    "check": ("sequence",),
    "write": ("sequence",),
    "link": ("write",),
    "scene": ("classify",),
}


class StageSpec(BaseModel):
    """One stage of a job: which stage, which registered implementation, its options.

    ``input`` is the stage's input file (the CAD file for ``read``), relative to the
    job file.
    """

    model_config = ConfigDict(extra="forbid")

    stage: str
    use: str
    input: str | None = None
    options: dict[str, Any] = Field(default_factory=dict)

    @field_validator("stage")
    @classmethod
    def _known_stage(cls, v: str) -> str:
        if v not in STAGE_ORDER:
            raise ValueError(f"unknown stage {v!r}; stages are {', '.join(STAGE_ORDER)}")
        return v

    def __str__(self) -> str:
        return f"{self.stage}: {self.use}"


class Job(BaseModel):
    """A job file."""

    model_config = ConfigDict(extra="forbid")

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
    description: str = ""
    seed: int = 0
    cell: Cell
    stages: list[StageSpec] = Field(min_length=1)
    plan: dict[str, Any] = Field(default_factory=dict)
    """Options of the program planner (:class:`olp_core.planning.PlanOptions`): clearance,
    travel speed, touch sensing; validated before anything runs."""
    output: str | None = None
    """Output folder, relative to the job file; default ``out/<name>`` in the working folder."""

    @field_validator("stages")
    @classmethod
    def _order(cls, stages: list[StageSpec]) -> list[StageSpec]:
        names = [s.stage for s in stages]
        seen: set[str] = set()
        for i, n in enumerate(names):
            if n in seen:
                raise ValueError(f"stage {n!r} appears twice")
            seen.add(n)
            for need in NEEDS.get(n, ()):
                if need not in names[:i]:
                    raise ValueError(f"stage {n!r} needs a {need!r} stage before it")
        order = [STAGE_ORDER.index(n) for n in names]
        if order != sorted(order):
            raise ValueError(f"stages must run in the order {' → '.join(STAGE_ORDER)}")
        if names and names[0] == "read" and not stages[0].input:
            raise ValueError("the 'read' stage needs an 'input' file")
        return stages

    def stage(self, name: str) -> StageSpec | None:
        for s in self.stages:
            if s.stage == name:
                return s
        return None


class LoadedJob(BaseModel):
    """A validated job with where it came from."""

    model_config = ConfigDict(arbitrary_types_allowed=True)

    job: Job
    path: Path
    lines: dict[tuple, int] = Field(default_factory=dict)

    @property
    def folder(self) -> Path:
        return self.path.parent

    def resolve(self, relative: str) -> Path:
        """A path from the job resolved against the job file's folder."""
        p = Path(relative)
        return p if p.is_absolute() else (self.folder / p)

    def line_of(self, loc: tuple) -> int | None:
        """The line of the longest prefix of ``loc`` that has one."""
        for n in range(len(loc), -1, -1):
            if tuple(loc[:n]) in self.lines:
                return self.lines[tuple(loc[:n])]
        return None


def _line_map(node: yaml.Node, path: tuple = ()) -> dict[tuple, int]:
    out = {path: node.start_mark.line + 1}
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            key = k.value
            out[path + (key,)] = k.start_mark.line + 1
            for sub, line in _line_map(v, path + (key,)).items():
                out.setdefault(sub, line)
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            out.update(_line_map(v, path + (i,)))
    return out


def format_loc(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top)"


def load_job(path: str | Path) -> LoadedJob:
    """Read and validate a job file (structure only; options are validated against
    the registry by :func:`olp_core.validate.validate_job`).

    Raises :class:`JobFileError` naming the file, the line and the key path.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise JobFileError("job file not found", path=path) from None
    except OSError as exc:
        raise JobFileError(f"cannot read job file: {exc.strerror}", path=path) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise JobFileError(f"not UTF-8 text (byte {exc.start})", path=path) from None
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        col = mark.column + 1 if mark else None
        raise JobFileError(f"invalid YAML: {exc.problem or exc.context}", path=path, line=line, column=col) from None
    except yaml.YAMLError as exc:
        raise JobFileError(f"invalid YAML: {exc}", path=path) from None
    if not isinstance(data, dict):
        raise JobFileError("expected a mapping with name, cell and stages", path=path, line=1)
    lines = _line_map(node) if node is not None else {}
    try:
        job = Job.model_validate(data)
    except ValidationError as exc:
        problems = [JobProblem.from_pydantic(e, lines) for e in exc.errors()]
        raise JobValidationError(path, problems) from None
    return LoadedJob(job=job, path=path, lines=lines)


class JobProblem(BaseModel):
    """One problem in a job: key path (``stages[2].options.population``), line, message."""

    loc: str
    line: int | None
    message: str

    @classmethod
    def from_pydantic(cls, err: dict, lines: dict[tuple, int]) -> "JobProblem":
        loc = tuple(err.get("loc", ()))
        line = None
        for n in range(len(loc), -1, -1):
            if tuple(loc[:n]) in lines:
                line = lines[tuple(loc[:n])]
                break
        msg = err.get("msg", "invalid").removeprefix("Value error, ")
        if err.get("type") == "extra_forbidden":
            msg = "unknown key"
        elif err.get("type") == "missing":
            msg = "required key missing"
        return cls(loc=format_loc(loc), line=line, message=msg)


class JobValidationError(JobFileError):
    """A job did not validate; carries every problem found."""

    def __init__(self, path: Path, problems: list[JobProblem]) -> None:
        self.problems = problems
        first = problems[0]
        more = f" (and {len(problems) - 1} more problem{'s' if len(problems) > 2 else ''})" if len(problems) > 1 else ""
        super().__init__(f"{first.loc}: {first.message}{more}", path=path, line=first.line)
