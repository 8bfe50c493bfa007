"""Job files: YAML, safe-loaded, validated by pydantic with unknown keys rejected.

A job names registered implementations (``use: tribon``), never import paths. Paths
inside a job are relative to the job file's folder.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from olp_core.domain.cell import Cell, Placement
from olp_core.domain.floor import BLOCK_NAME_PATTERN
from olp_core.errors import JobFileError, UserInputError
from olp_core.pipeline import stage_names

IMPLIED_ARRANGER = "as-given"
"""The arranger a job without an ``arrange`` stage runs (shown as ``as-given (implied)``)."""


class BlockSpec(BaseModel):
    """One block of a job's ``read`` stage (``blocks:``): its ``name`` (its ids become
    ``NAME.ID``), its CAD ``input`` file, the reader's ``options`` for it (over the stage's
    ``options``), its ``placement`` on the floor (mm, deg; ``z_mm`` the operator's height;
    none: an arranger places it) and its ``markers`` file (the vision sensor's observations).
    Paths are relative to the job file."""

    model_config = ConfigDict(extra="forbid")

    name: str = Field(pattern=BLOCK_NAME_PATTERN)
    input: str
    options: dict[str, Any] = Field(default_factory=dict)
    placement: Placement | None = None
    markers: str | None = None


class StageSpec(BaseModel):
    """One stage of a job: which stage, which registered implementation, its options.

    ``input`` is the stage's input file (the CAD file for ``read``), relative to the
    job file; ``blocks`` (``read`` only, instead of ``input``) lists several blocks
    (:class:`BlockSpec`).
    """

    model_config = ConfigDict(extra="forbid")

    stage: str
    use: str
    input: str | None = None
    blocks: list[BlockSpec] | None = Field(default=None, min_length=1)
    options: dict[str, Any] = Field(default_factory=dict)

    @field_validator("blocks")
    @classmethod
    def _unique_blocks(cls, v: list[BlockSpec] | None) -> list[BlockSpec] | None:
        names = [b.name for b in v or []]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"block names must be unique, repeated: {', '.join(dup)}")
        return v

    def block_options(self, block: BlockSpec) -> dict[str, Any]:
        """The reader's options for ``block``: the stage's ``options`` updated by the block's."""
        return {**self.options, **block.options}

    @field_validator("stage")
    @classmethod
    def _known_stage(cls, v: str) -> str:
        names = stage_names()
        if v not in names:
            raise ValueError(f"unknown stage {v!r}; stages are {', '.join(names)}")
        return v

    def __str__(self) -> str:
        return f"{self.stage}: {self.use}"


class Job(BaseModel):
    """A job file."""

    model_config = ConfigDict(extra="forbid")

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
    description: str = ""
    seed: int = Field(0, ge=0, strict=True, description="random seed: a whole number >= 0")
    cell: Cell
    stages: list[StageSpec] = Field(min_length=1)
    plan: Any = None
    """No longer a job key: the planner's options go in the ``plan`` stage (refused with
    a message saying so)."""
    output: str | None = None
    """Output folder, relative to the job file; default ``out/<name>`` in the working folder."""
    overrides: str | None = Field(None, min_length=1, description="operator edits of the classifier's seams "
                                  "(an overrides file, relative to the job file; olp_core/overrides.py), applied "
                                  "after classify")
    allow_issues: bool = Field(False, strict=True,
                               description="true: a run whose check or controller finds problems (collisions, "
                                           "unreachable points, a program stopped) still exits 0, for exploration; "
                                           "summary.json says ok: false all the same")

    @field_validator("plan")
    @classmethod
    def _plan_moved(cls, v: Any) -> Any:
        raise ValueError("the planner's options moved into the pipeline: remove the job's 'plan:' key and add a "
                         "stage after 'sequence': '- {stage: plan, use: standard, options: {...}}' with the same "
                         "options")

    @field_validator("stages")
    @classmethod
    def _order(cls, stages: list[StageSpec]) -> list[StageSpec]:
        from olp_core.pipeline import requirements, stage_def

        order = stage_names()
        names = [s.stage for s, _ in with_implied_stages(stages)]
        seen: set[str] = set()
        for i, n in enumerate(names):
            if n in seen:
                raise ValueError(f"stage {n!r} appears twice")
            seen.add(n)
            for need, required in requirements(n):
                if required and need not in names[:i]:
                    if need == "arrange" and "arrange" not in [s.stage for s in stages]:
                        need = "read"  # the arrange stage comes with the read stage when the job names none
                    raise ValueError(f"stage {n!r} needs a {need!r} stage before it")
        positions = [order.index(n) for n in names]
        if positions != sorted(positions):
            raise ValueError(f"stages must run in the order {' → '.join(order)}")
        for s in stages:
            takes = stage_def(s.stage).takes_file
            if takes and not s.input and not s.blocks:
                raise ValueError(f"the {s.stage!r} stage needs an 'input' file (or 'blocks:', a list of name, input)")
            if s.input and s.blocks:
                raise ValueError(f"the {s.stage!r} stage takes 'input' (one block) or 'blocks' (several), not both")
            if s.blocks and not takes:
                raise ValueError(f"the {s.stage!r} stage takes no 'blocks': only the stage reading files does")
        return stages

    @model_validator(mode="after")
    def _floor_frame(self) -> "Job":
        p = self.cell.placement
        if any(s.blocks for s in self.stages) and (p.x_mm, p.y_mm, p.z_mm, p.rz_deg) != (0, 0, 0, 0):
            raise ValueError("cell.placement: a job of several blocks ('blocks:') places each block itself; "
                             "remove cell.placement (the floor frame is {W})")
        return self

    def stage(self, name: str) -> StageSpec | None:
        for s in self.stages:
            if s.stage == name:
                return s
        return None


def with_implied_stages(stages: list[StageSpec]) -> list[tuple[StageSpec, bool]]:
    """``stages`` with the stages a job implies, each with ``True`` when implied: a job that
    reads files and has no ``arrange`` stage runs ``arrange: as-given`` right after ``read``
    (a job of one block gets its block unchanged)."""
    out = [(s, False) for s in stages]
    if "arrange" not in stage_names() or any(s.stage == "arrange" for s in stages):
        return out
    for i, s in enumerate(stages):
        if s.stage == "read":
            out.insert(i + 1, (StageSpec(stage="arrange", use=IMPLIED_ARRANGER), True))
            break
    return out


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


MAX_YAML_NODES = 100_000
"""Most YAML nodes a job may expand to, aliases counted each time they are used (a job
has a few hundred; the "billion laughs" pattern has billions)."""
MAX_YAML_DEPTH = 64
"""Deepest nesting of mappings and lists in a job."""

_FLOAT_TAG = "tag:yaml.org,2002:float"


def _mark_error(message: str, path: Path, mark) -> JobFileError:
    return JobFileError(message, path=path, line=mark.line + 1, column=mark.column + 1)


def _check_nodes(root: yaml.Node, path: Path) -> None:
    """Refuse what safe YAML still allows but a job must not hold: aliases expanding to
    more than :data:`MAX_YAML_NODES` nodes or nesting deeper than :data:`MAX_YAML_DEPTH`
    (also recursive aliases), duplicate keys, and numbers that are not finite
    (``.nan``, ``.inf``, ``1e400``). Iterative, so hostile files cannot exhaust the stack."""
    count = 0
    stack: list[tuple[yaml.Node, tuple[int, ...], tuple]] = [(root, (), ())]
    while stack:
        node, ancestors, loc = stack.pop()
        count += 1
        if count > MAX_YAML_NODES:
            raise _mark_error(f"the YAML expands to more than {MAX_YAML_NODES:,} values through its anchors and "
                              "aliases (&/*): expected a job of ordinary size", path, node.start_mark)
        if id(node) in ancestors:
            raise _mark_error("recursive alias: this value contains itself", path, node.start_mark)
        if len(ancestors) >= MAX_YAML_DEPTH:
            raise _mark_error(f"nested more than {MAX_YAML_DEPTH} levels deep", path, node.start_mark)
        inner = ancestors + (id(node),)
        if isinstance(node, yaml.MappingNode):
            seen: dict[str, int] = {}
            for k, v in reversed(node.value):
                stack.append((v, inner, loc + (k.value,)))
            for k, _ in node.value:
                if isinstance(k, yaml.ScalarNode) and k.value != "<<":
                    if k.value in seen:
                        raise _mark_error(f"duplicate key {k.value!r} (first on line {seen[k.value]})",
                                          path, k.start_mark)
                    seen[k.value] = k.start_mark.line + 1
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((v, inner, loc + (i,)) for i, v in reversed(list(enumerate(node.value))))
        elif node.tag == _FLOAT_TAG:
            try:
                finite = math.isfinite(float(node.value.replace("_", "")))
            except ValueError:  # ``.nan``/``.inf`` spellings and sexagesimal floats
                finite = node.value.lower().lstrip("+-") not in (".nan", ".inf")
            if not finite:
                raise _mark_error(f"{format_loc(loc)}: expected a finite number, got {node.value!r}", path,
                                  node.start_mark)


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


def read_yaml_file(path: Path, *, what: str, missing: str,
                   error: type[UserInputError] = JobFileError) -> tuple[Any, dict[tuple, int]]:
    """The data of the YAML file ``path`` and its line map (key path → line), read with the
    job loader's protections: a regular file of at most ``MAX_JOB_BYTES`` (``what`` names it
    in the refusal), UTF-8, a bounded node count and depth, no duplicate keys, no non-finite
    numbers. Every refusal is one ``error`` naming the file (and the line where known);
    ``missing`` is the message for a file that does not exist."""
    from olp_core.limits import MAX_JOB_BYTES, regular_file_bytes

    if not path.exists() and not path.is_symlink():
        raise error(missing, path=path)
    # a folder, a FIFO or a device (/dev/zero) is named and never opened; a huge file is refused unread
    raw = regular_file_bytes(path, max_bytes=MAX_JOB_BYTES, what=what, error=error)
    try:
        text = raw.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        column = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise error(f"byte 0x{raw[exc.start]:02x} is not UTF-8: expected a UTF-8 text file", path=path,
                    line=line, column=column) from None
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        if node is not None:
            _check_nodes(node, path)
        data = yaml.safe_load(text)
    except RecursionError:
        raise error(f"nested too deeply: expected at most {MAX_YAML_DEPTH} levels", path=path) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        col = mark.column + 1 if mark else None
        raise error(f"invalid YAML: {exc.problem or exc.context}", path=path, line=line, column=col) from None
    except yaml.YAMLError as exc:
        raise error(f"invalid YAML: {exc}", path=path) from None
    return data, (_line_map(node) if node is not None else {})


def load_job(path: str | Path) -> LoadedJob:
    """Read and validate a job file (structure only; options are validated against
    the registry by :func:`olp_core.validate.validate_job`).

    Raises :class:`JobFileError` naming the file, the line and the key path.
    """
    path = Path(path)
    data, lines = read_yaml_file(path, what="a job file (YAML)", missing="job file not found")
    if not isinstance(data, dict):
        raise JobFileError("expected a mapping with name, cell and stages", path=path, line=1)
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
