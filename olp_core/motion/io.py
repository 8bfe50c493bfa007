"""Trajectory files: JSON (the :class:`Trajectory` model) or a compact NPZ.

A whole welding program sampled every 16 ms has hundreds of thousands of samples
(fr65's welds take hours at 6 mm/s), too many for JSON. :func:`write_trajectory`
writes ``<stem>.trajectory.json`` up to ``json_max_samples`` samples and
``<stem>.trajectory.npz`` beyond (``fmt="auto"``); both are byte-identical for the same
input. The NPZ is a zip with ``meta.json`` (robot, model, dt_s, joint_names, segments)
and ``positions.npy`` (K, n) float64 (URDF convention, deg/mm), ``arc_on.npy`` (K,)
bool, ``line.npy`` (K,) int32; ``numpy.load`` reads its arrays. :func:`read_trajectory`
reads either into a :class:`SampledTrajectory` (numpy arrays).
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from olp_core.errors import UserInputError
from olp_core.motion.trajectory import SAMPLE_S, Trajectory, TrajectorySegment

JSON_MAX_SAMPLES = 20000
"""``fmt="auto"`` writes JSON up to this many samples (about 5 minutes at 16 ms)."""

_ZIP_DATE = (1980, 1, 1, 0, 0, 0)


@dataclass
class SampledTrajectory:
    """A :class:`Trajectory` held as numpy arrays: ``positions`` (K, n) in the URDF
    convention (deg, mm), ``arc_on`` (K,) bool, ``line`` (K,) int, every ``dt_s`` s."""

    robot: str
    model: str
    joint_names: list[str]
    positions: np.ndarray
    arc_on: np.ndarray
    line: np.ndarray
    dt_s: float = SAMPLE_S
    segments: list[TrajectorySegment] = field(default_factory=list)

    @property
    def duration_s(self) -> float:
        return max(0, len(self.positions) - 1) * self.dt_s

    def to_model(self) -> Trajectory:
        return Trajectory(robot=self.robot, model=self.model, dt_s=self.dt_s, joint_names=list(self.joint_names),
                          positions=self.positions.tolist(), arc_on=[bool(a) for a in self.arc_on],
                          line=[int(x) for x in self.line], segments=list(self.segments))

    @classmethod
    def from_model(cls, t: Trajectory) -> "SampledTrajectory":
        k = len(t.positions)
        return cls(t.robot, t.model, list(t.joint_names), np.asarray(t.positions, float).reshape(k, len(t.joint_names)),
                   np.asarray(t.arc_on if t.arc_on else [False] * k, bool),
                   np.asarray(t.line if t.line else [0] * k, np.int64), t.dt_s, list(t.segments))


def _npy_bytes(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.ascontiguousarray(a), allow_pickle=False)
    return buf.getvalue()


def write_trajectory(traj: SampledTrajectory, stem: Path, fmt: str = "auto",
                     json_max_samples: int = JSON_MAX_SAMPLES) -> Path:
    """Write ``traj`` to ``<stem>.trajectory.json`` or ``.npz`` (see the module doc);
    returns the path written. ``fmt`` is ``auto``, ``json`` or ``npz``."""
    if fmt not in ("auto", "json", "npz"):
        raise UserInputError(f"trajectory format must be auto, json or npz, not {fmt!r}")
    stem = Path(stem)
    if fmt == "json" or (fmt == "auto" and len(traj.positions) <= json_max_samples):
        path = stem.with_name(stem.name + ".trajectory.json")
        path.write_text(traj.to_model().model_dump_json(), encoding="utf-8")
        return path
    path = stem.with_name(stem.name + ".trajectory.npz")
    meta = {"robot": traj.robot, "model": traj.model, "dt_s": traj.dt_s, "joint_names": list(traj.joint_names),
            "segments": [s.model_dump() for s in traj.segments]}
    members = [("meta.json", json.dumps(meta, sort_keys=True).encode("utf-8")),
               ("positions.npy", _npy_bytes(np.asarray(traj.positions, np.float64))),
               ("arc_on.npy", _npy_bytes(np.asarray(traj.arc_on, bool))),
               ("line.npy", _npy_bytes(np.asarray(traj.line, np.int32)))]
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in members:
            info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, data, compresslevel=6)
    return path


def read_trajectory(path: str | Path) -> SampledTrajectory:
    """Read a ``.trajectory.json`` or ``.trajectory.npz`` file (bad files raise
    :class:`UserInputError` naming the file)."""
    path = Path(path)
    try:
        if path.suffix == ".npz":
            with zipfile.ZipFile(path) as zf:
                meta = json.loads(zf.read("meta.json"))
                arrs = {n: np.load(io.BytesIO(zf.read(f"{n}.npy")), allow_pickle=False)
                        for n in ("positions", "arc_on", "line")}
            return SampledTrajectory(meta["robot"], meta["model"], list(meta["joint_names"]), arrs["positions"],
                                     arrs["arc_on"].astype(bool), arrs["line"].astype(np.int64), float(meta["dt_s"]),
                                     [TrajectorySegment.model_validate(s) for s in meta.get("segments", [])])
        return SampledTrajectory.from_model(Trajectory.model_validate_json(path.read_text(encoding="utf-8")))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as exc:
        raise UserInputError(f"not a readable trajectory file: {exc}", path=path) from exc
