"""``olp dsme vision``: the marker observation file the emulated vision sensor writes for a block.

The block and its nominal placement come from a job file (the block read by the job's
``read`` stage, placed at ``cell.placement``) or from a run's output folder (the block of
``artifacts/read.json``, placed as the job named in ``summary.json`` says). The file is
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


@dataclass(frozen=True)
class BlockOnFloor:
    """A block, where the work order puts it ({O} in {W}, mm and degrees) and the cell's
    gantry (``None`` when unknown)."""

    block: Block
    nominal: Placement
    source: str
    gantry: Any = None


def _block_of_job(path: Path) -> BlockOnFloor:
    from pydantic import ValidationError

    from olp_core.context import StageContext
    from olp_core.jobs import load_job
    from olp_core.plugins import load_plugins

    loaded = load_job(path)
    spec = loaded.job.stage("read")
    if spec is None or not spec.input:
        raise UserInputError("the job has no 'read' stage with an input file: no block to look at", path=path)
    entry = load_plugins(strict=False).registry.get("cad_reader", spec.use)
    try:
        options = entry.impl.Options.model_validate(spec.options)
    except ValidationError as exc:
        raise OptionsError(f"read: {spec.use}: {exc.errors()[0]['msg']}", path=path) from None
    with tempfile.TemporaryDirectory(prefix="olp-vision-") as tmp:
        ctx = StageContext(cell=loaded.job.cell, out_dir=Path(tmp), job_dir=loaded.folder, job_name=loaded.job.name)
        block = entry.impl(options).read(loaded.resolve(spec.input), ctx)
    return BlockOnFloor(block, loaded.job.cell.placement, str(path), loaded.job.cell.gantry)


def _block_of_run(folder: Path) -> BlockOnFloor:
    from olp_core.jobs import load_job
    from olp_dsme_controller.commands import _block_artifact

    artifact = folder / "artifacts" / "read.json"
    summary = folder / "summary.json"
    if not artifact.is_file() or not summary.is_file():
        raise UserInputError("not the output folder of a run (expected artifacts/read.json and summary.json), "
                             "nor a job file", path=folder)
    block = _block_artifact(artifact)
    try:
        job_file = json.loads(summary.read_text(encoding="utf-8"))["job_file"]
    except (OSError, ValueError, KeyError, TypeError):
        raise UserInputError("summary.json names no job file (key job_file): the block's placement is unknown",
                             path=summary) from None
    cell = load_job(Path(job_file)).job.cell
    return BlockOnFloor(block, cell.placement, str(artifact), cell.gantry)


def block_on_floor(source: Path, block_name: str | None = None) -> BlockOnFloor:
    """The block of a job file or of a run's output folder ``source``, with its nominal
    placement; ``block_name``, when given, must be that block's name."""
    if source.is_dir():
        found = _block_of_run(source)
    elif source.is_file():
        found = _block_of_job(source)
    else:
        raise UserInputError("no such job file or output folder", path=source)
    if block_name is not None and block_name != found.block.name:
        raise UserInputError(f"--block {block_name}: no such block; {found.source} holds the block "
                             f"{found.block.name!r}")
    return found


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
                        field_mm: float | None = None, offset_mm: float | None = None) -> dict[str, Any]:
    """Write the marker file the vision sensor reports for the block of ``source`` lying
    ``offset`` = (dx mm, dy mm, drz deg) off its nominal placement (see
    :func:`olp_dsme_controller.vision.offset_placement`); return what was written."""
    import numpy as np

    from olp_core.floor.markers import design_markers_mm, marker_file_text, outline_centroid_mm
    from olp_dsme_controller.vision import FIELD_HALF_WIDTH_MM, VisionSensor, offset_placement, sense_markers

    found = block_on_floor(source, block_name)
    design = design_markers_mm(found.block)
    sensor = VisionSensor(offset_mm=300.0 if offset_mm is None else offset_mm,
                          field_mm=FIELD_HALF_WIDTH_MM if field_mm is None else field_mm, sigma_mm=noise_mm)
    true = offset_placement(found.nominal, outline_centroid_mm(found.block), *offset)
    readings = sense_markers(design, found.nominal, true, sensor=sensor, rng=np.random.default_rng(seed),
                             gantry_rz_deg=gantry_rz_deg, block=found.block.name, gantry=found.gantry)
    n = found.nominal
    comment = (f"olp dsme vision: block {found.block.name}, nominal placement x {n.x_mm:g} mm, y {n.y_mm:g} mm, "
               f"rz {n.rz_deg:g} deg\n"
               f"injected offset {offset[0]:g} mm, {offset[1]:g} mm, {offset[2]:g} deg (about the block's centre); "
               f"noise sigma {noise_mm:g} mm, seed {seed}; sensor offset {sensor.offset_mm:g} mm")
    write_text_atomic(out, marker_file_text(readings, comment=comment))
    return {"block": found.block.name, "file": str(out), "nominal": n.model_dump(), "true": true.model_dump(),
            "design_markers_mm": design.round(4).tolist(), "readings": [r.model_dump() for r in readings]}
