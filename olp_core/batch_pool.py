"""The local process pool of ``olp batch``: N long-lived worker processes, one job at a time
each, fed over a pipe. A worker that dies (killed, ``os._exit`` in a plugin) fails the job it
was running and is replaced; the other jobs go on.

Workers are started with ``spawn`` (no threads or locks of the parent inherited) and ignore
SIGINT: on Ctrl-C the parent sends each busy worker SIGTERM, which the running job's
:func:`olp_core.outdir.staged_output` turns into removing its unfinished output folder.
"""

from __future__ import annotations

import multiprocessing
import signal
import threading
import time
from collections import deque
from contextlib import contextmanager
from multiprocessing.connection import wait
from pathlib import Path
from typing import Any, Callable, Iterator

from olp_core.errors import RunInterrupted
from olp_core.outdir import remove_stale_temporaries
from olp_core.batch import BatchJob, BatchProgress, JobOutcome, failed_outcome, run_batch_job

STOP_TIMEOUT_S = 30.0
"""How long a stopped worker gets to remove its unfinished output before it is killed (s)."""


def _serve(conn: Any, load_plugins: Callable[[], Any]) -> None:
    """A worker: run the jobs sent until ``None`` or the pipe closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides; it sends SIGTERM
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        if job is None:
            return
        conn.send(run_batch_job(job, load_plugins))


class _Worker:
    def __init__(self, ctx: Any, load_plugins: Callable[[], Any]) -> None:
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_serve, args=(child, load_plugins), daemon=True, name="olp-batch-worker")
        self.process.start()
        child.close()
        self.job: BatchJob | None = None
        self.since = 0.0

    def give(self, job: BatchJob) -> None:
        self.job = job
        self.since = time.perf_counter()
        self.conn.send(job)


def _death(process: Any) -> str:
    code = process.exitcode
    if code is not None and code < 0:
        try:
            what = f"killed by {signal.Signals(-code).name}"
        except ValueError:
            what = f"killed by signal {-code}"
    else:
        what = f"exit code {code}"
    return (f"internal error: the worker process died while running the job ({what}); "
            "its output folder was left as it was")


def run_on_pool(jobs: list[BatchJob], workers: int, load_plugins: Callable[[], Any],
                progress: BatchProgress) -> dict[str, JobOutcome]:
    """Run ``jobs`` on ``workers`` local processes; the outcomes by job name."""
    results: dict[str, JobOutcome] = {}
    pending = deque()
    for job in jobs:
        if job.error is not None:  # the job file did not load: nothing to run
            progress.started(job)
            results[job.name] = failed_outcome(job, job.error_code, job.error)
            progress.finished(results[job.name])
        else:
            pending.append(job)
    if not pending:
        return results
    ctx = multiprocessing.get_context("spawn")
    pool: list[_Worker] = []
    try:
        with _signals_stop_the_batch():
            pool += [_Worker(ctx, load_plugins) for _ in range(min(workers, len(pending)))]
            _run(pool, pending, results, ctx, load_plugins, progress)
    except BaseException:
        _stop(pool, terminate=True)
        raise
    _stop(pool, terminate=False)
    return results


@contextmanager
def _signals_stop_the_batch() -> Iterator[None]:
    """SIGTERM and SIGHUP stop the batch as Ctrl-C does (main thread only)."""
    old: dict[int, Any] = {}

    def handle(signum: int, frame: Any) -> None:
        raise RunInterrupted(signum, signal.Signals(signum).name)

    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGTERM, signal.SIGHUP):
            if signal.getsignal(sig) is not signal.SIG_IGN:
                old[sig] = signal.signal(sig, handle)
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


def _run(pool: list[_Worker], pending: deque, results: dict[str, JobOutcome], ctx: Any,
         load_plugins: Callable[[], Any], progress: BatchProgress) -> None:
    while pending or any(w.job is not None for w in pool):
        for w in pool:
            if w.job is None and pending:
                job = pending.popleft()
                progress.started(job)
                w.give(job)
        busy = [w for w in pool if w.job is not None]
        ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
        for i, w in enumerate(pool):
            if w.job is None or (w.conn not in ready and w.process.sentinel not in ready):
                continue
            job, w.job = w.job, None
            outcome = None
            try:
                if w.conn.poll():
                    outcome = JobOutcome(**w.conn.recv())
            except (EOFError, OSError):
                outcome = None
            if outcome is None:  # the process is gone: its unfinished output goes too
                w.process.join()
                remove_stale_temporaries(Path(job.out_dir))
                outcome = failed_outcome(job, 1, _death(w.process), time.perf_counter() - w.since)
                w.conn.close()
                if pending:
                    pool[i] = _Worker(ctx, load_plugins)
            results[job.name] = outcome
            progress.finished(outcome)


def _stop(pool: list[_Worker], *, terminate: bool) -> None:
    """End every worker: idle ones by closing their pipe, busy ones (``terminate``) by SIGTERM;
    a worker still there after :data:`STOP_TIMEOUT_S` is killed. No process is left behind."""
    for w in pool:
        try:
            if terminate and w.job is not None and w.process.is_alive():
                w.process.terminate()
            else:
                w.conn.send(None)
        except (OSError, ValueError):
            pass
    for w in pool:
        w.process.join(STOP_TIMEOUT_S)
        if w.process.is_alive():
            w.process.kill()
            w.process.join()
        w.conn.close()
