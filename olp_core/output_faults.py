"""Faults while a run builds its output: signals that stop it, a full or read-only disk, and
messages that would name the run's temporary folder instead of the user's output folder."""

from __future__ import annotations

import errno
import os
import signal
import threading
from pathlib import Path
from typing import Iterator

from olp_core.errors import OlpError, OutputFolderError, RunInterrupted, StageError, UserInputError


class ExitOnSignals:
    """While active (main thread only), SIGINT, SIGTERM and SIGHUP raise :class:`RunInterrupted`
    after one line on stderr; a signal the process ignores (``nohup`` ignores SIGHUP) stays
    ignored. :meth:`hold` defers them (while the output moves into place or the temporary
    folder is removed); :meth:`release` raises a deferred one."""

    NAMES = ("SIGINT", "SIGTERM", "SIGHUP")

    def __init__(self, shown: str) -> None:
        self.shown = shown
        self._old: dict[int, object] = {}
        self._holding = False
        self._pending: int | None = None

    def __enter__(self) -> "ExitOnSignals":
        if threading.current_thread() is threading.main_thread():
            for name in self.NAMES:
                sig = getattr(signal, name, None)
                if sig is not None and signal.getsignal(sig) is not signal.SIG_IGN:  # nohup's SIGHUP stays ignored
                    self._old[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)  # type: ignore[arg-type]
        self._old.clear()

    def _handle(self, signum: int, frame) -> None:
        if self._holding:
            self._pending = self._pending or signum
            return
        name = signal.Signals(signum).name
        os.write(2, f"olp: {name}: stopping; the unfinished output is removed and {self.shown} is left as it "
                    f"was\n".encode("utf-8", "replace"))
        raise RunInterrupted(signum, name)

    def hold(self) -> None:
        self._holding = True

    def release(self) -> None:
        self._holding = False
        if self._pending is not None:
            name = signal.Signals(self._pending).name
            os.write(2, f"olp: {name}: stopping; the output {self.shown} was already complete\n"
                        .encode("utf-8", "replace"))
            raise RunInterrupted(self._pending, name)


WRITE_FULL = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS}
WRITE_DENIED = {errno.EACCES, errno.EPERM}


def _causes(exc: BaseException) -> Iterator[BaseException]:
    """``exc``, then what it wraps (``StageError.cause``, ``__cause__``, ``__context__``), once each."""
    seen: set[int] = set()
    todo = [exc]
    while todo:
        e = todo.pop(0)
        if e is None or id(e) in seen:
            continue
        seen.add(id(e))
        yield e
        todo += [getattr(e, "cause", None), e.__cause__, e.__context__]


def write_failure(exc: BaseException, tmp: Path, real: Path, shown: str,
                  parked_prefix: str) -> OutputFolderError | None:
    """An :class:`OutputFolderError` when ``exc`` (or what it wraps) comes from writing the
    output: a full disk or read-only file system anywhere (a failed ``write()`` names no file),
    a permission refused on the temporary folder ``tmp``, the target ``real`` or the previous
    output's parking place (a name starting with ``parked_prefix``); else ``None``.

    :param shown: the output folder as the user named it, used in the message.
    """
    t = str(tmp)
    for e in _causes(exc):
        if not isinstance(e, OSError) or e.errno not in WRITE_FULL | WRITE_DENIED:
            continue
        name = os.fsdecode(e.filename) if isinstance(e.filename, (str, bytes)) else ""
        ours = (name.startswith(t) or name == str(real) or name.startswith(str(real) + os.sep)
                or Path(name).name.startswith(parked_prefix))
        if e.errno in WRITE_DENIED and not ours:
            continue
        where = name.replace(t, shown) if name else shown
        during = f" in stage {exc.stage!r} ({exc.use}, plugin {exc.plugin!r})" if isinstance(exc, StageError) else ""
        return OutputFolderError(f"cannot write the output{during}: {e.strerror or e} ({where}); nothing was "
                                 "changed", path=shown)
    return None


def retarget(exc: BaseException, tmp: str, shown: str) -> None:
    """Rewrite, in place, every mention of the temporary folder ``tmp`` in ``exc`` (and the
    exception it wraps) to the user's output folder ``shown``."""
    def fix(v):
        return v.replace(tmp, shown) if isinstance(v, str) else v

    if isinstance(exc, StageError):
        retarget(exc.cause, tmp, shown)
        StageError.__init__(exc, exc.stage, exc.use, exc.plugin, exc.cause)
        return
    if isinstance(exc, UserInputError):
        exc.path, exc.message = fix(exc.path), fix(exc.message)
        exc.args = (str(exc),)
        return
    if isinstance(exc, OSError):
        if isinstance(exc.filename, str):
            exc.filename = fix(exc.filename)
        if isinstance(exc.filename2, str):
            exc.filename2 = fix(exc.filename2)
        return
    if isinstance(exc, (OlpError, Exception)):
        try:
            exc.args = tuple(fix(a) for a in exc.args)
        except (TypeError, AttributeError):
            pass
