"""The marker that makes a folder an olp output folder, and what it says the folder holds.

``.olp-output`` (:data:`MARKER`) is JSON (:class:`OutputMarker`): the output format, the job's
name, the olp version and, per stage, its implementation and the files it wrote. olp replaces
or reuses (``--from``) only a folder with a marker of this format (:data:`FORMAT`), and only
when the folder holds nothing the marker does not list (:func:`foreign_files`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path, PurePosixPath

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from olp_core.errors import OutputFolderError

MARKER = ".olp-output"
"""The file that makes a folder an olp output folder (:class:`OutputMarker` as JSON)."""
FORMAT = 1
"""The output format this olp writes and reads: the marker's shape and the artifacts' JSON."""
SUMMARY = "summary.json"
ARTIFACTS = "artifacts"


class StageRecord(BaseModel):
    """What one stage of a run left in the output folder: its implementation, the files it
    wrote (relative POSIX paths, its ``artifacts/<stage>.json`` not included) and the
    fingerprint of what the job gave it (:func:`olp_core.artifacts.stage_fingerprint`; empty
    when unknown)."""

    model_config = ConfigDict(extra="forbid")

    use: str
    files: list[str] = Field(default_factory=list)
    fingerprint: str = ""


class OutputMarker(BaseModel):
    """The content of :data:`MARKER`: output format, job name, olp version, per stage its
    :class:`StageRecord`, and the files no stage claimed (``other_files``)."""

    model_config = ConfigDict(extra="forbid")

    olp_output: int
    job: str
    olp_version: str = ""
    stages: dict[str, StageRecord] = Field(default_factory=dict)
    other_files: list[str] = Field(default_factory=list)

    def claimed(self) -> set[str]:
        """Every path (relative, POSIX) olp wrote into the folder: marker, summary, artifacts, files."""
        out = {MARKER, SUMMARY, *self.other_files}
        for stage, rec in self.stages.items():
            out.add(f"{ARTIFACTS}/{stage}.json")
            out.update(rec.files)
        return out


def read_marker(folder: Path, *, shown: str | Path | None = None) -> OutputMarker | None:
    """The marker of ``folder``, or ``None`` when it has none.

    :param shown: the folder as the user named it, for messages (default ``folder``).
    :raises OutputFolderError: the marker is not a file olp wrote, or of another format.
    """
    folder = Path(folder)
    where = Path(shown) / MARKER if shown is not None else folder / MARKER
    p = folder / MARKER
    if not p.exists() and not p.is_symlink():
        return None
    if p.is_symlink() or not p.is_file():
        raise OutputFolderError("expected the marker file olp writes, found something else; "
                                "this is not an olp output folder", path=where)
    try:
        with open(p, "rb") as fh:
            raw = fh.read((1 << 22) + 1)
        if len(raw) > 1 << 22:
            raise ValueError("larger than the 4 MiB a marker may have")
        data = json.loads(raw.decode("utf-8"))
    except (OSError, ValueError) as exc:
        raise OutputFolderError(f"not an olp output marker ({exc})", path=where) from None
    fmt = data.get("olp_output") if isinstance(data, dict) else None
    if not isinstance(fmt, int) or isinstance(fmt, bool):
        raise OutputFolderError("not an olp output marker (no 'olp_output' format number)", path=where)
    if fmt != FORMAT:
        newer = "a newer" if fmt > FORMAT else "an older"
        raise OutputFolderError(f"written by {newer} olp (output format {fmt}; this olp writes format {FORMAT}): "
                                "olp will not replace or reuse it; remove the folder or choose another --out",
                                path=where)
    try:
        marker = OutputMarker.model_validate(data)
    except ValidationError as exc:
        e = exc.errors()[0]
        raise OutputFolderError(f"not an olp output marker: {'.'.join(map(str, e['loc']))}: {e['msg']}",
                                path=where) from None
    for f in marker.claimed():
        if not is_inside(f):
            raise OutputFolderError(f"the marker lists {f!r}, a path outside the folder", path=where)
    return marker


def is_olp_output(folder: Path) -> bool:
    """True when ``folder`` holds a marker olp wrote in this output format."""
    try:
        return read_marker(folder) is not None
    except OutputFolderError:
        return False


def files_in(folder: Path) -> list[str]:
    """Every entry of ``folder`` that is not a folder (files, links, ...), as sorted relative
    POSIX paths; symbolic links to folders are listed, not followed."""
    folder = Path(folder)
    out = []
    for root, dirs, files in os.walk(folder):
        rel = Path(root).relative_to(folder)
        for d in list(dirs):
            if os.path.islink(os.path.join(root, d)):
                dirs.remove(d)
                files.append(d)
        out += [(rel / f).as_posix() for f in files]
    return sorted(out)


def foreign_files(folder: Path, marker: OutputMarker) -> list[str]:
    """Entries of ``folder`` its ``marker`` does not list: files olp did not write there."""
    claimed = marker.claimed()
    return [f for f in files_in(folder) if f not in claimed]


def is_inside(rel: str) -> bool:
    p = PurePosixPath(rel)
    return bool(rel) and not p.is_absolute() and ".." not in p.parts and "\\" not in rel and "\0" not in rel


def own_marker(folder: Path) -> OutputMarker:
    """The marker a run is writing into its (temporary) ``folder``: olp's own, not checked."""
    return OutputMarker.model_validate_json((Path(folder) / MARKER).read_bytes())


def write_marker(folder: Path, marker: OutputMarker) -> None:
    """Write ``marker`` into ``folder`` (indented JSON, stable key order)."""
    (Path(folder) / MARKER).write_text(json.dumps(marker.model_dump(), indent=2) + "\n", encoding="utf-8")
