"""The designation file: the operator's clicks on one camera's image, and the polygon.

CSV (UTF-8), lines starting with ``#`` are comments; one header row
``kind,label,camera,u_px,v_px``; then one row per point:

- ``kind``: ``target`` (a point to put the tool on) or ``polygon`` (a vertex of the
  region of interest, in drawing order; the polygon is closed implicitly);
- ``label``: the target's name (a dot number 1..130 of seed 2's sheet is scored against
  the rig's truth); for polygon rows, the vertex number;
- ``camera``: the camera whose image was clicked, 1-based; every polygon vertex on one camera;
- ``u_px``, ``v_px``: the image point, pixels, x right, y down, origin the top-left corner.

An optional comment ``# rig: seed=2 surface=plane cameras=3`` records the rig the clicks
were made on; a reader checks it against the rig it simulates.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

HEADER = ["kind", "label", "camera", "u_px", "v_px"]


@dataclass
class Designation:
    labels: list[str] = field(default_factory=list)
    cameras: list[int] = field(default_factory=list)  # 0-based
    clicks_px: list[tuple[float, float]] = field(default_factory=list)
    lines: list[int] = field(default_factory=list)
    polygon_px: list[tuple[float, float]] = field(default_factory=list)
    polygon_camera: int | None = None  # 0-based
    rig: dict[str, str] = field(default_factory=dict)


def read_designation(path: str | Path, n_cameras: int) -> Designation:
    """Parse a designation file; bad input raises CadFileError with line and column."""
    import csv

    from olp_core.errors import CadFileError
    from olp_core.limits import MAX_TASK_CSV_BYTES, MAX_TASKS, ascii_number, regular_file_bytes

    p = Path(path)
    data = regular_file_bytes(p, max_bytes=MAX_TASK_CSV_BYTES, what="a CSM designation CSV file", error=CadFileError)
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise CadFileError(f"not UTF-8 text ({exc.reason})", path=p) from None
    out = Designation()
    header = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            body = line[1:].strip()
            if body.startswith("rig:"):
                for item in body[4:].split():
                    k, _, v = item.partition("=")
                    out.rig[k] = v
            continue
        cells = [c.strip() for c in next(csv.reader([raw]))]
        if not header:
            if [c.lower() for c in cells] != HEADER:
                raise CadFileError(f"expected the header {','.join(HEADER)!r}, found {line!r}", path=p, line=lineno)
            header = True
            continue
        if len(cells) != len(HEADER):
            raise CadFileError(f"{len(cells)} values, the header has {len(HEADER)} columns", path=p, line=lineno)

        def col(i: int, parts=raw.split(",")) -> int:
            return sum(len(c) + 1 for c in parts[:i]) + 1

        kind, label = cells[0].lower(), cells[1]
        if kind not in ("target", "polygon"):
            raise CadFileError(f"kind must be 'target' or 'polygon', not {cells[0]!r}", path=p, line=lineno, column=1)
        if not label:
            raise CadFileError("empty label", path=p, line=lineno, column=col(1))
        if not cells[2].isdigit() or not 1 <= int(cells[2]) <= n_cameras:
            raise CadFileError(f"camera must be a number 1..{n_cameras}, not {cells[2]!r}", path=p, line=lineno,
                               column=col(2))
        cam = int(cells[2]) - 1
        uv = []
        for i in (3, 4):
            v = ascii_number(cells[i])
            if v is None or not abs(v) <= 1e6:
                raise CadFileError(f"{HEADER[i]} must be a pixel coordinate, not {cells[i]!r}", path=p, line=lineno,
                                   column=col(i))
            uv.append(v)
        if kind == "polygon":
            if out.polygon_camera is not None and cam != out.polygon_camera:
                raise CadFileError(f"polygon vertex on camera {cam + 1}, the polygon's earlier vertices are on camera "
                                   f"{out.polygon_camera + 1}", path=p, line=lineno, column=col(2))
            out.polygon_camera = cam
            out.polygon_px.append((uv[0], uv[1]))
            continue
        if label in out.labels:
            raise CadFileError(f"target {label!r} appears twice (first on line {out.lines[out.labels.index(label)]})",
                               path=p, line=lineno, column=col(1))
        if len(out.labels) >= MAX_TASKS:
            raise CadFileError(f"more than {MAX_TASKS:,} targets (docs/limits.md)", path=p, line=lineno)
        out.labels.append(label)
        out.cameras.append(cam)
        out.clicks_px.append((uv[0], uv[1]))
        out.lines.append(lineno)
    if not header:
        raise CadFileError(f"no header row: expected {','.join(HEADER)!r}", path=p, line=1)
    if not out.labels:
        raise CadFileError("no target rows", path=p)
    from olp_csm.polygon import polygon_problem

    why = polygon_problem(np.array(out.polygon_px).reshape(-1, 2))
    if why:
        raise CadFileError(f"the operator's polygon: {why}", path=p)
    return out


def designation_text(labels, cameras, clicks_px, polygon_px, polygon_camera: int, rig_note: str,
                     comment: str = "") -> str:
    """The file's text (cameras 0-based here, written 1-based; coordinates to 0.001 px)."""
    rows = ["# olp-csm designation file: points clicked on camera images (pixels, x right, y down)"]
    if comment:
        rows.append(f"# {comment}")
    rows += [f"# rig: {rig_note}", ",".join(HEADER)]
    rows += [f"polygon,{i + 1},{polygon_camera + 1},{u:.3f},{v:.3f}" for i, (u, v) in enumerate(polygon_px)]
    rows += [f"target,{lab},{c + 1},{u:.3f},{v:.3f}" for lab, c, (u, v) in zip(labels, cameras, clicks_px)]
    return "\n".join(rows) + "\n"


def rig_note(spec) -> str:
    """The ``# rig:`` comment of a rig spec."""
    return f"seed={spec.seed} surface={spec.surface} cameras={spec.cameras}"


def dot_designation_text(rig, camera: int = 0) -> str:
    """The 130 dot centres as the operator clicks them on camera ``camera`` (with the rig's
    click noise), and the polygon around the panel: a self-contained designation file."""
    labels, uv, seen = rig.dot_clicks(camera)
    keep = [i for i in range(len(labels)) if seen[i]]
    return designation_text([labels[i] for i in keep], [camera] * len(keep), uv[keep], rig.operator_polygon(camera),
                            camera, rig_note(rig.spec),
                            comment=f"seed 2 Fig. 6: the 10 x 13 dot centres clicked on camera {camera + 1}, "
                                    f"click noise {rig.spec.click_noise():g} px")
