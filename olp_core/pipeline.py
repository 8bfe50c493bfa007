"""The stage table: the one place that says which stages a job may have.

Each :class:`StageDef` names a stage, the base class its implementations derive from,
the hook that registers them, the inputs it receives (the fields of its ``…Inputs``
dataclass, each the artifact of an earlier stage) and the model of the artifact it
returns. Job validation (order, what each stage needs), the registry's kinds, the
runner, ``--from`` and :class:`PipelineState` are all derived from :data:`STAGES`;
adding a stage kind is one entry here, one base class in :mod:`olp_core.stages` and
one registration hook in :mod:`olp_core.hookspecs`.

Every accessor reads :data:`STAGES` when called, so a test can add an entry.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from pydantic import BaseModel, ConfigDict, create_model

from olp_core import domain, stages


@dataclass(frozen=True)
class StageDef:
    """One stage of the pipeline.

    - ``name``: the job's stage name (``stage: read``);
    - ``kind`` / ``label``: the registry kind and how messages name it;
    - ``base``: the base class implementations derive from (their ``run(inputs, ctx)``);
    - ``hook``: the registration hook (one ``olp_register_…`` per stage kind);
    - ``inputs``: the frozen dataclass ``run`` receives; its fields name artifacts of
      earlier stages (``path`` is the job's ``input`` file instead); a field with a
      default (``None``) is optional;
    - ``artifact``: the name the stage's result goes by (``ctx`` never holds it: the
      runner passes it on as the input of that name);
    - ``model``: the artifact's pydantic model (``artifacts/<name>.json``);
    - ``summary``: one line for ``olp stages`` and ``docs/architecture.md``.
    """

    name: str
    kind: str
    label: str
    base: type
    hook: str
    inputs: type
    artifact: str
    model: type[BaseModel]
    summary: str

    def input_fields(self) -> list[tuple[str, bool]]:
        """(artifact name, required) per input, in the dataclass's order; ``path`` (the
        job's ``input`` file) is not an artifact and is left out."""
        out = []
        for f in dataclasses.fields(self.inputs):
            if f.name == "path":
                continue
            required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
            out.append((f.name, required))
        return out

    @property
    def takes_file(self) -> bool:
        """True when the stage reads the job's ``input`` file."""
        return any(f.name == "path" for f in dataclasses.fields(self.inputs))


STAGES: tuple[StageDef, ...] = (
    StageDef("read", "cad_reader", "CAD reader", stages.CadReader, "olp_register_cad_readers",
             stages.ReadInputs, "cad", domain.BlockSet,
             "the job's blocks (joints, welds, plates), each from its CAD file, in its own {O}"),
    StageDef("arrange", "arranger", "block arranger", stages.Arranger, "olp_register_arrangers",
             stages.ArrangeInputs, "block", domain.Block,
             "the floor: every block placed (job, arranger or markers) and merged into one block"),
    StageDef("classify", "geometry_classifier", "geometry classifier", stages.GeometryClassifier,
             "olp_register_geometry_classifiers", stages.ClassifyInputs, "seams", domain.SeamSet,
             "one seam per weld: class, torch case, teaching points in {W}"),
    StageDef("sequence", "sequencer", "sequencer", stages.Sequencer, "olp_register_sequencers",
             stages.SequenceInputs, "sequence", domain.Sequence,
             "the seams per robot, in order, each with its direction"),
    StageDef("plan", "planner", "planner", stages.Planner, "olp_register_planners",
             stages.PlanInputs, "plan", domain.Plan,
             "per robot the neutral program, gantry stations and IK branches; seams left out"),
    StageDef("check", "checker", "checker", stages.Checker, "olp_register_checkers",
             stages.CheckInputs, "check", stages.CheckReport,
             "the plan verified: reachability, collisions, cycle times"),
    StageDef("write", "program_writer", "program writer", stages.ProgramWriter, "olp_register_program_writers",
             stages.WriteInputs, "programs", domain.ProgramSet,
             "the robot programs in the controller's language"),
    StageDef("link", "controller_link", "controller link", stages.ControllerLink, "olp_register_controller_links",
             stages.LinkInputs, "link", stages.LinkReport,
             "the programs sent to the controller and, where it can, executed"),
    StageDef("scene", "scene_exporter", "scene exporter", stages.SceneExporter, "olp_register_scene_exporters",
             stages.SceneInputs, "scene", stages.SceneReport,
             "the cell, block, seams and motion as a scene"),
)
"""The pipeline, in the order a job's stages run."""


def stage_names() -> tuple[str, ...]:
    """The stage names in pipeline order."""
    return tuple(s.name for s in STAGES)


def stage_def(name: str) -> StageDef:
    """The entry of stage ``name``; ``KeyError`` when there is none."""
    for s in STAGES:
        if s.name == name:
            return s
    raise KeyError(name)


def producer_of(artifact: str) -> StageDef:
    """The stage whose result is ``artifact``."""
    for s in STAGES:
        if s.artifact == artifact:
            return s
    raise KeyError(artifact)


def requirements(name: str) -> list[tuple[str, bool]]:
    """(stage that must run before, required) per input of stage ``name``."""
    return [(producer_of(a).name, req) for a, req in stage_def(name).input_fields()]


@lru_cache(maxsize=8)
def _state_model(table: tuple[StageDef, ...]) -> type[BaseModel]:
    fields: dict[str, Any] = {s.artifact: (typing.Optional[s.model], None) for s in table}
    return create_model("PipelineState", __config__=ConfigDict(validate_assignment=True, extra="forbid"),
                        __doc__="The artifacts of a run so far, one typed field per stage's artifact "
                                "(None until the stage has run or been loaded).", **fields)


def new_state() -> BaseModel:
    """An empty :class:`PipelineState` of the current table: one field per artifact
    (``cad``, ``block``, ``seams``, ``sequence``, ``plan``, ``check``, ``programs``, ``link``,
    ``scene``), typed with the artifact's model; assigning another type is an error."""
    return _state_model(STAGES)()


def inputs_for(sdef: StageDef, state: BaseModel, path=None) -> Any:
    """The ``inputs`` dataclass of ``sdef`` filled from ``state`` (and ``path`` for a
    stage that reads the job's input file). A required input that is missing raises
    ``LookupError`` naming the stage that produces it."""
    values: dict[str, Any] = {}
    for f in dataclasses.fields(sdef.inputs):
        if f.name == "path":
            values["path"] = path
            continue
        v = getattr(state, f.name)
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if v is None and required:
            raise LookupError(f"stage {sdef.name!r} needs the {producer_of(f.name).name!r} stage's {f.name}")
        if v is not None or required:
            values[f.name] = v
    return sdef.inputs(**values)


def mermaid_diagram() -> str:
    """The pipeline as a Mermaid flowchart: one node per stage (name, base class,
    registration hook), an arrow from each stage to the stages that take its artifact
    (dashed when optional)."""
    lines = ["flowchart LR"]
    for s in STAGES:
        lines.append(f'    {s.name}["<b>{s.name}</b><br/>{s.base.__name__}<br/>'
                     f'{s.hook}<br/>→ {s.artifact}: {s.model.__name__}"]')
    for s in STAGES:
        for artifact, required in s.input_fields():
            src = producer_of(artifact).name
            arrow = "-->" if required else "-.->"
            lines.append(f"    {src} {arrow}|{artifact}| {s.name}")
    return "\n".join(lines)


def markdown_table() -> str:
    """The stage table as Markdown: stage, base class, hook, inputs, artifact."""
    rows = ["| stage | base class | registration hook | inputs | artifact | what it produces |",
            "|---|---|---|---|---|---|"]
    for s in STAGES:
        ins = ", ".join(a + ("" if req else " (optional)") for a, req in s.input_fields())
        if s.takes_file:
            ins = "the job's `input` file (or `blocks:`)" + (", " + ins if ins else "")
        rows.append(f"| `{s.name}` | `{s.base.__name__}` | `{s.hook}` | {ins} | `{s.artifact}`: "
                    f"`{s.model.__name__}` | {s.summary} |")
    return "\n".join(rows)
