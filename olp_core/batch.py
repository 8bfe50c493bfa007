"""Many jobs at once (``olp batch``): each job in its own worker process, through
:func:`olp_core.runner.run_job` (what ``olp run`` calls), each into its own output folder.

- :func:`plan_batch` turns job files and folders (every ``*.yaml`` in a folder, sorted) into
  :class:`BatchJob` s; two jobs with the same name (or the same output folder) are an error
  before anything runs.
- :func:`run_batch` runs them on a local process pool (:mod:`olp_core.batch_pool`) or on a Dask
  distributed cluster (:mod:`olp_core.batch_dask`). A failure of one job — bad input, a plugin
  that raises, a worker process that dies — is that job's :class:`JobOutcome` and never stops
  the others.
- Each job's output folder is built as ``olp run`` builds it (:func:`olp_core.outdir.staged_output`):
  a failed, killed or interrupted job leaves its target folder as it was.

Exit code of a batch (:func:`batch_exit_code`, :data:`BATCH_EXIT_CODES`): 0 every job ok (or its
issues allowed); 1 a job failed internally (a plugin crashed, a worker process died); else 2 a
job failed on bad input; else 3 a job's programs were written but not verified; 130 the batch was
interrupted (Ctrl-C, SIGTERM: the jobs not finished leave no output).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Protocol

from olp_core.errors import OlpError, UserInputError

EXIT_INTERRUPTED = 130
BATCH_EXIT_CODES = {
    0: "every job ok: programs written and verified (or its issues allowed)",
    1: "a job failed internally: a plugin crashed or a worker process died",
    2: "no job failed internally, and a job failed on bad input (job file, CAD file, option)",
    3: "every job wrote its programs, and one or more were not verified (the check or the controller found problems)",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C, SIGTERM): the unfinished jobs left no output folder",
}

OK, ISSUES, FAILED = "ok", "issues", "failed"


@dataclass(frozen=True)
class BatchJob:
    """One job of a batch: its name, its file and output folder (absolute), and when its job
    file did not load, the line ``olp run`` prints and its exit code (the job is not run)."""

    name: str
    job_file: str
    out_dir: str
    error: str | None = None
    error_code: int = 0


@dataclass(frozen=True)
class JobOutcome:
    """What one job of a batch did. ``status``: ``ok``, ``issues`` (programs written, not
    verified) or ``failed``; ``exit_code`` what ``olp run`` of the job exits with; ``reason``
    one line: for a failure the line ``olp run`` prints, for issues the problems found."""

    name: str
    job_file: str
    out_dir: str
    status: str
    exit_code: int
    seams_achieved: int | None = None
    seams_total: int | None = None
    robot_welded_pct: float | None = None
    wall_s: float = 0.0
    reason: str = ""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


class BatchProgress(Protocol):
    """Told when a job starts and ends (:mod:`olp_core.batch_report` draws it)."""

    def started(self, job: BatchJob) -> None: ...

    def finished(self, outcome: JobOutcome) -> None: ...


class NoBatchProgress:
    def started(self, job: BatchJob) -> None:
        pass

    def finished(self, outcome: JobOutcome) -> None:
        pass


# --------------------------------------------------------------------------------------
# which jobs
# --------------------------------------------------------------------------------------


def job_files(paths: Iterable[str | Path]) -> list[Path]:
    """The job files named: a file as given, a folder as every ``*.yaml`` in it, sorted."""
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(x for x in p.glob("*.yaml") if x.is_file())
            if not found:
                raise UserInputError("the folder holds no job file (*.yaml)", path=p)
            out += found
        else:
            out.append(p)
    if not out:
        raise UserInputError("olp batch: no job given")
    return out


def plan_batch(paths: Iterable[str | Path], out: str | Path | None = None) -> list[BatchJob]:
    """The batch's jobs in the order given. A job's output folder is ``out/<job name>`` with
    ``out``, else the job's own (``olp run``'s default). A job file that does not load is a
    job that fails with its error (named by its file's stem).

    :raises UserInputError: two jobs with the same name or the same output folder."""
    from olp_core.jobs import load_job
    from olp_core.runner import default_output

    jobs: list[BatchJob] = []
    for f in job_files(paths):
        try:
            loaded = load_job(f)
        except OlpError as exc:
            target = Path(out) / f.stem if out is not None else Path("out") / f.stem
            jobs.append(BatchJob(f.stem, str(f.absolute()), str(target.absolute()), f"error: {exc}", exc.exit_code))
            continue
        target = Path(out) / loaded.job.name if out is not None else default_output(loaded)
        jobs.append(BatchJob(loaded.job.name, str(f.absolute()), str(target.absolute())))
    _refuse_clashes(jobs)
    return jobs


def _refuse_clashes(jobs: list[BatchJob]) -> None:
    names: dict[str, BatchJob] = {}
    outs: dict[str, BatchJob] = {}
    for j in jobs:
        if j.name in names:
            raise UserInputError(f"two jobs are named {j.name!r} ({names[j.name].job_file} and {j.job_file}): "
                                 "the names of a batch's jobs must differ (each writes its own output folder)")
        key = str(Path(j.out_dir).resolve())
        if key in outs:
            raise UserInputError(f"jobs {outs[key].name!r} and {j.name!r} write the same output folder {j.out_dir}")
        names[j.name] = j
        outs[key] = j


# --------------------------------------------------------------------------------------
# one job (runs in a worker process)
# --------------------------------------------------------------------------------------

_PLUGINS: dict[Any, Any] = {}


def installed_plugins():
    """The installed plugins (entry points), as ``olp run`` loads them; the default loader
    of a batch's workers (a module-level function: workers import it by name)."""
    from olp_core.plugins import load_plugins

    return load_plugins(strict=False)


def _plugins_of(load_plugins: Callable[[], Any]) -> Any:
    """``load_plugins()`` once per worker process."""
    if load_plugins not in _PLUGINS:
        _PLUGINS[load_plugins] = load_plugins()
    return _PLUGINS[load_plugins]


def failed_outcome(job: BatchJob, exit_code: int, reason: str, wall_s: float = 0.0) -> JobOutcome:
    return JobOutcome(job.name, job.job_file, job.out_dir, FAILED, exit_code, wall_s=round(wall_s, 3),
                      reason=reason)


def internal_error_line(exc: BaseException) -> str:
    """The line ``olp run`` prints for an internal failure."""
    return f"internal error: {type(exc).__name__}: {exc} (run with --debug for the traceback)"


def run_batch_job(job: BatchJob, load_plugins: Callable[[], Any] = installed_plugins) -> dict[str, Any]:
    """Run one job as ``olp run JOB --out OUT`` would; its :class:`JobOutcome` as a dict.
    An error of the job is its outcome; only an interruption (SystemExit) propagates."""
    if job.error is not None:
        return failed_outcome(job, job.error_code, job.error).to_dict()
    from olp_core.jobs import load_job
    from olp_core.runner import run_job

    try:
        plugins = _plugins_of(load_plugins)
    except OlpError as exc:
        return failed_outcome(job, exc.exit_code, f"error: {exc}").to_dict()
    except Exception as exc:  # noqa: BLE001 - a broken plugin fails this job, not the batch
        return failed_outcome(job, 1, internal_error_line(exc)).to_dict()
    t0 = time.perf_counter()
    try:
        result = run_job(load_job(job.job_file), plugins, out=Path(job.out_dir))
    except OlpError as exc:
        return failed_outcome(job, exc.exit_code, f"error: {exc}", time.perf_counter() - t0).to_dict()
    except Exception as exc:  # noqa: BLE001 - attributed to the job
        return failed_outcome(job, 1, internal_error_line(exc), time.perf_counter() - t0).to_dict()
    return outcome_of_summary(job, result.summary, time.perf_counter() - t0).to_dict()


def outcome_of_summary(job: BatchJob, summary: dict[str, Any], wall_s: float) -> JobOutcome:
    share = summary.get("robot_welded_share")
    return JobOutcome(job.name, job.job_file, job.out_dir, OK if summary["ok"] else ISSUES, int(summary["exit_code"]),
                      seams_achieved=summary.get("seams_achieved"),
                      seams_total=summary.get("seams_total", summary.get("seams", {}).get("count")),
                      robot_welded_pct=None if share is None else round(100.0 * share, 1),
                      wall_s=round(wall_s, 3), reason="; ".join(summary["problems"]["reasons"]))


# --------------------------------------------------------------------------------------
# the batch
# --------------------------------------------------------------------------------------


def run_batch(jobs: list[BatchJob], *, workers: int | None = None, scheduler: str | None = None,
              load_plugins: Callable[[], Any] = installed_plugins,
              progress: BatchProgress | None = None) -> list[JobOutcome]:
    """Run ``jobs``; their outcomes in the order of ``jobs``.

    :param workers: local worker processes (default: the machine's cores); ignored with ``scheduler``.
    :param scheduler: a Dask distributed scheduler's address (``tcp://host:8786``): run there.
    :param load_plugins: a module-level function returning the plugins (each worker imports
        it by name and calls it once).
    :raises RunInterrupted: Ctrl-C or SIGTERM; the workers are stopped, unfinished jobs leave
        no output folder.
    """
    progress = progress or NoBatchProgress()
    if workers is not None and workers < 1:
        raise UserInputError(f"--workers {workers}: expected a whole number >= 1")
    if scheduler is not None:
        from olp_core.batch_dask import run_on_cluster

        results = run_on_cluster(jobs, scheduler, load_plugins, progress)
    else:
        from olp_core.batch_pool import run_on_pool

        results = run_on_pool(jobs, workers or default_workers(), load_plugins, progress)
    return [results[j.name] for j in jobs]


def default_workers() -> int:
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def batch_exit_code(outcomes: Iterable[JobOutcome]) -> int:
    """The batch's exit code (:data:`BATCH_EXIT_CODES`): 1 > 2 > 3 > 0 by precedence."""
    outcomes = list(outcomes)
    codes = [o.exit_code for o in outcomes]
    failed = [o.exit_code for o in outcomes if o.status == FAILED]
    if any(c != 2 for c in failed):
        return 1
    if failed:
        return 2
    if 3 in codes:
        return 3
    return 0
