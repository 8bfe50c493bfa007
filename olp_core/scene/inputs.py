"""Which trajectory the scene shows for each robot.

Rule: the controller link's executed trace wins over the checker's simulation.

1. the link stage's artifact (a :class:`~olp_core.stages.LinkReport`): the ``RobotRun`` of the
   robot with a ``trace_file`` that exists;
2. else the check stage's artifact (a :class:`~olp_core.stages.CheckReport`): the first file of
   ``files`` that holds a :class:`~olp_core.motion.trajectory.Trajectory` whose ``robot``
   is this robot;
3. else none: the robot stands still at its home configuration.

Relative paths are relative to the run's output folder. Trajectory files are the JSON
form of :class:`~olp_core.motion.trajectory.Trajectory` (``*.json``) or the NPZ of
:mod:`olp_core.motion.io` (``*.npz``, for long programs).
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING

from olp_core.errors import UserInputError
from olp_core.motion.trajectory import Trajectory

if TYPE_CHECKING:
    from olp_core.context import StageContext


def trajectory_from_file(path: Path):
    """Read a trajectory file: JSON (a :class:`Trajectory`) or NPZ
    (:func:`olp_core.motion.io.read_trajectory`, returns a ``SampledTrajectory``).

    Raises
    ------
    UserInputError
        The file is missing, is not JSON, or does not hold a trajectory (message names
        the file, and the line and column of a JSON syntax error).
    """
    if Path(path).suffix.lower() == ".npz":
        from olp_core.motion.io import read_trajectory

        return read_trajectory(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise UserInputError(f"cannot read trajectory: {exc.strerror}", path=path) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserInputError(f"trajectory is not JSON: {exc.msg}", path=path, line=exc.lineno,
                             column=exc.colno) from None
    try:
        traj = Trajectory.model_validate(data)
    except ValueError as exc:
        first = str(exc).splitlines()
        raise UserInputError(f"not a trajectory: {' '.join(first[:3])}", path=path) from None
    for k, row in enumerate(traj.positions):
        if len(row) != len(traj.joint_names):
            raise UserInputError(f"sample {k} has {len(row)} values for {len(traj.joint_names)} joints", path=path)
    return traj


def _resolve(ctx: "StageContext", name: str) -> Path:
    p = Path(name)
    return p if p.is_absolute() else ctx.out_dir / p


def _robot_of(path: Path) -> str | None:
    """The ``robot`` a trajectory file is for, None when it is not a trajectory file."""
    try:
        if path.suffix.lower() == ".npz":
            with zipfile.ZipFile(path) as zf:
                head = json.loads(zf.read("meta.json"))
        elif path.suffix.lower() == ".json":
            head = json.loads(path.read_text(encoding="utf-8"))
            if not isinstance(head, dict) or "positions" not in head:
                return None
        else:
            return None
    except (OSError, KeyError, ValueError, zipfile.BadZipFile):
        return None
    robot = head.get("robot") if isinstance(head, dict) else None
    return robot if isinstance(robot, str) else None


def trajectories_for_scene(ctx: "StageContext", link=None, check=None) -> dict[str, tuple["Trajectory", str]]:
    """Robot name → (its trajectory, where it came from: ``link`` or ``check``), for the
    robots of ``ctx.cell`` that have one (see the module docstring for the rule):
    ``link`` is the link stage's :class:`~olp_core.stages.LinkReport` and ``check`` the
    check stage's :class:`~olp_core.stages.CheckReport`, each None when the job has none."""
    wanted = {r.name for r in ctx.cell.robots}
    out: dict[str, tuple["Trajectory", str]] = {}
    for run in (getattr(link, "robots", None) or []):
        if run.robot in wanted and run.robot not in out and run.trace_file:
            path = _resolve(ctx, run.trace_file)
            if path.is_file():
                out[run.robot] = (trajectory_from_file(path), "link")
    for name in (getattr(check, "files", None) or []):
        path = _resolve(ctx, name)
        robot = _robot_of(path) if path.is_file() else None
        if robot in wanted and robot not in out:
            out[robot] = (trajectory_from_file(path), "check")
    return out
