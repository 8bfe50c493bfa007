"""``olp dsme vision``: the marker observation file the emulated vision sensor writes for a block.

The block and its nominal placement come from a job file (the block read by the job's
``read`` stage with its options: one ``input`` at ``cell.placement``, or one of its
``blocks:`` at its ``placement``) or from a run's output folder (the block of
``artifacts/read.json`` at the job's placement, or where the run's arranger put it,
``artifacts/arrange.json``). The file is
written atomically: a temporary file beside it, renamed when complete.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from olp_core.domain import Block
from olp_core.domain.cell import Placement
from olp_core.errors import OptionsError, UserInputError

BLOCK_ARTIFACT_MAX_BYTES = 64 << 20
"""Largest ``artifacts/*.json`` read, bytes (fr65's read.json is about 0.4 MB)."""


@dataclass(frozen=True)
class BlockOnFloor:
    """A block of a job: its ``name`` in the job, the ``block`` in its own {O}, where the work
    order puts it (``nominal``, {O} in {W}, mm and degrees), where it came from, and the
    cell (its gantry and vision sensor)."""

    name: str
    block: Block
    nominal: Placement
    source: str
    cell: Any = None


def _pick(names: list[str], block_name: str | None, where: str) -> str:
    if block_name is None:
        if len(names) == 1:
            return names[0]
        raise UserInputError(f"--block: {where} holds the blocks {', '.join(names)}; name one")
    if block_name not in names:
        raise UserInputError(f"--block {block_name}: no such block; {where} holds the block"
                             f"{'s' if len(names) > 1 else ''} {', '.join(names)}")
    return block_name


def _block_of_job(path: Path, block_name: str | None, plugins: Any = None) -> BlockOnFloor:
    """Read the block with the job's own reader and options: one ``input`` file at
    ``cell.placement``, or the named one of its ``blocks:`` at its ``placement``."""
    from pydantic import ValidationError

    from olp_core.context import StageContext
    from olp_core.jobs import load_job
    from olp_core.plugins import load_plugins

    loaded = load_job(path)
    cell = loaded.job.cell
    spec = loaded.job.stage("read")
    if spec is None or not (spec.input or spec.blocks):
        raise UserInputError("the job has no 'read' stage with an input file: no block to look at", path=path)
    entry = (plugins or load_plugins(strict=False)).registry.get("cad_reader", spec.use)
    if spec.blocks:
        name = _pick([b.name for b in spec.blocks], block_name, str(path))
        bspec = next(b for b in spec.blocks if b.name == name)
        if bspec.placement is None:
            raise UserInputError(f"block {name} has no placement in the job (an arranger places it): give the "
                                 "output folder of a run of the job instead", path=path)
        raw, rel, nominal = spec.block_options(bspec), bspec.input, bspec.placement
    else:
        name, raw, rel, nominal = None, spec.options, spec.input, cell.placement
    try:
        options = entry.impl.Options.model_validate(raw)
    except ValidationError as exc:
        raise OptionsError(f"read: {spec.use}: {exc.errors()[0]['msg']}", path=path) from None
    with tempfile.TemporaryDirectory(prefix="olp-vision-") as tmp:
        ctx = StageContext(cell=cell, out_dir=Path(tmp), job_dir=loaded.folder, job_name=loaded.job.name)
        block = entry.impl(options).read(loaded.resolve(rel), ctx)
    if name is None:
        name = _pick([block.name], block_name, str(path))
    return BlockOnFloor(name, block, nominal, str(path), cell)


def _json_artifact(path: Path, models: tuple[Any, ...], what: str) -> Any:
    """The first of ``models`` that ``path`` (at most :data:`BLOCK_ARTIFACT_MAX_BYTES`) validates as."""
    from pydantic import ValidationError

    from olp_core.limits import regular_file_bytes

    data = regular_file_bytes(path, max_bytes=BLOCK_ARTIFACT_MAX_BYTES, what=what)
    first = None
    for model in models:
        try:
            return model.model_validate_json(data)
        except ValidationError as exc:
            first = first or exc
    raise UserInputError(f"not {what}: {first.errors()[0]['msg']}", path=path) from None


def _block_of_run(folder: Path, block_name: str | None) -> BlockOnFloor:
    """The block of a run's ``artifacts/read.json`` (the job's blocks) at its nominal pose:
    the job's placement, or where the run's arranger put it (``artifacts/arrange.json``)."""
    from olp_core.domain import BlockSet
    from olp_core.jobs import load_job

    artifact = folder / "artifacts" / "read.json"
    summary = folder / "summary.json"
    if not artifact.is_file() or not summary.is_file():
        raise UserInputError("not the output folder of a run (expected artifacts/read.json and summary.json), "
                             "nor a job file", path=folder)
    try:
        job_file = json.loads(summary.read_text(encoding="utf-8"))["job_file"]
    except (OSError, ValueError, KeyError, TypeError):
        raise UserInputError("summary.json names no job file (key job_file): the block's placement is unknown",
                             path=summary) from None
    cell = load_job(Path(job_file)).job.cell
    cad = _json_artifact(artifact, (BlockSet, Block), "a read stage's artifact (artifacts/read.json)")
    if isinstance(cad, Block):  # a run of an olp before floors: read.json is the block itself
        return BlockOnFloor(_pick([cad.name], block_name, str(artifact)), cad, cell.placement, str(artifact), cell)
    name = _pick(cad.names(), block_name, str(artifact))
    entry = cad.get(name)
    nominal = entry.placement
    if nominal is None:
        arranged = folder / "artifacts" / "arrange.json"
        if not arranged.is_file():
            raise UserInputError(f"block {name} has no placement in the job and the run has no "
                                 "artifacts/arrange.json: its nominal pose is unknown", path=folder)
        floor = _json_artifact(arranged, (Block,), "an arrange stage's artifact (artifacts/arrange.json)")
        member = next((m for m in [*floor.members, *floor.left_off] if m.name == name), None)
        if member is None or member.pose_source != "arranged":
            why = "is not on it" if member is None else f"has the pose its {member.pose_source} gave"
            raise UserInputError(f"block {name} {why} in artifacts/arrange.json: its arranged (nominal) pose is "
                                 "unknown", path=arranged)
        nominal = member.placement
    return BlockOnFloor(name, entry.block, nominal, str(artifact), cell)


def block_on_floor(source: Path, block_name: str | None = None, *, plugins: Any = None) -> BlockOnFloor:
    """The block ``block_name`` (may be left out for a job of one block) of a job file or of a
    run's output folder ``source``, with its nominal placement. ``plugins``: the registry
    whose CAD reader reads a job's block (default: the installed plugins)."""
    if source.is_dir():
        return _block_of_run(source, block_name)
    if source.is_file():
        return _block_of_job(source, block_name, plugins)
    raise UserInputError("no such job file or output folder", path=source)


def parse_offset(text: str) -> tuple[float, float, float]:
    """``"DX_MM,DY_MM,DRZ_DEG"`` → three finite numbers."""
    from olp_core.limits import ascii_number

    parts = [p.strip() for p in text.split(",")]
    vals = [ascii_number(p) for p in parts]
    if len(parts) != 3 or any(v is None for v in vals):
        raise UserInputError(f"--offset {text!r}: expected DX_MM,DY_MM,DRZ_DEG (three numbers, e.g. 4.0,-3.5,1.2)")
    return vals[0], vals[1], vals[2]  # type: ignore[return-value]


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder, renamed when
    complete: the path holds the old file or the whole new one, never half of it."""
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise UserInputError("cannot write: its folder does not exist", path=path)
    if path.is_dir():
        raise UserInputError("cannot write: is a folder", path=path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except OSError as exc:
        raise UserInputError(f"cannot write: {exc.strerror or exc}", path=path) from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def emulate_marker_file(source: Path, out: Path, *, block_name: str | None, offset: tuple[float, float, float],
                        noise_mm: float = 0.0, seed: int = 0, gantry_rz_deg: float = 0.0,
                        field_mm: float | None = None, offset_mm: float | None = None,
                        plugins: Any = None) -> dict[str, Any]:
    """Write the marker file the vision sensor reports for the block of ``source`` lying
    ``offset`` = (dx mm, dy mm, drz deg) off its nominal placement (see
    :func:`olp_dsme_controller.vision.offset_placement`); return what was written. The
    sensor's offset is the cell's ``vision.offset_mm`` unless ``offset_mm`` is given."""
    import numpy as np

    from olp_core.floor.markers import design_markers_mm, marker_file_text, outline_centroid_mm
    from olp_dsme_controller.vision import FIELD_HALF_WIDTH_MM, VisionSensor, offset_placement, sense_markers

    found = block_on_floor(source, block_name, plugins=plugins)
    design = design_markers_mm(found.block)
    cell_offset = getattr(getattr(found.cell, "vision", None), "offset_mm", 300.0)
    sensor = VisionSensor(offset_mm=cell_offset if offset_mm is None else offset_mm,
                          field_mm=FIELD_HALF_WIDTH_MM if field_mm is None else field_mm, sigma_mm=noise_mm)
    true = offset_placement(found.nominal, outline_centroid_mm(found.block), *offset)
    readings = sense_markers(design, found.nominal, true, sensor=sensor, rng=np.random.default_rng(seed),
                             gantry_rz_deg=gantry_rz_deg, block=found.name,
                             gantry=getattr(found.cell, "gantry", None))
    n = found.nominal
    comment = (f"olp dsme vision: block {found.name}, nominal placement x {n.x_mm:g} mm, y {n.y_mm:g} mm, "
               f"rz {n.rz_deg:g} deg\n"
               f"injected offset {offset[0]:g} mm, {offset[1]:g} mm, {offset[2]:g} deg (about the block's centre); "
               f"noise sigma {noise_mm:g} mm, seed {seed}; sensor offset {sensor.offset_mm:g} mm")
    write_text_atomic(out, marker_file_text(readings, comment=comment))
    return {"block": found.name, "file": str(out), "nominal": n.model_dump(), "true": true.model_dump(),
            "design_markers_mm": design.round(4).tolist(), "readings": [r.model_dump() for r in readings]}
