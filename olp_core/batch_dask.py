"""``olp batch --scheduler ADDRESS``: the batch's jobs on a Dask distributed cluster.

Each job is one task, :func:`olp_core.batch.run_batch_job` (the local pool's job function),
submitted to ``distributed.Client(ADDRESS)``; the workers need olp and its plugins installed and
the job files and output folders on a shared file system (the paths sent are absolute). A task
whose workers died (``KilledWorker``) or that raised fails its job; the others go on. Ctrl-C
cancels the tasks not finished (one already running in a worker thread ends on its own: its
output folder complete or absent, :func:`olp_core.outdir.staged_output`). Needs the ``batch``
extra (``pip install 'olp-core[batch]'``).
"""

from __future__ import annotations

import uuid
from typing import Any, Callable

from olp_core.batch import BatchJob, BatchProgress, JobOutcome, failed_outcome, internal_error_line, run_batch_job
from olp_core.errors import UserInputError

CONNECT_TIMEOUT_S = 30.0


def _client(address: str) -> Any:
    try:
        from distributed import Client
    except ImportError:
        raise UserInputError("--scheduler needs Dask distributed: pip install 'olp-core[batch]'") from None
    try:
        return Client(address, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError, ValueError) as exc:
        raise UserInputError(f"--scheduler {address}: cannot connect to the Dask scheduler: {exc}") from None


def run_on_cluster(jobs: list[BatchJob], address: str, load_plugins: Callable[[], Any],
                   progress: BatchProgress) -> dict[str, JobOutcome]:
    """Run ``jobs`` as tasks of the scheduler at ``address``; the outcomes by job name."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    results: dict[str, JobOutcome] = {}
    todo = []
    for job in jobs:
        if job.error is not None:
            progress.started(job)
            results[job.name] = failed_outcome(job, job.error_code, job.error)
            progress.finished(results[job.name])
        else:
            todo.append(job)
    if not todo:
        return results
    client = _client(address)
    token = uuid.uuid4().hex[:8]
    futures = []
    try:
        by_key: dict[str, BatchJob] = {}
        for job in todo:
            fut = client.submit(run_batch_job, job, load_plugins, key=f"olp-batch-{token}-{job.name}", pure=False,
                                retries=0)
            by_key[fut.key] = job
            futures.append(fut)
            progress.started(job)
        for fut in as_completed(futures):
            job = by_key[fut.key]
            try:
                outcome = JobOutcome(**fut.result())
            except KilledWorker as exc:
                outcome = failed_outcome(job, 1, "internal error: the worker process died while running the job "
                                                 f"(Dask: {exc}); its output folder was left as it was")
            except Exception as exc:  # noqa: BLE001 - the job's failure, not the batch's
                outcome = failed_outcome(job, 1, internal_error_line(exc))
            results[job.name] = outcome
            progress.finished(outcome)
    except BaseException:
        client.cancel(futures, force=True)
        raise
    finally:
        client.close()
    return results
