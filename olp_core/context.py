"""What a stage sees while it runs: the job, the cell, the artifacts so far, the output
folder (a temporary one, moved into place when the run succeeds), the seed."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from pydantic import BaseModel, ConfigDict

from olp_core.naming import safe_join

if TYPE_CHECKING:
    from olp_core.domain import Block, Cell, ProgramSet, SeamSet
    from olp_core.plugins import Plugins
    from olp_core.robots import RobotModel


class PipelineState(BaseModel):
    """The artifacts of the stages run so far, one field per stage (named as the stage);
    ``block``, ``seams`` and ``programs`` are readable aliases of ``read``, ``classify``
    and ``write``."""

    model_config = ConfigDict(arbitrary_types_allowed=True)

    read: Any = None  # Block
    classify: Any = None  # SeamSet
    sequence: Any = None  # Sequence
    check: Any = None  # CheckReport
    write: Any = None  # ProgramSet
    link: Any = None  # LinkReport
    scene: Any = None  # SceneReport

    @property
    def block(self) -> "Block | None":
        return self.read

    @property
    def seams(self) -> "SeamSet | None":
        return self.classify

    @property
    def programs(self) -> "ProgramSet | None":
        return self.write


@dataclass
class StageContext:
    """Passed to every stage method.

    - ``cell``: the job's cell (robots, gantry, block placement), mm/deg.
    - ``state``: artifacts of earlier stages (``ctx.state.block``, ``.seams``,
      ``.sequence``, ``.check``, ``.programs``, ``.link``).
    - ``out_dir``: the run's (temporary) output folder; write only through
      :meth:`output_path`.
    - ``job_dir``: the job file's folder (resolve job paths with :meth:`resolve`).
    - ``seed``: the run's random seed; same seed, same result.
    """

    cell: "Cell"
    out_dir: Path
    job_dir: Path = field(default_factory=Path.cwd)
    seed: int = 0
    job_name: str = "job"
    state: PipelineState = field(default_factory=PipelineState)
    plugins: "Plugins | None" = None
    plan_options: Any = None
    """The job's validated ``plan`` options (:class:`olp_core.planning.PlanOptions`): the
    write stage and any stage that simulates the planned programs use the same ones."""
    warnings: list[str] = field(default_factory=list)
    progress: Callable[[str], None] = lambda message: None
    _robot_cache: dict[str, Any] = field(default_factory=dict)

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
