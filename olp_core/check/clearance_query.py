"""Fast clearance queries for a planner or a controller emulator: the check stage's sweep
(compiled lower bounds, python-fcl only for the near pairs, every body's clearance) on a
path of configurations or on one configuration.

The public face is :mod:`olp_core.simulate` (:func:`path_clearance`,
:class:`~olp_core.simulate.CollisionProbe`); see ``docs/simulation.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

if TYPE_CHECKING:
    from olp_core.collision.world import CollisionWorld


@dataclass(frozen=True)
class Violation:
    """One pair nearer than its clearance over a range of samples.

    ``first``/``last``: sample indices (inclusive) of the range; ``kind``: ``block`` (robot
    against a plate), ``self`` (the robot against itself) or ``robot``; ``a``/``b``: the
    two bodies (``R1/link_4``, ``plate FR66-FL``); ``distance_mm``: the smallest distance
    measured over the range, 0 when they touch; ``required_mm``: the clearance required
    (0: contact only).
    """

    first: int
    last: int
    kind: str
    a: str
    b: str
    distance_mm: float
    required_mm: float

    @property
    def touching(self) -> bool:
        return self.distance_mm <= 0.0

    @property
    def detail(self) -> str:
        """One line: ``R1/link_4 is 12.3 mm from plate FR66-FL (needs 25 mm)`` or
        ``R1/link_4 touches plate FR66-FL``."""
        if self.required_mm <= 0.0:
            return f"{self.a} touches {self.b}"
        if self.touching:
            return f"{self.a} touches {self.b} (needs {self.required_mm:g} mm)"
        return f"{self.a} is {self.distance_mm:.1f} mm from {self.b} (needs {self.required_mm:g} mm)"


def path_violations(world: "CollisionWorld", robot: str, q_samples_urdf, contact_mask=None, *,
                    joint_names: Sequence[str] | None = None, margin_mm: float = 1.0) -> list[Violation]:
    """Every sample of a path of ``robot`` checked against the plates and itself with the
    world's clearances (:class:`~olp_core.collision.clearance.Clearances`).

    ``q_samples_urdf`` (n, dof): joint values, URDF convention, deg / mm; ``contact_mask``
    (n,) bools: the samples where the torch tip is meant to touch (it is left out there;
    default: nowhere). Every sample is either tested (bounds, fcl for the near pairs) or
    proven free by conservative advancement from the previous tested sample; samples in
    violation are all tested, so each range is exact. Ranges never span a change of
    ``contact_mask``. Returned in order of their first sample.
    """
    from olp_core.check.sweep import sweep_issues
    from olp_core.motion.io import SampledTrajectory
    from olp_core.motion.trajectory import SAMPLE_S

    q = np.ascontiguousarray(np.atleast_2d(np.asarray(q_samples_urdf, float)))
    n = len(q)
    if n == 0:
        return []
    mask = np.zeros(n, bool) if contact_mask is None else np.asarray(contact_mask, bool).reshape(-1)
    if len(mask) != n:
        raise ValueError(f"contact_mask has {len(mask)} entries for {n} samples")
    names = list(joint_names) if joint_names is not None else list(world.robot(robot).joint_names)
    if q.shape[1] != len(names):
        raise ValueError(f"{q.shape[1]} joint values per sample for robot {robot}'s {len(names)} joints")
    line = np.concatenate([[1], 1 + np.cumsum(mask[1:] != mask[:-1])]).astype(np.int64)
    contact_lines = {int(x) for x in np.unique(line[mask])}
    traj = SampledTrajectory(robot, "", names, q, mask.copy(), line, SAMPLE_S, [])
    records: list[tuple] = []
    sweep_issues(world, traj, {}, contact_lines, margin_mm=margin_mm, contact_stride=1, records=records)
    out = [Violation(int(k0), int(k1), kind, a, b, 0.0 if d is None else float(d), float(need))
           for k0, k1, kind, a, b, _line, d, need in records]
    return sorted(out, key=lambda v: (v.first, v.kind, v.a, v.b))


def violations_at(world: "CollisionWorld", robot: str, q_urdf, *, tip_may_touch: bool | None = None,
                  joint_names: Sequence[str] | None = None, sensing: bool = False) -> list[Violation]:
    """The violations of ``robot`` at one configuration (``first == last == 0``): what
    :func:`path_violations` reports for a path of that one sample, without its
    advancement. One compiled call bounds every geometry against every plate and every
    checked self pair; fcl measures only the pairs a bound cannot clear (collide where the
    clearance is 0, distance below it elsewhere).

    ``tip_may_touch``: True leaves the torch tip out (it is meant to touch here), False
    checks it as any body, None (the controller's rule) lets it touch while the TCP lies
    within the world's ``tip_tolerance_mm`` of a plate.
    """
    from olp_core.check.sweep import BAND_M, REFINE_M, _fcl_collide, _fcl_distance, _pair_bounds, _prepared
    from olp_core.collision.bounds import plate_bounds
    from olp_core.errors import RobotModelError

    q = np.ascontiguousarray(np.asarray(q_urdf, float).reshape(-1))
    names = list(joint_names) if joint_names is not None else list(world.robot(robot).joint_names)
    if len(q) != len(names):
        raise ValueError(f"{len(q)} joint values for robot {robot}'s {len(names)} joints")
    try:
        g, rob, pairs, _ = _prepared(world, robot, names)
    except (RobotModelError, ValueError) as exc:
        raise RobotModelError(f"robot {robot}: clearances need the collision bounds: {exc}") from exc
    rob._k = rob.poses_k = -1
    rg = rob.rg
    clr = world.geometry_clearances_m(robot, sensing)  # sensing: during a touch search
    poses = rob.pose(0, q)
    found: list[Violation] = []
    nearest: dict[tuple[str, str], float] = {}
    touching: set[tuple[str, str]] = set()
    if world._plates:
        objs = np.array([i for i in range(rob.n) if i != g.tip or tip_may_touch is not True], np.int64)
        rows = np.empty((len(objs), len(world._plates)))
        plate_bounds(poses, rob.kinds, rob.params, objs, *world.plate_boxes.arrays,
                     max(REFINE_M, float(clr.max(initial=0.0)) + 0.005), rows)
        for n, p in zip(*np.nonzero(rows <= np.maximum(clr[objs], BAND_M)[:, None])):
            i = int(objs[n])
            rob.place(0, q, (i,))
            key = (rg.labels[i], f"plate {world.plate_names[p]}")
            if clr[i] > 0.0:
                d = _fcl_distance(rg.objects[i], world._plates[p])
                if d < clr[i]:  # a link may carry several solids: the most violating
                    dm, need = max(0.0, d) * 1000.0, 1000.0 * float(clr[i])
                    if key not in nearest or dm - need < nearest[key][0] - nearest[key][1]:
                        nearest[key] = (dm, need)
            elif rows[n, p] <= BAND_M and _fcl_collide(rg.objects[i], world._plates[p]):
                touching.add(key)
    for a, b in sorted(touching):
        found.append(Violation(0, 0, "block", a, b, 0.0, 0.0))
    for (a, b), (d, need) in sorted(nearest.items()):
        found.append(Violation(0, 0, "block", a, b, d, need))
    if pairs:
        pi = np.array([x for x, _ in pairs], np.int64)
        pj = np.array([y for _, y in pairs], np.int64)
        low = _pair_bounds(rob, poses, rob, poses, pi, pj)
        selfs = set()
        for n in np.nonzero(low <= BAND_M)[0].tolist():
            i, j = pairs[n]
            rob.place(0, q, (i, j))
            if _fcl_collide(rg.objects[i], rg.objects[j]):
                selfs.add((rg.labels[i], rg.labels[j]))
        found += [Violation(0, 0, "self", a, b, 0.0, 0.0) for a, b in sorted(selfs)]
    if tip_may_touch is None and found:
        from olp_core.collision.robot_instance import TORCH_TIP

        tip = f"{robot}/{TORCH_TIP}"
        tips = [v for v in found if v.kind == "block" and v.a == tip]
        if tips:
            if world.tcp_plate_distance_at_mm(robot, q, names) <= world.options.tip_tolerance_mm:
                found = [v for v in found if v not in tips]
    return found
