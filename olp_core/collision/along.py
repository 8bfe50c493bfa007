"""Collision checks along sampled trajectories, reported per seam and motion.

A trajectory (:class:`~olp_core.motion.trajectory.Trajectory`) is checked every
``every_n``-th sample (and always at its last one). Consecutive checked samples with the
same touching pair and the same program line become one
:class:`~olp_core.stages.PointIssue`, whose ``detail`` gives the pair, the time span (s)
and the samples. Which seam and motion a sample belongs to comes from the trajectory's
``line[k]`` through ``labels``: a function ``line -> (seam id or None, motion label)``
(the checker knows what each line or step is); without it, ``point`` is ``line N`` (or
``sample k`` when the trajectory has no lines). The torch-tip allowance is active at the
samples where ``arc_on[k]`` is true.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Mapping

from olp_core.collision.world import REASONS, CollisionWorld
from olp_core.stages import PointIssue

if TYPE_CHECKING:
    from olp_core.motion.trajectory import Trajectory

Labels = Callable[[int], "tuple[str | None, str | None]"]


def _checked_samples(n: int, every_n: int) -> list[int]:
    if every_n < 1:
        raise ValueError("every_n must be at least 1")
    ks = list(range(0, n, every_n))
    if n and ks[-1] != n - 1:
        ks.append(n - 1)
    return ks


def labels_from_segments(traj) -> Labels | None:
    """``line -> (seam, "<kind> move, line N")`` from the trajectory's ``segments`` (the
    checker fills them); None when it has none."""
    segs = {int(s.line): s for s in (getattr(traj, "segments", None) or [])}
    if not segs:
        return None

    def label(line: int) -> tuple[str | None, str | None]:
        seg = segs.get(int(line))
        if seg is None:
            return None, f"line {line}"
        return seg.seam, f"{seg.kind} move, line {line}"

    return label


def _label(traj: "Trajectory", k: int, labels: Labels | None) -> tuple[str | None, str | None, int | None]:
    line = int(traj.line[k]) if k < len(traj.line) else None
    if labels is not None and line is not None:
        seam, motion = labels(line)
        return seam, motion, line
    return None, (f"line {line}" if line is not None else f"sample {k}"), line


class _Runs:
    """Groups contacts of consecutive checked samples into issues.

    ``step`` takes, per key ``(kind, a, b, line)``, ``(text, seam, point)`` for a contact,
    or ``(text, seam, point, (distance_mm, required_mm))`` for a clearance violation: its
    issue then says how near ``a`` came to ``b`` over the run (the smallest distance
    measured) against the clearance required. ``records`` keeps every closed run as
    ``(k0, k1, kind, a, b, line, distance_mm or None, required_mm)``.
    """

    def __init__(self, dt_s: float) -> None:
        self.dt = dt_s
        self.open: dict[tuple, list] = {}
        self.done: list[tuple[int, PointIssue]] = []
        self.records: list[tuple] = []

    def step(self, k: int, keys: dict[tuple, tuple]) -> None:
        for key in list(self.open):
            if key not in keys:
                self._close(key)
        for key, (text, seam, point, *near) in keys.items():
            d, need = near[0] if near else (None, 0.0)
            if key in self.open:
                run = self.open[key]
                run[1] = k
                if d is not None and (run[5] is None or d < run[5]):
                    run[5] = d
            else:
                self.open[key] = [k, k, text, seam, point, d, need]

    def _close(self, key: tuple) -> None:
        k0, k1, text, seam, point, d, need = self.open.pop(key)
        span = (f"at t={k0 * self.dt:.3f} s (sample {k0})" if k0 == k1 else
                f"from t={k0 * self.dt:.3f} s to t={k1 * self.dt:.3f} s (samples {k0}-{k1})")
        reason = REASONS[key[0]]
        if d is not None:
            a, b = key[1], key[2]
            text = (f"{a} touches {b} (needs {need:g} mm)" if d <= 0.0 else
                    f"{a} is {d:.1f} mm from {b} (needs {need:g} mm)")
            if d > 0.0:
                reason = "clearance"
        self.records.append((k0, k1, key[0], key[1], key[2], key[3], d, need))
        self.done.append((k0, PointIssue(seam=seam, point=point, reason=reason, detail=f"{text} {span}")))

    def finish(self) -> list[PointIssue]:
        for key in list(self.open):
            self._close(key)
        return [issue for _, issue in sorted(self.done, key=lambda t: t[0])]


def collision_issues(world: CollisionWorld, trajectory: "Trajectory", every_n: int = 1, *,
                     labels: Labels | None = None) -> list[PointIssue]:
    """Robot–block and self-collisions of one robot along its trajectory.

    Parameters
    ----------
    world : CollisionWorld
        Holds the robot named ``trajectory.robot``.
    trajectory : Trajectory or olp_core.motion.io.SampledTrajectory
        Joint values (deg / mm, URDF convention) every ``dt_s`` s.
    every_n : int
        Check every n-th sample (1 = all); the last sample is always checked.
    labels : callable, optional
        ``line -> (seam id, motion label)`` for the report; by default taken from the
        trajectory's ``segments`` (seam and move kind per line) when it has them.

    Returns
    -------
    list of PointIssue
        One per touching pair and contiguous run of checked samples on one line, in time order.
    """
    labels = labels or labels_from_segments(trajectory)
    runs = _Runs(trajectory.dt_s)
    for k in _checked_samples(len(trajectory.positions), every_n):
        at_seam = bool(trajectory.arc_on[k]) if k < len(trajectory.arc_on) else False
        contacts = world.contacts_at(trajectory.robot, trajectory.positions[k], trajectory.joint_names,
                                     at_seam=at_seam)
        seam, point, line = _label(trajectory, k, labels)
        runs.step(k, {(c.kind, c.a, c.b, line): (f"{c.a} touches {c.b}", seam, point)
                      for c in contacts if not c.accepted})
    return runs.finish()


def robot_robot_issues(world: CollisionWorld, trajectories: Mapping[str, "Trajectory"], every_n: int = 1, *,
                       labels: Mapping[str, Labels] | None = None) -> list[PointIssue]:
    """Robot–robot collisions of robots moving at the same time (e.g. on one gantry).

    All trajectories start at t = 0; sample k of the first (by name) sets the time
    ``t = k·dt`` and each robot is taken at its nearest sample to ``t``, holding its last
    position once its program has ended. Issues carry the seam and motion of the first
    robot of the touching pair.

    Parameters
    ----------
    world : CollisionWorld
        Holds every robot named in ``trajectories``.
    trajectories : mapping of str to Trajectory
        Robot name → its trajectory.
    every_n : int
        Check every n-th time step (1 = all); the last one is always checked.
    labels : mapping of str to callable, optional
        Robot name → ``line -> (seam id, motion label)``; by default from each
        trajectory's ``segments``.
    """
    names = sorted(trajectories)
    if len(names) < 2:
        return []
    dt = min(trajectories[n].dt_s for n in names)
    steps = max(round(trajectories[n].duration_s / dt) + 1 for n in names)
    runs = _Runs(dt)
    for k in _checked_samples(steps, every_n):
        t = k * dt
        for n in names:
            tr = trajectories[n]
            world.place(n, tr.positions[min(len(tr.positions) - 1, round(t / tr.dt_s))], tr.joint_names)
        keys: dict[tuple, tuple[str, str | None, str | None]] = {}
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                tr = trajectories[a]
                ka = min(len(tr.positions) - 1, round(t / tr.dt_s))
                seam, point, line = _label(tr, ka, (labels or {}).get(a) or labels_from_segments(tr))
                for c in world.robot_contacts(a, b):
                    keys[(c.kind, c.a, c.b, line)] = (f"{c.a} touches {c.b}", seam, point)
        runs.step(k, keys)
    return runs.finish()
