"""Robot channels of the emulator: one robot's committed program, its runs and their threads.

A started program runs in its own thread — like the paper's multi-thread simulation driven
by a 16 ms timer (seed 1 §3) — so robots run concurrently without sharing any mutable
state; an unpaced run of a channel with ``processes`` executes in a forked worker process
driven by that thread (:mod:`olp_dsme_controller.server.worker`), so robots use every
core. A run is written by its thread only; the event loop reads it (a sample list that
only grows, plain attributes) and is woken through :meth:`RobotChannel.notify_from_thread`.
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import logging
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from olp_dsme_controller.touch import BlockWorld

log = logging.getLogger("olp.dsme.emulator")


@dataclass
class LoadedProgram:
    """A committed program: its name, checksum, size of its parts (bytes) and the parsed program."""

    name: str
    sha256: str
    size_bytes: int
    parsed: Any


class Run:
    """One execution of a program on a channel; written by the run's thread only."""

    _ids = itertools.count(1)

    def __init__(self, program: LoadedProgram, speed: float) -> None:
        self.id = next(Run._ids)
        self.program = program
        self.speed = speed
        self.samples: list[Any] = []  # interpreter.Sample, appended by the thread
        self.state = "running"
        self.error: dict[str, Any] | None = None
        self.lines_executed = 0
        self.line: int | None = None
        self.report: dict[str, Any] = {}
        self.stop_event = threading.Event()
        self.thread: threading.Thread | None = None
        self.started_wall = time.monotonic()
        self.wall_s: float | None = None

    @property
    def finished(self) -> bool:
        """True once the run ended (done, error or stopped)."""
        return self.state != "running"


class RobotChannel:
    """One robot of the server: its controller, committed program, current run, subscribers.

    Parameters
    ----------
    name : str
        The robot's name in the cell (the ``robot`` of requests).
    controller : RobotController
        Parses programs (``program_from_parts``) and executes them (``execute``).
    """

    def __init__(self, name: str, controller: Any, *, processes: bool = False) -> None:
        self.name = name
        self.controller = controller
        self.processes = processes  # unpaced runs in a forked worker (server.worker)
        self.program: LoadedProgram | None = None
        self.run: Run | None = None
        self.wakers: set[asyncio.Event] = set()
        self._wake_pending = threading.Event()

    # -- state ---------------------------------------------------------------------
    @property
    def state(self) -> str:
        """idle, loaded, running, done, error or stopped."""
        if self.run is not None:
            return self.run.state
        return "loaded" if self.program is not None else "idle"

    @property
    def running(self) -> bool:
        return self.run is not None and not self.run.finished

    def install(self, program: LoadedProgram) -> None:
        """Make ``program`` the channel's program (the last run is forgotten)."""
        self.program = program
        self.run = None

    def status(self) -> dict[str, Any]:
        """The ``status`` reply of this robot (state, program, run progress, report when finished)."""
        run = self.run
        out: dict[str, Any] = {
            "type": "status", "robot": self.name, "state": self.state,
            "model": self.controller.model_name,
            "program": self.program.name if self.program else None,
            "sha256": self.program.sha256 if self.program else None,
        }
        if run is not None:
            n = len(run.samples)
            out.update({
                "run": run.id, "line": run.line, "lines_executed": run.lines_executed, "samples": n,
                "cycle_time_s": round(max(0, n - 1) * self.controller.dt_s, 6) if run.finished else None,
                "error": run.error, "speed": run.speed,
            })
            if run.finished:
                out["report"] = run.report
        return out

    # -- thread -> loop notification ---------------------------------------------------
    def notify_from_thread(self, loop: asyncio.AbstractEventLoop) -> None:
        """Wake the subscribers (coalesced: at most one pending callback)."""
        if not self._wake_pending.is_set():
            self._wake_pending.set()
            with contextlib.suppress(RuntimeError):  # loop closed during shutdown
                loop.call_soon_threadsafe(self._wake)

    def _wake(self) -> None:
        self._wake_pending.clear()
        for ev in list(self.wakers):
            ev.set()

    # -- running -----------------------------------------------------------------------
    def start(self, speed: float, world: "BlockWorld | None", loop: asyncio.AbstractEventLoop) -> Run:
        """Start the committed program in a new thread at ``speed`` × real time (0: unpaced)."""
        assert self.program is not None
        run = Run(self.program, speed)
        self.run = run
        target = self._execute
        if speed == 0 and self.processes:
            from olp_dsme_controller.server.worker import fork_available

            if fork_available():
                target = self._execute_forked
        run.thread = threading.Thread(target=target, args=(run, world, loop),
                                      name=f"dsme-{self.name}-run{run.id}", daemon=True)
        run.thread.start()
        return run

    def _execute_forked(self, run: Run, world: "BlockWorld | None", loop: asyncio.AbstractEventLoop) -> None:
        """:meth:`_execute` in a forked worker process (:mod:`olp_dsme_controller.server.worker`)."""
        from olp_dsme_controller.server.worker import execute_forked

        t0 = time.monotonic()
        try:
            execute_forked(run, self.controller, world, lambda: self.notify_from_thread(loop))
        except Exception as exc:  # noqa: BLE001 - an emulator bug must not kill the server
            log.error("robot %s: internal error: %s: %s", self.name, type(exc).__name__, exc)
            run.error = {"code": "internal", "message": f"{type(exc).__name__}: {exc}", "line": run.line,
                         "file": None}
            run.state = "error"
        finally:
            run.wall_s = time.monotonic() - t0
            self.notify_from_thread(loop)

    def _execute(self, run: Run, world: "BlockWorld | None", loop: asyncio.AbstractEventLoop) -> None:
        from olp_dsme_controller.interpreter import ProgramRuntimeError

        dt = self.controller.dt_s
        t0 = time.monotonic()
        execution = self.controller.execute(run.program.parsed, world=world, stop=run.stop_event)
        try:
            for sample in execution:
                run.samples.append(sample)
                run.line = sample.line
                run.lines_executed = execution.lines_executed
                if len(run.samples) % 8 == 0:
                    self.notify_from_thread(loop)
                if run.stop_event.is_set():
                    break
                if run.speed > 0:
                    ahead = t0 + len(run.samples) * dt / run.speed - time.monotonic()
                    if ahead > 0:
                        run.stop_event.wait(ahead)
            run.lines_executed = execution.lines_executed
            run.report = execution.report()
            run.state = "stopped" if run.stop_event.is_set() else "done"
        except ProgramRuntimeError as exc:
            run.lines_executed = execution.lines_executed
            run.report = execution.report()
            run.error = {"code": exc.code, "message": exc.message, "line": exc.line,
                         "instruction": exc.instruction, "file": exc.file}
            run.state = "error"
        except Exception as exc:  # noqa: BLE001 - an emulator bug must not kill the server
            log.error("robot %s: internal error at line %s: %s: %s", self.name, run.line, type(exc).__name__, exc)
            log.debug("robot %s: internal error", self.name, exc_info=True)
            run.error = {"code": "internal", "message": f"{type(exc).__name__}: {exc}", "line": run.line,
                         "file": None}
            run.state = "error"
        finally:
            run.wall_s = time.monotonic() - t0
            self.notify_from_thread(loop)
