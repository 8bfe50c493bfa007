"""Unpaced runs in a forked worker process: robots executing at once use every core.

A run's thread (:meth:`~olp_dsme_controller.server.channel.RobotChannel.start`) forks a
child that executes the program — the same interpreter on the same controller, program
and block (inherited by the fork: nothing is pickled on the way in) — and sends its
samples back in batches of :data:`BATCH` as columns (joint values, TCP, arc, line: float64
and ints, exact), then the report, or the error that stopped it. The thread appends them
to the run as :class:`~olp_dsme_controller.runtime.Sample` s, so the channel, the
``trace``/``status``/``subscribe`` requests and the trace are the same as with a run
executed in the thread itself. A ``stop`` reaches the child through a flag in shared
memory (read by the interpreter before every sample, as the thread's stop event).

Paced runs (``speed`` > 0) stay in their thread: they wait for the clock, not the CPU.
Without ``fork`` (not POSIX) every run stays in its thread.
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Any, Callable

if TYPE_CHECKING:
    from olp_dsme_controller.server.channel import Run

log = logging.getLogger("olp.dsme.emulator")

BATCH = 200
"""Samples per message from the worker (3.2 s of robot time, about 27 kB of columns): below
the server's default ``max_stream_lag`` (250), so a subscriber that keeps up loses none."""


def fork_available() -> bool:
    """Whether this platform can fork a worker (POSIX)."""
    import multiprocessing as mp

    return "fork" in mp.get_all_start_methods()


class SharedStop:
    """A stop flag in shared memory: the parent sets it, the child's interpreter reads it
    (``is_set``, as a ``threading.Event``) before every sample at the cost of a memory read."""

    def __init__(self, ctx: Any) -> None:
        self._flag = ctx.RawValue("b", 0)

    def set(self) -> None:
        self._flag.value = 1

    def is_set(self) -> bool:
        return bool(self._flag.value)


def _columns(samples: list[Any]) -> tuple[Any, Any, Any, Any]:
    import numpy as np

    return (np.array([s.joints for s in samples], np.float64), np.array([s.tcp for s in samples], np.float64),
            np.array([s.arc_on for s in samples], bool), np.array([s.line for s in samples], np.int64))


def samples_of_columns(cols: tuple[Any, Any, Any, Any]) -> list[Any]:
    """The :class:`~olp_dsme_controller.runtime.Sample` s of a batch of columns (the
    same Python floats, bools and ints as the interpreter's)."""
    from olp_dsme_controller.runtime import Sample

    joints, tcp, arc, line = cols
    return [Sample(tuple(j), tuple(t), a, n)
            for j, t, a, n in zip(joints.tolist(), tcp.tolist(), arc.tolist(), line.tolist())]


def _child(conn: Any, controller: Any, program: Any, world: Any, stop: SharedStop) -> None:
    """The worker: run ``program`` and send ``("samples", columns, lines_executed)`` per
    batch, then ``("done", error or None, report, lines_executed)`` or ``("internal", message)``."""
    from olp_dsme_controller.runtime import ProgramRuntimeError

    execution = controller.execute(program, world=world, stop=stop)
    buf: list[Any] = []

    def flush() -> None:
        if buf:
            conn.send(("samples", _columns(buf), execution.lines_executed))
            buf.clear()

    try:
        for sample in execution:
            buf.append(sample)
            if len(buf) >= BATCH:
                flush()
        flush()
        conn.send(("done", None, execution.report(), execution.lines_executed))
    except ProgramRuntimeError as exc:
        flush()
        conn.send(("done", {"code": exc.code, "message": exc.message, "line": exc.line,
                            "instruction": exc.instruction, "file": exc.file},
                   execution.report(), execution.lines_executed))
    except Exception as exc:  # noqa: BLE001 - reported by the parent as an internal error
        flush()
        conn.send(("internal", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


def execute_forked(run: "Run", controller: Any, world: Any, notify: Callable[[], None]) -> None:
    """Execute ``run`` in a forked worker; fill ``run`` (samples, line, lines_executed,
    report, error, state) as the thread's own execution does. Called from the run's thread."""
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    stop = SharedStop(ctx)
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(send, controller, run.program.parsed, world, stop),
                       name=f"dsme-run{run.id}", daemon=True)
    proc.start()
    send.close()
    try:
        while True:
            if run.stop_event.is_set():
                stop.set()
            if not recv.poll(0.05):
                continue
            try:
                msg = recv.recv()
            except EOFError:
                run.error = {"code": "internal", "message": f"the worker of run {run.id} ended without a result "
                             f"(exit code {proc.exitcode})", "line": run.line, "file": None}
                run.state = "error"
                return
            if msg[0] == "samples":
                batch = samples_of_columns(msg[1])
                run.samples.extend(batch)
                run.line = batch[-1].line
                run.lines_executed = msg[2]
                notify()
                continue
            if msg[0] == "internal":
                log.error("robot %s: internal error at line %s: %s", controller.name, run.line, msg[1])
                run.error = {"code": "internal", "message": msg[1], "line": run.line, "file": None}
                run.state = "error"
                return
            _, error, report, lines = msg
            run.lines_executed = lines
            run.report = report
            if error is not None:
                run.error = error
                run.state = "error"
            else:
                run.state = "stopped" if run.stop_event.is_set() else "done"
            return
    finally:
        recv.close()
        proc.join(5.0)
        if proc.is_alive():  # a stop it did not see within 5 s
            proc.kill()
            proc.join()
