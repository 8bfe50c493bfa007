"""Progress of a run on a terminal: the stage running and, inside it, a bar per task
(``R1: seams 12/41``). Quiet when the stream is not a terminal (:func:`run_progress`)."""

from __future__ import annotations

from typing import Any

from olp_core.context import NoProgress


class TerminalProgress:
    """A :class:`~olp_core.context.RunProgress` drawn with rich on ``console`` (transient:
    it disappears when the run ends). Use it as a context manager."""

    def __init__(self, console: Any) -> None:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

        self._bars = Progress(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                              TimeElapsedColumn(), console=console, transient=True)
        self._stage: Any = None
        self._label = ""
        self._tasks: dict[str, Any] = {}

    def __enter__(self) -> "TerminalProgress":
        self._bars.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._bars.stop()

    def stage(self, label: str, index: int, count: int) -> None:
        for task in self._tasks.values():
            self._bars.remove_task(task)
        self._tasks.clear()
        self._label = f"[{index + 1}/{count}] {label}"
        if self._stage is None:
            self._stage = self._bars.add_task(self._label, total=count, completed=index)
        else:
            self._bars.update(self._stage, description=self._label, completed=index)

    def task(self, description: str, done: int | None, total: int | None) -> None:
        if done is None and total is None:
            if self._stage is not None:
                self._bars.update(self._stage, description=f"{self._label}: {description}")
            return
        if description not in self._tasks:
            self._tasks[description] = self._bars.add_task(f"  {description}", total=total)
        self._bars.update(self._tasks[description], completed=done, total=total)


def run_progress(console: Any) -> "TerminalProgress | NoProgress":
    """A :class:`TerminalProgress` on ``console`` when it is a terminal, else a
    :class:`~olp_core.context.NoProgress` (output piped to a file stays clean)."""
    return TerminalProgress(console) if console.is_terminal else NoProgress()
