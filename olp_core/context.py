"""What a stage sees while it runs besides its inputs: the cell, the output folder (a
temporary one, moved into place when the run succeeds), the seed, robot models, warnings
and progress."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from olp_core.naming import safe_join

if TYPE_CHECKING:
    from olp_core.domain import Cell
    from olp_core.plugins import Plugins
    from olp_core.robots import RobotModel


class RunProgress(Protocol):
    """Where a run reports its progress (the CLI draws it on a terminal; tests may record
    it). Both methods must return quickly and never raise."""

    def stage(self, label: str, index: int, count: int) -> None:
        """Stage ``index`` (0-based) of ``count`` starts; ``label`` is ``"stage: use"``."""

    def task(self, description: str, done: int | None, total: int | None) -> None:
        """Progress inside the running stage: ``done`` of ``total`` items of
        ``description`` (``"R1: seams"``); a message only when both are None."""


class NoProgress:
    """A :class:`RunProgress` that shows nothing (also a no-op context manager)."""

    def __enter__(self) -> "NoProgress":
        return self

    def __exit__(self, *exc: object) -> None:
        pass

    def stage(self, label: str, index: int, count: int) -> None:
        pass

    def task(self, description: str, done: int | None, total: int | None) -> None:
        pass


@dataclass
class StageContext:
    """Passed to every stage method.

    - ``cell``: the job's cell (robots, gantry, block placement), mm/deg.
    - ``out_dir``: the run's (temporary) output folder; write only through
      :meth:`output_path`.
    - ``job_dir``: the job file's folder (resolve job paths with :meth:`resolve`).
    - ``seed``: the run's random seed; same seed, same result.
    - ``progress(description, done, total)``: report progress inside the stage (e.g.
      ``ctx.progress("R1: seams", 3, 41)``; a message alone with ``ctx.progress(text)``).

    A stage receives the artifacts of earlier stages as its ``inputs``, never here.
    """

    cell: "Cell"
    out_dir: Path
    job_dir: Path = field(default_factory=Path.cwd)
    seed: int = 0
    job_name: str = "job"
    plugins: "Plugins | None" = None
    warnings: list[str] = field(default_factory=list)
    reporter: RunProgress = field(default_factory=NoProgress)
    _robot_cache: dict[str, Any] = field(default_factory=dict)

    def progress(self, description: str, done: int | None = None, total: int | None = None) -> None:
        """Report progress inside the running stage (see the class docstring)."""
        self.reporter.task(description, done, total)

    def output_path(self, *parts: str, mkdir: bool = True) -> Path:
        """A path inside the output folder; ``..`` or absolute parts are rejected.

        Sanitise names that come from CAD files with
        :func:`olp_core.naming.safe_filename` first.
        """
        p = safe_join(self.out_dir, *parts)
        if mkdir:
            p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def relative(self, path: Path) -> str:
        """``path`` relative to the output folder, POSIX style (for artifacts)."""
        return Path(path).relative_to(self.out_dir).as_posix()

    def resolve(self, relative: str | Path) -> Path:
        p = Path(relative)
        return p if p.is_absolute() else self.job_dir / p

    def warn(self, message: str) -> None:
        self.warnings.append(message)

    def robot_model(self, name: str) -> "RobotModel":
        """The registered robot model ``name`` (``cell.robots[].model``)."""
        if name not in self._robot_cache:
            if self.plugins is None:
                raise KeyError(name)
            entry = self.plugins.registry.get("robot_model", name)
            self._robot_cache[name] = entry.impl()
        return self._robot_cache[name]
