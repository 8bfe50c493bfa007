"""Saved artifacts (``artifacts/<stage>.json``), read back by ``olp run --from STAGE``.

An artifact is read as strictly as the input it came from: UTF-8 JSON of at most
:data:`MAX_ARTIFACT_BYTES`, finite numbers only, the stage's model (unknown keys refused), and
the artifacts kept for a rerun must agree with each other and with the job's cell: every seam
of the seam set exactly once in the sequence, only robots of the cell, the seams of the block
that was read, the files an artifact lists present in the output folder. Every failure is one
:class:`~olp_core.errors.SavedArtifactError` line naming the artifact under the user's output
folder (never the run's temporary folder), exit code 2.

:func:`artifact_files` says which files of the output folder an artifact owns; a rerun keeps
those of the stages it does not rerun and nothing else (:func:`olp_core.outdir.staged_output`).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator, Mapping, Sequence

from pydantic import BaseModel, ValidationError

from olp_core.errors import SavedArtifactError
from olp_core.output_marker import ARTIFACTS, MARKER, StageRecord, is_inside, read_marker

if TYPE_CHECKING:
    from olp_core.domain import Cell

MAX_ARTIFACT_BYTES = 256 << 20
"""The largest artifact file read back: 256 MiB (fr65's largest, ``write.json``, is 0.8 MB)."""

def artifact_model(stage: str) -> type[BaseModel]:
    """The pydantic model of a stage's artifact (the stage table's: ``read`` →
    :class:`~olp_core.domain.BlockSet`, ``arrange`` → :class:`~olp_core.domain.Block`, ...)."""
    from olp_core.pipeline import stage_def

    return stage_def(stage).model


def artifact_path(out_dir: Path, stage: str) -> Path:
    """``out_dir/artifacts/<stage>.json``."""
    return Path(out_dir) / ARTIFACTS / f"{stage}.json"


# --------------------------------------------------------------------------------------
# one artifact
# --------------------------------------------------------------------------------------


def load_artifact(path: Path, model: type[BaseModel], *, shown_as: str | Path | None = None) -> BaseModel:
    """The artifact in ``path`` as a ``model`` instance, validated strictly.

    :param shown_as: the path to name in messages (the file under the user's output folder).
    :raises SavedArtifactError: missing, too large, not UTF-8, not JSON (with line and column),
        a number that is not finite (with its place, ``seams[3].points[0].position[1]``), or not
        the model (its first problem, ``and N more``).
    """
    import pydantic_core

    path = Path(path)
    shown = str(shown_as if shown_as is not None else path)
    try:
        size = path.stat().st_size
        if not path.is_file():
            raise SavedArtifactError("expected a JSON file, found a folder or a device", path=shown)
        if size > MAX_ARTIFACT_BYTES:
            raise SavedArtifactError(f"{size:,} bytes: larger than the {MAX_ARTIFACT_BYTES:,} bytes an artifact may "
                                     "have", path=shown)
        data = path.read_bytes()
    except OSError as exc:
        raise SavedArtifactError(f"cannot read the saved artifact: {exc.strerror or exc}", path=shown) from None
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise SavedArtifactError(f"not UTF-8 text (byte 0x{data[exc.start]:02x}): expected the JSON olp saved",
                                 path=shown, line=line, column=col) from None
    try:
        obj = pydantic_core.from_json(data, allow_inf_nan=False)
    except ValueError as exc:
        msg, line, col = _json_position(str(exc))
        constant = _non_finite_constant_at(data, line, col)
        if constant is not None:
            msg = f"{constant} is not a finite number (olp saves only finite numbers)"
        raise SavedArtifactError(f"not valid JSON: {msg}", path=shown, line=line, column=col) from None
    where = _first_non_finite(obj)
    if where is not None:
        raise SavedArtifactError(f"{where}: expected a finite number", path=shown)
    try:
        return model.model_validate(obj)
    except ValidationError as exc:
        raise SavedArtifactError(_validation_line(exc), path=shown) from None


def _json_position(message: str) -> tuple[str, int | None, int | None]:
    import re

    m = re.search(r"\s*at line (\d+) column (\d+)$", message)
    if not m:
        return message, None, None
    return message[:m.start()], int(m[1]), int(m[2])


def _non_finite_constant_at(data: bytes, line: int | None, col: int | None) -> str | None:
    """``NaN``, ``Infinity`` or ``-Infinity`` when the JSON text has one at ``line``:``col``
    (1-based, where the JSON parser stopped), else ``None``."""
    if line is None or col is None:
        return None
    lines = data.split(b"\n", line)
    if len(lines) < line:
        return None
    rest = lines[line - 1][max(col - 2, 0):]
    for word in (b"-Infinity", b"Infinity", b"NaN"):
        if word in rest[:len(word) + 1]:
            return word.decode()
    return None


def _first_non_finite(obj: Any, where: str = "") -> str | None:
    """The place (``a.b[2]``) of the first float that is not finite in parsed JSON, or ``None``.
    (A first pass without places: they cost more than the search.)"""
    stack0 = [obj]
    while stack0:
        o = stack0.pop()
        if isinstance(o, float):
            if not math.isfinite(o):
                break
        elif isinstance(o, dict):
            stack0 += o.values()
        elif isinstance(o, list):
            stack0 += o
    else:
        return None
    stack: list[tuple[Any, str]] = [(obj, where)]
    while stack:
        o, w = stack.pop()
        if isinstance(o, float):
            if not math.isfinite(o):
                return w or "(top)"
        elif isinstance(o, dict):
            stack += [(v, f"{w}.{k}" if w else str(k)) for k, v in reversed(list(o.items()))]
        elif isinstance(o, list):
            stack += [(v, f"{w}[{i}]") for i, v in reversed(list(enumerate(o)))]
    return None


def _validation_line(exc: ValidationError) -> str:
    errors = exc.errors()
    e = errors[0]
    loc = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in e["loc"]).lstrip(".") or "(top)"
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    hint = ""
    if e["type"] in ("extra_forbidden", "missing"):
        hint = "; an artifact of another olp version? rerun the whole job"
    return f"{loc}: {e['msg']}{more}: not the artifact olp saves{hint}"


# --------------------------------------------------------------------------------------
# the files an artifact owns
# --------------------------------------------------------------------------------------


def artifact_files(artifact: BaseModel) -> list[str]:
    """The files of the output folder ``artifact`` lists (relative POSIX paths, in order, no
    repeats): a sequence's ``files``, a check's ``files``, the program writer's written
    files, the controller link's trace files, the scene's ``files``. Other artifacts
    (block, seams, plan) own none."""
    from olp_core import domain, stages

    out: list[str] = []
    if isinstance(artifact, domain.Sequence):
        out = list(artifact.files)
    elif isinstance(artifact, (stages.CheckReport, stages.SceneReport)):
        out = list(artifact.files)
    elif isinstance(artifact, domain.ProgramSet):
        out = [f for w in artifact.written for f in w.files]
    elif isinstance(artifact, stages.LinkReport):
        out = [r.trace_file for r in artifact.robots if r.trace_file]
    return list(dict.fromkeys(out))


# --------------------------------------------------------------------------------------
# artifacts that must agree
# --------------------------------------------------------------------------------------


def check_artifacts_agree(artifacts: Mapping[str, BaseModel], cell: "Cell",
                          shown: Mapping[str, str | Path] | None = None) -> None:
    """Refuse saved artifacts that disagree with each other or with the job's ``cell``.

    ``artifacts`` maps stage names (``read``, ``arrange``, ``classify``, ``sequence``, ``plan``, ``check``,
    ``write``, ``link``) to their artifacts; only the pairs present are compared: seam ids
    unique and the seams of the block read (block name, joints); the sequence's robots in the
    cell, once each, and every seam of the seam set exactly once; the plan's, check's,
    programs' and link's robots in the cell; the plan's and the written programs of the
    block read, their steps naming their own points and the seams the sequence gave their
    robot; the link's programs among those written.

    :param shown: per stage, the artifact's path for messages (default ``artifacts/<stage>.json``).
    :raises SavedArtifactError: the first disagreement, naming the artifact and the stage to rerun.
    """
    for stage, message, rerun in _disagreements(artifacts, cell):
        where = (shown or {}).get(stage, f"{ARTIFACTS}/{stage}.json")
        raise SavedArtifactError(f"{message}: saved artifacts must agree with each other and the job; "
                                 f"rerun from {rerun} (or the whole job)", path=where)


def _disagreements(a: Mapping[str, Any], cell: "Cell") -> Iterator[tuple[str, str, str]]:
    """(stage of the artifact at fault, what is wrong, the stage to rerun from), first first."""
    robots = [r.name for r in cell.robots]
    in_cell = f"not a robot of the job's cell ({', '.join(robots)})"
    block, seams, seq = a.get("arrange"), a.get("classify"), a.get("sequence")
    plan, check, write, link = a.get("plan"), a.get("check"), a.get("write"), a.get("link")
    seam_ids = [s.id for s in seams.seams] if seams is not None else None
    if seams is not None:
        for sid, n in Counter(seam_ids).items():
            if n > 1:
                yield "classify", f"seam {sid!r} appears {n} times", "classify"
        if block is not None:
            if seams.block != block.name:
                yield "classify", f"the seams are of block {seams.block!r}, arrange.json holds block {block.name!r}", \
                    "classify"
            joints = {j.id for j in block.joints}
            for s in seams.seams:
                if s.joint not in joints:
                    yield "classify", f"seam {s.id!r}: joint {s.joint!r} is not in block {block.name!r}", "classify"
    owner: dict[str, str] = {}
    if seq is not None:
        for name, n in Counter(r.robot for r in seq.robots).items():
            if n > 1:
                yield "sequence", f"robot {name!r} has {n} sequences", "sequence"
            if name not in robots:
                yield "sequence", f"robot {name!r}: {in_cell}", "sequence"
        for r in seq.robots:
            for v in r.visits:
                if v.seam in owner:
                    twice = "twice by " + r.robot if owner[v.seam] == r.robot else f"by {owner[v.seam]} and {r.robot}"
                    yield "sequence", f"seam {v.seam!r} is welded {twice}", "sequence"
                owner[v.seam] = r.robot
        if seam_ids is not None:
            known = set(seam_ids)
            for sid in owner:
                if sid not in known:
                    yield "sequence", f"seam {sid!r} is not in the seam set", "sequence"
            for sid in seam_ids:
                if sid not in owner:
                    yield "sequence", f"seam {sid!r} of the seam set is in no robot's sequence", "sequence"
    if plan is not None:
        yield from _program_disagreements("plan", plan.programs, [], block, seam_ids,
                                          owner if seq is not None else None, robots, in_cell)
        for r in plan.robots:
            for sp in r.seams:
                if seam_ids is not None and sp.seam not in seam_ids:
                    yield "plan", f"robot {r.robot!r}: seam {sp.seam!r} is not in the seam set", "plan"
    if check is not None:
        for r in check.robots:
            if r.robot not in robots:
                yield "check", f"robot {r.robot!r}: {in_cell}", "check"
            for issue in [*r.unreachable, *r.collisions]:
                if seam_ids is not None and issue.seam is not None and issue.seam not in seam_ids:
                    yield "check", f"robot {r.robot!r}: seam {issue.seam!r} is not in the seam set", "check"
    if write is not None:
        yield from _program_disagreements("write", write.neutral, write.written, block, seam_ids,
                                          owner if seq is not None else None, robots, in_cell)
    if link is not None:
        written = {w.name for w in write.written} if write is not None else None
        for r in link.robots:
            if r.robot not in robots:
                yield "link", f"robot {r.robot!r}: {in_cell}", "link"
            if written is not None and r.program not in written:
                yield "link", f"robot {r.robot!r}: program {r.program!r} is not among the programs written", "link"


def _program_disagreements(stage, neutral, written, block, seam_ids, owner, robots,
                           in_cell) -> Iterator[tuple[str, str, str]]:
    """What is wrong with the neutral programs of ``stage`` (``plan`` or ``write``) and the
    files ``written``."""
    for name, n in Counter(p.name for p in neutral).items():
        if n > 1:
            yield stage, f"program {name!r} appears {n} times", stage
    for prog in neutral:
        if prog.robot not in robots:
            yield stage, f"program {prog.name!r}: robot {prog.robot!r}: {in_cell}", stage
        if block is not None and prog.block != block.name:
            yield stage, f"program {prog.name!r} is of block {prog.block!r}, arrange.json holds {block.name!r}", stage
        points = {p.name for p in prog.points}
        for i, step in enumerate(prog.steps):
            for ref in (step.point, step.via):
                if ref is not None and ref not in points:
                    yield stage, f"program {prog.name!r}: step {i + 1} names point {ref!r}, which it does not " \
                                   "define", stage
            if step.seam is None:
                continue
            if seam_ids is not None and step.seam not in seam_ids:
                yield stage, f"program {prog.name!r}: seam {step.seam!r} is not in the seam set", stage
            elif owner is not None and owner.get(step.seam) != prog.robot:
                yield stage, f"program {prog.name!r} welds seam {step.seam!r}, which the sequence gives to " \
                               f"{owner.get(step.seam) or 'no robot'}", stage
    for w in written:
        if w.robot not in robots:
            yield stage, f"written program {w.name!r}: robot {w.robot!r}: {in_cell}", stage


# --------------------------------------------------------------------------------------
# the kept part of an output folder
# --------------------------------------------------------------------------------------


@dataclass
class SavedRun:
    """The stages a rerun keeps: their artifacts and what the output folder holds of each
    (``records[stage].files``: the files it owns, all present)."""

    artifacts: dict[str, BaseModel] = field(default_factory=dict)
    records: dict[str, StageRecord] = field(default_factory=dict)


def stage_fingerprint(spec: Any, job_folder: Path) -> str:
    """What a stage's artifact depends on in the job, as a sha256 hex digest: the
    implementation (``spec.use``), its options and the content of its ``input`` file (and of
    each of its ``blocks``: the entry, its CAD file and marker file) (resolved
    against ``job_folder``; moving the file does not change the digest, editing it does).

    :param spec: a :class:`~olp_core.jobs.StageSpec` (``use``, ``options``, ``input``).
    """
    import hashlib
    import json

    h = hashlib.sha256(json.dumps({"use": spec.use, "options": spec.options}, sort_keys=True, default=str).encode())

    def content(rel: str) -> None:
        p = Path(rel)
        p = p if p.is_absolute() else Path(job_folder) / p
        try:
            with open(p, "rb") as f:
                for chunk in iter(lambda: f.read(1 << 20), b""):
                    h.update(chunk)
        except OSError:
            h.update(b"\0unreadable")

    if spec.input:
        content(spec.input)
    for block in getattr(spec, "blocks", None) or []:  # each block: its entry, its CAD file, its marker file
        h.update(block.model_dump_json().encode())
        for rel in (block.input, block.markers):
            if rel:
                content(rel)
    return h.hexdigest()


def load_saved_artifacts(out_dir: Path, stages: Sequence[tuple[str, ...]], *, job_name: str,
                         cell: "Cell") -> SavedRun:
    """Load the artifacts of ``stages`` (``(stage, use)`` or ``(stage, use, fingerprint)``, in job
    order) from the output folder ``out_dir`` (as the user named it) for ``olp run --from``, strictly.

    The folder must be an olp output of this format (:func:`olp_core.outdir.read_marker`) of the
    job ``job_name``; each stage's artifact must have been made by the implementation the job
    uses now, from the same input file and options (the ``fingerprint``,
    :func:`stage_fingerprint`, when both sides have one), load (:func:`load_artifact`), agree
    with the others and ``cell``
    (:func:`check_artifacts_agree`), and every file it lists (:func:`artifact_files`) must be
    in the folder. Files the marker says the stage wrote but that are gone are dropped.

    :raises SavedArtifactError: or :class:`~olp_core.errors.OutputFolderError`, one line each.
    """
    out_dir = Path(out_dir)
    marker = read_marker(out_dir, shown=out_dir)
    if marker is None:
        raise SavedArtifactError(f"no {MARKER}: not an output of this olp; run the whole job once first", path=out_dir)
    if marker.job != job_name:
        raise SavedArtifactError(f"the output of job {marker.job!r}, not of {job_name!r}: --from reuses the artifacts "
                                 "of the same job; run the whole job", path=out_dir)
    saved = SavedRun()
    shown: dict[str, Path] = {}
    for stage, use, *rest in stages:
        fingerprint = rest[0] if rest else ""
        p = artifact_path(out_dir, stage)
        shown[stage] = p
        if p.is_symlink():
            raise SavedArtifactError("is a symbolic link: olp saves artifacts as files; rerun from this stage", path=p)
        if not p.is_file():
            raise SavedArtifactError(f"no saved artifact for stage {stage!r}; run the whole job once first", path=p)
        rec = marker.stages.get(stage)
        if rec is not None and rec.use != use:
            raise SavedArtifactError(f"made by {rec.use!r}, but the job now uses {use!r} for stage {stage!r}: "
                                     f"rerun from {stage}", path=p)
        if rec is not None and rec.fingerprint and fingerprint and rec.fingerprint != fingerprint:
            raise SavedArtifactError(f"made from another input file or other options than the job now gives "
                                     f"stage {stage!r}: rerun from {stage}", path=p)
        art = load_artifact(p, artifact_model(stage), shown_as=p)
        saved.artifacts[stage] = art
        saved.records[stage] = StageRecord(use=use, files=_kept_files(out_dir, art, rec, p),
                                           fingerprint=fingerprint or (rec.fingerprint if rec else ""))
    check_artifacts_agree(saved.artifacts, cell, shown)
    return saved


def _kept_files(out_dir: Path, artifact: BaseModel, rec: StageRecord | None, shown: Path) -> list[str]:
    listed = artifact_files(artifact)
    for f in listed:
        if not is_inside(f) or f.split("/")[0] in (ARTIFACTS, MARKER, "summary.json"):
            raise SavedArtifactError(f"lists the file {f!r}, which is not a path inside the output folder olp writes",
                                     path=shown)
        p = out_dir / f
        if p.is_symlink() or not p.is_file():
            raise SavedArtifactError(f"lists {f}, which is {'a link' if p.is_symlink() else 'missing'} in "
                                     f"{out_dir}: rerun from this stage", path=shown)
    marked = [f for f in (rec.files if rec is not None else []) if f not in listed]
    kept = [f for f in marked if (out_dir / f).is_file() and not (out_dir / f).is_symlink()]
    return sorted(set(listed) | set(kept))
