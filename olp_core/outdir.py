"""The output folder: recognised by olp's marker, built in a temporary sibling folder, moved
into place on success.

- A folder is olp's output when it holds the marker ``.olp-output`` (:data:`MARKER`), a JSON
  file naming the job, the output format and, per stage, the files that stage wrote. Only
  such a folder, an empty one or a missing one is replaced; and only when it holds nothing
  the marker does not list (:func:`check_output_target`).
- :func:`staged_output` builds the run in ``.NAME.tmp-HOST-PID-XXXX`` next to the target and
  moves it into place only when the run succeeded. A failure, Ctrl-C, SIGTERM or SIGHUP removes
  the temporary folder and leaves the target as it was (a signal exits with 128 + its number);
  a temporary folder left by a killed run (SIGKILL, power loss) is removed by the next run into
  the same target once its process is gone.
- A full disk or a read-only folder is one :class:`OutputFolderError` line; error messages
  name the user's output folder, never the temporary one.
"""

from __future__ import annotations

import os
import re
import shutil
import socket
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path, PurePosixPath
from typing import TYPE_CHECKING, Iterable, Iterator

from olp_core.errors import OutputFolderError, RunInterrupted
from olp_core.output_faults import WRITE_DENIED, WRITE_FULL, ExitOnSignals, retarget, write_failure
from olp_core.output_marker import (ARTIFACTS, FORMAT, MARKER, SUMMARY, OutputMarker, StageRecord, files_in,
                                    foreign_files, is_olp_output, own_marker, read_marker, write_marker)

if TYPE_CHECKING:
    from olp_core.artifacts import SavedRun

__all__ = ["ARTIFACTS", "FORMAT", "MARKER", "SUMMARY", "OutputMarker", "StageRecord", "check_output_target",
           "files_in", "foreign_files", "is_olp_output", "read_marker", "record_stage_files",
           "remove_stale_temporaries", "staged_output"]

LEGACY_TEMP_AGE_S = 12 * 3600
"""A temporary folder of an olp older than the marker (no owner in its name) is removed once
it is this old (s): no run takes that long."""


# --------------------------------------------------------------------------------------
# may this folder be replaced?
# --------------------------------------------------------------------------------------


def check_output_target(target: Path, inputs: Iterable[Path] = ()) -> None:
    """Refuse an output folder that replacing would destroy someone's files.

    ``target`` may be missing, an empty folder, or an olp output folder (it holds the
    :data:`MARKER` of this format) holding only what the marker lists. A symbolic link is
    followed (the folder it points to is replaced, the link kept). Refused: a file; a link to
    nothing; a folder with other content; a folder holding one of the run's ``inputs`` (the job
    file, the CAD file, ...) or being one of their folders; the output of an olp older than the
    marker (it holds ``summary.json`` but no marker).

    :raises OutputFolderError: naming the folder as given and what was expected.
    """
    target = Path(target)
    if target.is_symlink() and not target.exists():
        raise OutputFolderError(f"the output folder is a symbolic link to {os.readlink(target)}, which does not "
                                "exist: create that folder or give another --out", path=target)
    if target.exists() and not target.is_dir():
        raise OutputFolderError("the output folder is a file: expected a folder (new, empty or an earlier olp "
                                "output)", path=target)
    where = target.resolve()
    for p in inputs:
        rp = Path(p).resolve()
        if rp == where or where in rp.parents:
            raise OutputFolderError(f"the output folder holds this run's input {p}: it would be replaced; "
                                    "choose another output folder", path=target)
    if not target.is_dir():
        return
    marker = read_marker(target, shown=target)
    if marker is None:
        entries = files_in(target)
        if not entries:
            return
        if (target / SUMMARY).is_file():
            raise OutputFolderError(f"the folder holds {SUMMARY} but no {MARKER}: the output of an olp older than "
                                    f"output format {FORMAT}, or not olp's; olp will not replace it. Delete it "
                                    "yourself (or move what you keep) and run again, or choose another --out",
                                    path=target)
        raise OutputFolderError(f"the output folder is not an olp output folder (no {MARKER}) and not empty "
                                f"({_some(entries)}): olp replaces its output folder, so it will not overwrite "
                                "these files; choose a new or empty folder", path=target)
    foreign = foreign_files(target, marker)
    if foreign:
        raise OutputFolderError(f"the olp output folder also holds files olp did not write ({_some(foreign)}): "
                                "a run replaces the folder and would delete them; move them elsewhere first",
                                path=target)


def _some(names: list[str], n: int = 3) -> str:
    more = f" and {len(names) - n} more" if len(names) > n else ""
    return ", ".join(names[:n]) + more


# --------------------------------------------------------------------------------------
# temporary folders: names that say whose they are, and removing those of dead runs
# --------------------------------------------------------------------------------------


def _host() -> str:
    h = re.sub(r"[^A-Za-z0-9_]+", "_", socket.gethostname())[:32]
    return h or "host"


def _stem(real: Path) -> str:
    return real.name[:100]


def _temp_pattern(real: Path) -> re.Pattern[str]:
    return re.compile(rf"^\.{re.escape(_stem(real))}\.(?P<kind>tmp|old)-"
                      rf"(?:(?P<host>[A-Za-z0-9_]+)-(?P<pid>\d+)-)?(?P<rand>[A-Za-z0-9_]{{8}})$")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True
    return True


def remove_stale_temporaries(target: Path) -> list[Path]:
    """Remove the temporary folders of earlier runs into ``target`` whose process is gone.

    A folder ``.NAME.tmp-HOST-PID-XXXX`` (a run's unfinished output) or ``.NAME.old-HOST-PID-XXXX``
    (the previous output while the new one moves into place) is stale when HOST is this
    machine and PID no longer runs. A stale ``.old-`` folder is moved back to ``target`` when
    ``target`` is missing (the run was killed between the two renames) and it is an olp output;
    otherwise removed. Folders of an olp older than these names (``.NAME.tmp-XXXX``) are removed
    once :data:`LEGACY_TEMP_AGE_S` old. Folders of other machines and of live processes stay.

    :returns: the folders removed or moved back. Failures to remove are ignored.
    """
    real = Path(target).resolve()
    parent = real.parent
    pattern = _temp_pattern(real)
    host, now = _host(), time.time()
    done: list[Path] = []
    try:
        entries = sorted(parent.iterdir())
    except OSError:
        return done
    for p in entries:
        m = pattern.match(p.name)
        if not m or p.is_symlink() or not p.is_dir():
            continue
        if m["pid"] is None:
            try:
                stale = m["kind"] == "tmp" and now - p.stat().st_mtime > LEGACY_TEMP_AGE_S
            except OSError:
                continue
        else:
            stale = m["host"] == host and not _alive(int(m["pid"]))
        if not stale:
            continue
        if m["kind"] == "old" and not real.exists() and is_olp_output(p):
            try:
                os.replace(p, real)
                done.append(p)
                continue
            except OSError:
                pass
        shutil.rmtree(p, ignore_errors=True)
        if not p.exists():
            done.append(p)
    return done


# --------------------------------------------------------------------------------------
# the staged output
# --------------------------------------------------------------------------------------


@contextmanager
def staged_output(target: Path, *, job_name: str = "job", keep: "SavedRun | None" = None) -> Iterator[Path]:
    """Yield a temporary folder next to ``target``; on normal exit it replaces ``target``.

    :param job_name: the job's name, written into the output's :data:`MARKER`.
    :param keep: for ``olp run --from``: the stages not rerun
        (:func:`olp_core.artifacts.load_saved_artifacts`); their ``artifacts/<stage>.json``, the
        files they own and ``summary.json`` are copied from ``target``; nothing else is.
    Before, temporary folders of dead runs into ``target`` are removed
    (:func:`remove_stale_temporaries`). While the body runs, SIGINT, SIGTERM and SIGHUP raise
    :class:`RunInterrupted`. On any exception the temporary folder is removed, ``target`` is
    left as it was, and messages naming the temporary folder are rewritten to name ``target``.
    Call :func:`record_stage_files` after each stage so the marker knows which stage wrote what.

    :raises OutputFolderError: the folder cannot be created or written (full disk, read-only, ...).
    """
    shown = str(target)
    real = Path(target).resolve()
    remove_stale_temporaries(real)
    with ExitOnSignals(shown) as guard:
        tmp = _make_temp(real, shown)
        try:
            _fill(tmp, real, shown, job_name, keep)
            yield tmp
            guard.hold()
            _finish_marker(tmp)
            _swap_in(tmp, real, shown)
        except BaseException as exc:
            guard.hold()
            shutil.rmtree(tmp, ignore_errors=True)
            if isinstance(exc, (RunInterrupted, KeyboardInterrupt, GeneratorExit)):
                raise
            failure = write_failure(exc, tmp, real, shown, f".{_stem(real)}.old-")
            if failure is not None:
                raise failure from exc
            retarget(exc, str(tmp), shown)
            raise
        guard.release()


def record_stage_files(out_dir: Path, stage: str, use: str, fingerprint: str = "") -> list[str]:
    """Note in the marker of the run's (temporary) ``out_dir`` the files ``stage`` wrote: those
    no earlier stage claimed (``artifacts/*.json`` never count), with its implementation ``use``
    and the ``fingerprint`` of its input and options (:func:`olp_core.artifacts.stage_fingerprint`).
    Call once after each stage.

    :returns: those files, relative POSIX paths, sorted.
    """
    out_dir = Path(out_dir)
    marker = own_marker(out_dir)
    claimed = marker.claimed()
    new = [f for f in files_in(out_dir) if f not in claimed and not _is_artifact_json(f)]
    files = sorted(set(new) | set(marker.stages[stage].files if stage in marker.stages else ()))
    marker.stages[stage] = StageRecord(use=use, files=files, fingerprint=fingerprint)
    write_marker(out_dir, marker)
    return new


def _is_artifact_json(rel: str) -> bool:
    p = PurePosixPath(rel)
    return len(p.parts) == 2 and p.parts[0] == ARTIFACTS and p.suffix == ".json"


def _make_temp(real: Path, shown: str) -> Path:
    try:
        real.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{_stem(real)}.tmp-{_host()}-{os.getpid()}-", dir=real.parent))
    except OSError as exc:
        where = os.fsdecode(exc.filename) if isinstance(exc.filename, (str, bytes)) else str(real.parent)
        if Path(where).name.startswith(f".{_stem(real)}.tmp-"):
            where = shown  # never the temporary folder's name (issue 13): the folder the user named
        raise OutputFolderError(f"cannot create the output folder: {exc.strerror or exc} ({where})",
                                path=shown) from None
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)  # mkdtemp makes it private; the output is an ordinary folder
    return tmp


def _fill(tmp: Path, real: Path, shown: str, job_name: str, keep: "SavedRun | None") -> None:
    """The new marker, and for a rerun the kept stages' artifacts, files and the summary."""
    from olp_core import __version__

    marker = OutputMarker(olp_output=FORMAT, job=job_name, olp_version=__version__)
    if keep is not None:
        try:
            for stage, rec in keep.records.items():
                for rel in [f"{ARTIFACTS}/{stage}.json", *rec.files]:
                    dst = tmp / rel
                    dst.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(real / rel, dst)
                marker.stages[stage] = rec.model_copy(deep=True)
            if (real / SUMMARY).is_file():
                shutil.copy2(real / SUMMARY, tmp / SUMMARY)  # the previous timings; rewritten by the run
        except OSError as exc:
            if exc.errno in WRITE_FULL:
                raise
            name = os.fsdecode(exc.filename) if isinstance(exc.filename, (str, bytes)) else str(real)
            raise OutputFolderError(f"cannot copy what the rerun keeps: {exc.strerror or exc} ({name})",
                                    path=shown) from exc
    write_marker(tmp, marker)


def _finish_marker(tmp: Path) -> None:
    marker = own_marker(tmp)
    claimed = marker.claimed()
    marker.other_files = sorted(set(marker.other_files) | {f for f in files_in(tmp) if f not in claimed})
    write_marker(tmp, marker)


def _swap_in(tmp: Path, real: Path, shown: str) -> None:
    """Move ``tmp`` to ``real``, the previous ``real`` parked aside meanwhile and put back when
    the move fails. :raises OutputFolderError: either rename failed (busy, read-only, ...)."""
    old = None
    try:
        if real.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{_stem(real)}.old-{_host()}-{os.getpid()}-", dir=real.parent))
            os.rmdir(old)
            os.replace(real, old)
        try:
            os.replace(tmp, real)
        except BaseException:
            if old is not None:
                os.replace(old, real)
            raise
    except OSError as exc:
        if exc.errno in WRITE_FULL | WRITE_DENIED:
            raise
        raise OutputFolderError(f"cannot move the finished output into place: {exc.strerror or exc} "
                                f"({exc.filename or real}); nothing was changed", path=shown) from exc
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
