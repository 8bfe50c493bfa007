"""What ``olp batch`` shows: a progress bar on a terminal (jobs done of all, the jobs
running), one quiet line per finished job when the output is not a terminal, and the summary
table (job, status, exit code, seams, robot-welded %, wall time, reason)."""

from __future__ import annotations

import time
from typing import Any

from olp_core.batch import BATCH_EXIT_CODES, FAILED, ISSUES, OK, BatchJob, JobOutcome


class TerminalBatchProgress:
    """A rich progress bar: jobs done / total and the names of the jobs running."""

    def __init__(self, console: Any, total: int) -> None:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

        self._bars = Progress(SpinnerColumn(), TextColumn("olp batch"), BarColumn(), MofNCompleteColumn(),
                              TimeElapsedColumn(), TextColumn("{task.description}"), console=console, transient=True)
        self._task = self._bars.add_task("", total=total)
        self._running: list[str] = []

    def __enter__(self) -> "TerminalBatchProgress":
        self._bars.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._bars.stop()

    def _show(self) -> None:
        self._bars.update(self._task, description="running: " + ", ".join(self._running) if self._running else "")

    def started(self, job: BatchJob) -> None:
        self._running.append(job.name)
        self._show()

    def finished(self, outcome: JobOutcome) -> None:
        if outcome.name in self._running:
            self._running.remove(outcome.name)
        self._bars.advance(self._task)
        self._show()


class LineBatchProgress:
    """One line per finished job on ``stream`` (not a terminal): ``[3/20] ok P1 4.2 s``."""

    def __init__(self, stream: Any, total: int) -> None:
        self._stream, self._total, self._done = stream, total, 0
        self._t0 = time.perf_counter()

    def __enter__(self) -> "LineBatchProgress":
        return self

    def __exit__(self, *exc: object) -> None:
        pass

    def started(self, job: BatchJob) -> None:
        pass

    def finished(self, outcome: JobOutcome) -> None:
        self._done += 1
        print(f"olp batch: [{self._done}/{self._total}] {outcome.status} {outcome.name} "
              f"(exit {outcome.exit_code}, {outcome.wall_s:.1f} s)", file=self._stream, flush=True)


def batch_progress(console: Any, total: int) -> "TerminalBatchProgress | LineBatchProgress":
    """The bar on a terminal, else the quiet lines (on the console's stream)."""
    return TerminalBatchProgress(console, total) if console.is_terminal else LineBatchProgress(console.file, total)


def _cell(value: Any, fmt: str = "{}") -> str:
    return "—" if value is None else fmt.format(value)


def summary_rows(outcomes: list[JobOutcome]) -> list[list[str]]:
    """The table's rows as text: job, status, exit, seams (robot / all), robot-welded %, wall s, reason."""
    rows = []
    for o in outcomes:
        seams = (f"{o.seams_achieved}/{o.seams_total}" if o.seams_achieved is not None
                 else _cell(o.seams_total))
        rows.append([o.name, o.status, str(o.exit_code), seams, _cell(o.robot_welded_pct, "{:.1f}"),
                     f"{o.wall_s:.1f}", o.reason])
    return rows


HEADERS = ["job", "status", "exit", "seams", "robot-welded %", "wall s", "reason"]


def render_batch_summary(outcomes: list[JobOutcome], exit_code: int, wall_s: float, console: Any) -> None:
    """The summary table and one last line (counts, wall time, the batch's exit code)."""
    from rich.table import Table

    table = Table(*HEADERS, title="olp batch", title_justify="left")
    style = {OK: "green", ISSUES: "yellow", FAILED: "red"}
    for o, row in zip(outcomes, summary_rows(outcomes)):
        table.add_row(*row, style=style.get(o.status))
    console.print(table)
    counts = {s: sum(o.status == s for o in outcomes) for s in (OK, ISSUES, FAILED)}
    console.print(f"{len(outcomes)} job(s): {counts[OK]} ok, {counts[ISSUES]} with issues, {counts[FAILED]} failed; "
                  f"wall time {wall_s:.1f} s; exit {exit_code} ({BATCH_EXIT_CODES[exit_code]})",
                  highlight=False, markup=False)
