"""The output folder: built in a temporary sibling folder, moved into place on success.

A failed run leaves the previous output (if any) untouched and no half-written folder.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterable, Iterator

from olp_core.errors import UserInputError


MARKER = "summary.json"
"""The file every olp output folder holds; a folder without it is someone else's."""


def is_olp_output(folder: Path) -> bool:
    """True when ``folder`` is the output of an earlier run (it holds ``summary.json``)."""
    return (Path(folder) / MARKER).is_file()


def check_output_target(target: Path, inputs: Iterable[Path] = ()) -> None:
    """Refuse an output folder that replacing would destroy someone's files.

    ``target`` may be missing, an empty folder or the output of an earlier run
    (:func:`is_olp_output`); it must not be a file, any other folder, nor hold one of the
    run's ``inputs`` (the job file, the CAD file, ...).

    :raises UserInputError: naming the folder and what was expected.
    """
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise UserInputError("the output folder is a file: expected a folder (new, empty or an earlier olp "
                             "output)", path=target)
    where = target.resolve()
    for p in inputs:
        rp = Path(p).resolve()
        if rp == where or where in rp.parents:
            raise UserInputError(f"the output folder holds this run's input {p}: it would be replaced; "
                                 "choose another output folder", path=target)
    if target.is_dir() and not is_olp_output(target) and any(target.iterdir()):
        raise UserInputError(f"the output folder is not an olp output folder (no {MARKER}) and not empty: "
                             "olp replaces its output folder, so it will not overwrite these files; "
                             "choose a new or empty folder", path=target)


@contextmanager
def staged_output(target: Path, *, copy_existing: bool = False) -> Iterator[Path]:
    """Yield a temporary folder next to ``target``; on normal exit it replaces ``target``.

    :param copy_existing: start from a copy of ``target`` (for ``olp run --from``).
    On an exception the temporary folder is removed and ``target`` is left as it was.
    :raises UserInputError: the folder (or a temporary folder next to it) cannot be created.
    """
    target = Path(target).absolute()
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
    except OSError as exc:
        raise UserInputError(f"cannot create the output folder: {exc.strerror or exc} "
                             f"({exc.filename or target.parent})", path=target) from None
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)  # mkdtemp makes it private; the output is an ordinary folder
    try:
        if copy_existing and target.is_dir():
            shutil.copytree(target, tmp, dirs_exist_ok=True)
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    if target.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
        os.rmdir(old)
        os.replace(target, old)
    try:
        os.replace(tmp, target)
    except BaseException:
        if old is not None:
            os.replace(old, target)
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
