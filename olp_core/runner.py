"""Running a job: stages in order, each artifact saved as JSON, failures attributed.

The output folder is built in a temporary folder and moved into place only when every
stage succeeded (:func:`olp_core.outdir.staged_output`).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from olp_core.artifacts import artifact_model, artifact_path, load_saved_artifacts, stage_fingerprint
from olp_core.context import NoProgress, RunProgress, StageContext
from olp_core.errors import OlpError, StageError, UserInputError
from olp_core.jobs import LoadedJob
from olp_core.outdir import check_output_target, record_stage_files, staged_output
from olp_core.pipeline import inputs_for, new_state, stage_def
from olp_core.plugins import Plugins
from olp_core.sections import ReportSection
from olp_core.validate import BoundStage, ValidJob, validate_job

ARTIFACTS = "artifacts"


@dataclass
class StageTiming:
    stage: str
    use: str
    plugin: str
    seconds: float
    rerun: bool = True


@dataclass
class RunResult:
    """What a run produced: the output folder, the summary written there, the state."""

    out_dir: Path
    summary: dict[str, Any]
    state: Any
    """The :class:`~olp_core.pipeline.PipelineState`: every artifact of the run."""
    timings: list[StageTiming] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    sections: list[ReportSection] = field(default_factory=list)
    manual: Any = None
    """The :class:`~olp_core.manual_list.ManualList` of the run (``None`` without a plan)."""

    @property
    def ok(self) -> bool:
        """No problem found by the check or the controller (:mod:`olp_core.run_status`)."""
        return bool(self.summary["ok"])

    @property
    def exit_code(self) -> int:
        """What ``olp run`` exits with: 0, or 3 when problems were found and not allowed."""
        return int(self.summary["exit_code"])


def default_output(loaded: LoadedJob) -> Path:
    """``job.output`` (relative to the job file) or ``out/<job name>`` in the working folder."""
    if loaded.job.output:
        return loaded.resolve(loaded.job.output)
    return Path("out") / loaded.job.name


def _execute(bound: BoundStage, impl: Any, ctx: StageContext, state: BaseModel) -> BaseModel:
    """Run one stage: its inputs taken from ``state`` as the stage table says."""
    sdef = stage_def(bound.spec.stage)
    path = ctx.resolve(bound.spec.input) if bound.spec.input else None
    try:
        inputs = inputs_for(sdef, state, path)
    except LookupError as exc:
        raise UserInputError(str(exc)) from None
    return impl.run(inputs, ctx)


def run_job(loaded: LoadedJob, plugins: Plugins, *, out: Path | None = None, from_stage: str | None = None,
            seed: int | None = None, progress: RunProgress | None = None, allow_issues: bool = False) -> RunResult:
    """Validate and run ``loaded``.

    The run's status is in ``summary["ok"]`` and ``summary["exit_code"]``
    (:mod:`olp_core.run_status`); a run whose check or controller found problems still
    completes and moves its output into place. With a plan, the manual-welding list is
    written as ``manual_welding.csv`` and ``manual_welding.md`` (:mod:`olp_core.manual_list`).

    :param out: output folder (default :func:`default_output`).
    :param from_stage: rerun from this stage, loading earlier artifacts from ``out``.
    :param seed: overrides the job's seed.
    :param progress: told when each stage starts and how far the running stage is
        (:class:`~olp_core.context.RunProgress`; default: nothing shown).
    :param allow_issues: problems found by the check or the controller exit 0 (so does the
        job's ``allow_issues: true``); ``summary["ok"]`` is false all the same.
    :raises JobValidationError: the job does not validate (nothing ran).
    :raises StageError: a stage failed (names stage, implementation and plugin).
    """
    from olp_core.summary import build_summary

    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise UserInputError(f"--seed {seed!r}: expected a whole number >= 0")
    valid = validate_job(loaded, plugins)
    job = loaded.job
    target = Path(out) if out is not None else default_output(loaded)
    names = [b.spec.stage for b in valid.stages]
    start = 0
    if from_stage is not None:
        if from_stage not in names:
            raise UserInputError(f"--from {from_stage}: the job has no such stage; stages: {', '.join(names)}",
                                 path=loaded.path)
        start = names.index(from_stage)
        if start and not target.is_dir():
            raise UserInputError(f"--from {from_stage}: output folder {target} does not exist; run the whole job first")
    inputs = [loaded.path] + [loaded.resolve(b.spec.input) for b in valid.stages if b.spec.input]
    if job.overrides:
        inputs.append(loaded.resolve(job.overrides))
    check_output_target(target, inputs)
    run_seed = job.seed if seed is None else seed
    timings: list[StageTiming] = []
    saved = (load_saved_artifacts(target, [(b.spec.stage, b.spec.use, _fingerprint(b, valid))
                                           for b in valid.stages[:start]], job_name=job.name, cell=job.cell)
             if start else None)
    with staged_output(target, job_name=job.name, keep=saved) as tmp:
        reporter = progress or NoProgress()
        ctx = StageContext(cell=job.cell, out_dir=tmp, job_dir=loaded.folder, seed=run_seed, job_name=job.name,
                           plugins=plugins, reporter=reporter)
        state = new_state()
        previous = _previous_timings(tmp) if start else {}
        for bound in valid.stages[:start]:
            setattr(state, stage_def(bound.spec.stage).artifact, saved.artifacts[bound.spec.stage])
            t = previous.get(bound.spec.stage)
            timings.append(StageTiming(bound.spec.stage, bound.spec.use, bound.entry.plugin,
                                       t if t is not None else 0.0, rerun=False))
        hook = plugins.pm.hook
        for bound in valid.stages[start:]:
            spec = bound.spec
            reporter.stage(str(spec), bound.index, len(valid.stages))
            hook.olp_before_stage(stage=spec, ctx=ctx, state=state)
            t0 = time.perf_counter()
            try:
                impl = bound.instantiate()
                artifact = _execute(bound, impl, ctx, state)
                if not isinstance(artifact, artifact_model(spec.stage)):
                    raise TypeError(f"returned {type(artifact).__name__}, "
                                    f"expected {artifact_model(spec.stage).__name__}")
            except BaseException as exc:
                hook.olp_on_stage_error(stage=spec, ctx=ctx, state=state, error=exc)
                if isinstance(exc, (KeyboardInterrupt, SystemExit)):
                    raise
                if isinstance(exc, StageError):
                    raise
                raise StageError(spec.stage, spec.use, bound.entry.plugin, exc) from exc
            if spec.stage == "classify" and valid.overrides is not None:
                artifact = _apply_overrides(artifact, valid, ctx)
            seconds = time.perf_counter() - t0
            setattr(state, stage_def(spec.stage).artifact, artifact)
            hook.olp_after_stage(stage=spec, ctx=ctx, state=state, artifact=artifact, seconds=seconds)
            p = ctx.output_path(ARTIFACTS, f"{spec.stage}.json")
            p.write_text(artifact.model_dump_json(indent=2) + "\n", encoding="utf-8")
            record_stage_files(tmp, spec.stage, spec.use, _fingerprint(bound, valid))
            timings.append(StageTiming(spec.stage, spec.use, bound.entry.plugin, seconds))
        sections = report_sections(valid, state, ctx)
        record = _overrides_record(tmp) if valid.overrides is not None else None
        if record is not None:
            from olp_core.overrides import overrides_section

            sections.insert(0, overrides_section(record))
        manual = write_manual_list(state, ctx, job.name)
        summary = build_summary(loaded, ctx, state, timings, sections, manual=manual,
                                allow_issues=allow_issues or job.allow_issues)
        if record is not None:
            summary["overrides"] = {k: record[k] for k in ("file", "sha256", "edits", "seams")}
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    summary_out = dict(summary)
    return RunResult(out_dir=target, summary=summary_out, state=state, timings=timings, warnings=ctx.warnings,
                     sections=sections, manual=manual)


def write_manual_list(state: Any, ctx: StageContext, job_name: str) -> Any:
    """The run's :class:`~olp_core.manual_list.ManualList`, written as CSV and Markdown into
    the run's output folder; ``None`` (nothing written) when the run has no plan."""
    if state.plan is None or state.seams is None:
        return None
    from olp_core.manual_list import CSV_FILE, MARKDOWN_FILE, manual_csv, manual_markdown, manual_welding_list

    manual = manual_welding_list(state.plan, state.seams, state.block, ctx.cell.placement)
    ctx.output_path(CSV_FILE).write_text(manual_csv(manual), encoding="utf-8")
    ctx.output_path(MARKDOWN_FILE).write_text(manual_markdown(manual, job_name), encoding="utf-8")
    return manual


def report_sections(valid: ValidJob, state: BaseModel, ctx: StageContext) -> list[ReportSection]:
    """The sections each stage's implementation adds about its artifact, in stage order.
    A section whose ``key`` another stage already used is an error naming both."""
    out: list[ReportSection] = []
    owners: dict[str, str] = {}
    for bound in valid.stages:
        artifact = getattr(state, stage_def(bound.spec.stage).artifact)
        if artifact is None:
            continue
        try:
            found = bound.instantiate().report_sections(artifact)
        except Exception as exc:  # noqa: BLE001 - attributed to the plugin
            raise StageError(bound.spec.stage, bound.spec.use, bound.entry.plugin, exc) from exc
        for section in found:
            if section.key in owners:
                raise StageError(bound.spec.stage, bound.spec.use, bound.entry.plugin,
                                 ValueError(f"report section key {section.key!r} is already used by "
                                            f"{owners[section.key]}"))
            owners[section.key] = f"{bound.spec.stage}: {bound.spec.use} ({bound.entry.plugin})"
            out.append(section)
    return out


def _fingerprint(bound: BoundStage, valid: ValidJob) -> str:
    """The stage's :func:`stage_fingerprint`; the classify stage's also covers the job's
    overrides file (its artifact holds the edited seams), so ``--from`` a later stage
    refuses seams edited by another version of the file."""
    fp = stage_fingerprint(bound.spec, valid.loaded.folder)
    if bound.spec.stage == "classify" and valid.overrides is not None:
        import hashlib

        fp = hashlib.sha256(f"{fp}+overrides:{valid.overrides.sha256}".encode()).hexdigest()
    return fp


def _apply_overrides(seams: Any, valid: ValidJob, ctx: StageContext) -> Any:
    """The job's operator overrides applied to the classifier's seams (a post-step of the
    classify stage, :mod:`olp_core.overrides`); what was applied is written to the output
    folder's ``overrides.json`` (claimed by the classify stage, so ``--from`` keeps it)."""
    from olp_core.overrides import RECORD_FILE, apply_overrides, overrides_record

    edited, applied = apply_overrides(seams, valid.overrides)
    record = overrides_record(valid.overrides, applied, str(valid.loaded.job.overrides))
    ctx.output_path(RECORD_FILE).write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    return edited


def _overrides_record(out_dir: Path) -> dict[str, Any] | None:
    from olp_core.overrides import RECORD_FILE

    try:
        return json.loads((out_dir / RECORD_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _previous_timings(out_dir: Path) -> dict[str, float]:
    try:
        data = json.loads((out_dir / "summary.json").read_text(encoding="utf-8"))
        return {s["stage"]: float(s["seconds"]) for s in data.get("stages", [])}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


__all__ = ["RunResult", "StageTiming", "run_job", "artifact_model", "artifact_path", "default_output", "OlpError"]
