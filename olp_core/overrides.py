"""Operator overrides: edits to the classifier's seams that survive regeneration.

A job names an overrides file (``overrides: FILE``, relative to the job file). ``olp run``
applies it to the ``classify`` stage's artifact, before anything downstream sees the seams
(sequence, plan, check, write all get the edited seams; ``artifacts/classify.json`` holds
them). The edits are keyed by **seam id and weld-point index**, so they apply again to the
seams the classifier makes after the CAD file changed::

    # operator edits to jobs/fr65.yaml, applied after classify
    edits:
      - seam: W-12
        point: 0              # weld point: 0 = the seam's start ... n-1 = its end (forward order)
        dz_mm: -2.0           # moved in the world frame {W}, mm
        note: "J. Kim: the bracket sits 2 mm lower than drawn"
      - seam: W-12            # no point: every weld point of the seam
        work_deg: 5.0         # torch turned about the seam's forward direction, deg
        travel_deg: -5.0      # torch tilted toward the seam's forward direction (push > 0), deg
        roll_deg: 30.0        # torch turned about its own axis, deg

Meaning of the numbers (all **deltas** from what the classifier made, never absolute):

- ``dx_mm``, ``dy_mm``, ``dz_mm``: the point's TCP position moved in {W}, mm. The world
  frame, not the seam's, because that is the frame the operator's measurement is in (a
  tape or the studio's gizmo) and it does not depend on which way the seam runs.
- ``work_deg``: the torch turned right-handed about the seam's **forward** direction at the
  point (start → end, the classifier's order, whatever way the sequencer later welds it).
- ``travel_deg``: the torch axis tilted toward the forward direction (positive: its tip
  points ahead when welding start → end).
- ``roll_deg``: about the torch's own axis.

These are the planner's own freedoms (:func:`olp_core.plan.torch_variants.turned_tool_frame`,
the same rotations the verified planner's ``torch_window`` searches). An edit without
``point`` acts on every weld point. Moving or turning the first (last) weld point carries
the approach (retreat) point along: moved by the same vector, and when the torch turned,
placed at its old stand-off along the new torch axis, as the planner does. Within one edit
the move comes first, then the turn; edits apply in file order.

Checks: the file's structure (unknown keys, non-finite numbers, an edit that changes
nothing, moves over :data:`MAX_MOVE_MM`, angles over :data:`MAX_TILT_DEG`) before any stage
runs; the seam ids and point indices against the classifier's output right after
``classify``. A seam id the classifier no longer makes (the CAD changed) is an **error**
naming it, not a warning: a correction silently dropped would be a weld the operator
believes fixed. Either way the run stops with exit 2 and writes no output folder.
Points given as a robot configuration (``joints_deg``, point tasks in joint space) cannot
be moved in mm: an edit of one is an error.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from olp_core.errors import UserInputError

MAX_MOVE_MM = 500.0
"""Largest move of one edit along each axis, mm: an operator's correction, not a new seam."""
MAX_TILT_DEG = 90.0
"""Largest work or travel turn of one edit, deg."""
MAX_ROLL_DEG = 180.0
"""Largest roll of one edit, deg."""

MOVE_KEYS = ("dx_mm", "dy_mm", "dz_mm")
TURN_KEYS = ("work_deg", "travel_deg", "roll_deg")
RECORD_FILE = "overrides.json"
"""What ``olp run`` writes into the output folder when it applied an overrides file."""


class SeamEdit(BaseModel):
    """One operator edit of one seam (module docstring)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    seam: str = Field(min_length=1)
    point: int | None = Field(None, ge=0, strict=True, description="weld point index, 0 = start; none: every point")
    dx_mm: float = Field(0.0, ge=-MAX_MOVE_MM, le=MAX_MOVE_MM)
    dy_mm: float = Field(0.0, ge=-MAX_MOVE_MM, le=MAX_MOVE_MM)
    dz_mm: float = Field(0.0, ge=-MAX_MOVE_MM, le=MAX_MOVE_MM)
    work_deg: float = Field(0.0, ge=-MAX_TILT_DEG, le=MAX_TILT_DEG)
    travel_deg: float = Field(0.0, ge=-MAX_TILT_DEG, le=MAX_TILT_DEG)
    roll_deg: float = Field(0.0, ge=-MAX_ROLL_DEG, le=MAX_ROLL_DEG)
    note: str = ""

    @model_validator(mode="after")
    def _changes_something(self) -> "SeamEdit":
        if not self.moves and not self.turns:
            raise ValueError(f"the edit changes nothing: expected one of {', '.join(MOVE_KEYS + TURN_KEYS)} "
                             "not 0")
        return self

    @property
    def moves(self) -> bool:
        return any(getattr(self, k) for k in MOVE_KEYS)

    @property
    def turns(self) -> bool:
        return any(getattr(self, k) for k in TURN_KEYS)

    def key(self) -> tuple[str, int | None]:
        """What :func:`merged_edits` merges on: the seam and the point."""
        return (self.seam, self.point)

    def describe(self) -> str:
        """``dz −2 mm, work +5°`` (the nonzero parts)."""
        parts = [f"{k[:2]} {getattr(self, k):+g} mm" for k in MOVE_KEYS if getattr(self, k)]
        parts += [f"{k[:-4]} {getattr(self, k):+g}°" for k in TURN_KEYS if getattr(self, k)]
        return ", ".join(parts)


class OverridesFile(BaseModel):
    """An overrides file: ``edits``, applied in order."""

    model_config = ConfigDict(extra="forbid")

    edits: list[SeamEdit] = Field(default_factory=list)


@dataclass(frozen=True)
class Overrides:
    """A loaded overrides file: the edits, the line of each, the file and its sha256."""

    path: Path
    edits: list[SeamEdit]
    lines: list[int | None]
    sha256: str


@dataclass(frozen=True)
class AppliedEdit:
    """One edit as applied: the edit, its line in the file, and per weld point touched the
    position and orientation before and after (mm, deg)."""

    edit: SeamEdit
    line: int | None
    points: list[dict[str, Any]]

    def record(self) -> dict[str, Any]:
        return {**self.edit.model_dump(exclude_defaults=True), "line": self.line, "points": self.points}


def _read_yaml(path: Path) -> tuple[Any, dict[tuple, int]]:
    """The file's data and line map, with the job loader's protections (size, UTF-8, node
    count, depth, duplicate keys, non-finite numbers)."""
    from olp_core.jobs import read_yaml_file

    return read_yaml_file(path, what="an overrides file (YAML)", error=UserInputError,
                          missing="overrides file not found (the job's 'overrides:' names it)")


def load_overrides(path: str | Path) -> Overrides:
    """Read and validate an overrides file (structure only: the seam ids are checked by
    :func:`apply_overrides`). An empty file has no edits.

    :raises UserInputError: one line naming the file, the line and what was expected
        (exit 2)."""
    from olp_core.jobs import JobProblem, JobValidationError

    path = Path(path)
    data, lines = _read_yaml(path)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise UserInputError("expected a mapping with 'edits:' (a list of seam edits)", path=path, line=1)
    try:
        model = OverridesFile.model_validate(data)
    except ValidationError as exc:
        raise JobValidationError(path, [JobProblem.from_pydantic(e, lines) for e in exc.errors()]) from None
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return Overrides(path=path, edits=list(model.edits),
                     lines=[lines.get(("edits", i)) for i in range(len(model.edits))], sha256=digest)


def _plain(x: float) -> float:
    """A float as stored: no rounding (a move is exact), no −0.0."""
    return float(x) + 0.0


def edited_seam(seam: Any, edit: SeamEdit) -> tuple[Any, list[dict[str, Any]]]:
    """``seam`` (a :class:`~olp_core.domain.Seam`) with ``edit`` applied, and per weld point
    touched ``{"index", "position_before", "position", "rpy_before_deg", "rpy_deg"}``.

    :raises ValueError: the point index is out of range, or a point is a robot
        configuration (``joints_deg``)."""
    import numpy as np

    from olp_core.geometry.rotations import matrix_from_rpy_deg, rpy_deg_from_matrix
    from olp_core.plan.torch_variants import TorchVariant, forward_directions, turned_tool_frame

    n = len(seam.points)
    if edit.point is not None and edit.point >= n:
        raise ValueError(f"seam {seam.id} has {n} weld point{'s' if n != 1 else ''} (0 … {n - 1}): "
                         f"no point {edit.point}")
    idx = list(range(n)) if edit.point is None else [edit.point]
    for i in idx:
        if seam.points[i].joints_deg is not None:
            raise ValueError(f"seam {seam.id} point {i} is a robot configuration (joints_deg), not a pose: "
                             "a move in mm or a torch angle cannot be applied to it")
    delta = np.array([edit.dx_mm, edit.dy_mm, edit.dz_mm], float)
    points = list(seam.points)
    if edit.moves:
        for i in idx:
            p = np.asarray(points[i].position, float) + delta
            points[i] = points[i].model_copy(update={"position": tuple(_plain(c) for c in p)})
    if edit.turns:
        v = TorchVariant(roll_deg=edit.roll_deg, work_deg=edit.work_deg, travel_deg=edit.travel_deg)
        dirs = forward_directions(points)
        for i in idx:
            r = turned_tool_frame(matrix_from_rpy_deg(*points[i].rpy_deg), dirs[i], v)
            points[i] = points[i].model_copy(update={"rpy_deg": tuple(_plain(a) for a in rpy_deg_from_matrix(r))})

    def carried(edge: Any, old: Any, new: Any) -> Any:
        """The approach/retreat point ``edge`` of weld point ``old`` now ``new``."""
        if not edit.turns:
            p = np.asarray(edge.position, float) + delta
            return edge.model_copy(update={"position": tuple(_plain(c) for c in p)})
        dist = float(np.linalg.norm(np.asarray(edge.position, float) - np.asarray(old.position, float)))
        z = matrix_from_rpy_deg(*new.rpy_deg)[:, 2]
        p = np.asarray(new.position, float) - dist * z
        return edge.model_copy(update={"position": tuple(_plain(c) for c in p), "rpy_deg": new.rpy_deg})

    update: dict[str, Any] = {"points": points}
    if 0 in idx:
        update["approach"] = carried(seam.approach, seam.points[0], points[0])
    if n - 1 in idx:
        update["retreat"] = carried(seam.retreat, seam.points[-1], points[-1])
    touched = [{"index": i, "position_before": list(seam.points[i].position), "position": list(points[i].position),
                "rpy_before_deg": list(seam.points[i].rpy_deg), "rpy_deg": list(points[i].rpy_deg)} for i in idx]
    return seam.model_copy(update=update), touched


def apply_overrides(seams: Any, overrides: Overrides) -> tuple[Any, list[AppliedEdit]]:
    """The :class:`~olp_core.domain.SeamSet` ``seams`` with every edit of ``overrides``
    applied in file order, and what each edit did.

    :raises UserInputError: an edit names a seam the classifier did not make, a point the
        seam does not have, or a point given as a robot configuration (file and line of
        the edit)."""
    by_id = {s.id: i for i, s in enumerate(seams.seams)}
    out = list(seams.seams)
    applied: list[AppliedEdit] = []
    for k, (edit, line) in enumerate(zip(overrides.edits, overrides.lines)):
        if edit.seam not in by_id:
            raise UserInputError(f"edits[{k}].seam: the classifier made no seam {edit.seam!r} (the CAD file "
                                 f"changed?): expected one of {_some_ids(list(by_id))}; remove or re-key the edit",
                                 path=overrides.path, line=line)
        i = by_id[edit.seam]
        try:
            out[i], touched = edited_seam(out[i], edit)
        except ValueError as exc:
            raise UserInputError(f"edits[{k}]: {exc}", path=overrides.path, line=line) from None
        applied.append(AppliedEdit(edit, line, touched))
    return seams.model_copy(update={"seams": out}), applied


def _some_ids(ids: list[str], most: int = 8) -> str:
    shown = ", ".join(ids[:most])
    return shown + (f" … ({len(ids)} seams)" if len(ids) > most else "")


def overrides_record(overrides: Overrides, applied: list[AppliedEdit], shown_path: str) -> dict[str, Any]:
    """What the run writes as :data:`RECORD_FILE` and ``summary.json["overrides"]`` holds
    (without the per-point detail)."""
    return {"file": shown_path, "sha256": overrides.sha256, "edits": len(applied),
            "seams": len({a.edit.seam for a in applied}), "applied": [a.record() for a in applied]}


def overrides_section(record: dict[str, Any]) -> Any:
    """The report's "operator overrides" section of a run's :data:`RECORD_FILE` record."""
    from olp_core.sections import ReportSection, ReportTable

    rows = []
    for a in record["applied"]:
        e = SeamEdit.model_validate({k: v for k, v in a.items() if k not in ("line", "points")})
        rows.append([e.seam, "all" if e.point is None else str(e.point), e.describe(), e.note,
                     "—" if a.get("line") is None else str(a["line"])])
    return ReportSection(
        key="operator_overrides", title="operator overrides",
        table=ReportTable(columns=["seam", "point", "edit", "note", "line"], rows=rows, left=["edit", "note"],
                          caption=f"{record['edits']} edit(s) on {record['seams']} seam(s) from {record['file']}, "
                                  "applied after classify"),
        data={"file": record["file"], "edits": record["edits"], "seams": record["seams"]})


def merged_edits(edits: list[SeamEdit], new: SeamEdit) -> list[SeamEdit]:
    """``edits`` with ``new`` merged in: added to the edit of the same seam and point (its
    moves and turns summed, the notes joined with "; "), else appended. An edit whose
    sum is zero is removed."""
    out = list(edits)
    for i, e in enumerate(out):
        if e.key() == new.key():
            summed = {k: getattr(e, k) + getattr(new, k) for k in MOVE_KEYS + TURN_KEYS}
            if not any(abs(x) > 1e-12 for x in summed.values()):
                del out[i]
                return out
            note = "; ".join(x for x in (e.note, new.note) if x)
            out[i] = SeamEdit(seam=e.seam, point=e.point, note=note, **summed)
            return out
    out.append(new)
    return out


def save_override(file: str | Path, seam_id: str, edit: SeamEdit | dict[str, Any]) -> Path:
    """Merge ``edit`` of seam ``seam_id`` into an overrides file (:func:`merged_edits`) and
    write it atomically (a temporary file in the same folder, renamed over it).

    ``file`` is the overrides file, or a job file: then the job's ``overrides:`` file (a
    job without one gets none: name the file in the job first). A file that does not exist
    yet is created. The file is rewritten from its data: **comments are not kept** (the
    header says so); the edits' ``note`` is where the who and why go.

    :returns: the overrides file written.
    :raises UserInputError: the file does not validate, or a job without ``overrides:``."""
    import os
    import tempfile

    import yaml

    path = Path(file)
    if path.suffix in (".yaml", ".yml") and path.is_file() and _is_job(path):
        from olp_core.jobs import load_job

        loaded = load_job(path)
        if not loaded.job.overrides:
            raise UserInputError("the job names no overrides file: add 'overrides: FILE' to it first", path=path)
        path = loaded.resolve(loaded.job.overrides)
    data = dict(edit) if isinstance(edit, dict) else edit.model_dump(exclude_defaults=True)
    data["seam"] = seam_id
    new = SeamEdit.model_validate(data)
    edits = load_overrides(path).edits if path.exists() else []
    edits = merged_edits(edits, new)
    body = {"edits": [e.model_dump(exclude_defaults=True) for e in edits]}
    text = ("# olp operator overrides (olp_core/overrides.py): written by save_override; comments are not kept,\n"
            "# put the who and why in each edit's note. Moves in {W} mm, turns in deg, all deltas.\n"
            + yaml.safe_dump(body, sort_keys=False, allow_unicode=True))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _is_job(path: Path) -> bool:
    """Whether a YAML file is a job (has ``stages``) rather than an overrides file."""
    try:
        data, _ = _read_yaml(path)
    except UserInputError:
        return False
    return isinstance(data, dict) and "stages" in data
