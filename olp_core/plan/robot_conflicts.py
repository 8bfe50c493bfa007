"""Robots of one cell that would come nearer each other than their clearance: which seam to
leave out so they never do.

The verified planner builds each robot's program on its own (side by side in workers).
Robots on one gantry move at the same time, though: all start at t = 0 and a finished
robot holds its last position, which is how the check stage sweeps them against each
other (:func:`olp_core.check.sweep.robot_robot_sweep_issues`, the clearance
``robot_robot``). After the robots are planned, the same sweep runs over the planner's own
recordings (the check stage's samples, by construction); for every interval where two
robots come too near, one seam visit is left out — the seam the robot the sweep reports
is welding or moving to at that moment, else the other robot's — and that robot is
planned again without it. What cannot be made safe is never programmed: the seam goes on
the manual-welding list with the pair and the time.

This is a zone rule learnt from the motion, not a timed interlock: robots never wait for
each other. Units: mm, s.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any, Mapping

if TYPE_CHECKING:
    from olp_core.plan.repair import RobotRepair

_SAMPLE = re.compile(r"\(samples? (\d+)")
_OTHER = re.compile(r"(?:touches|from) ([^/\s]+)/")


def _seam_at(rep: "RobotRepair", k: int) -> str | None:
    """The seam ``rep``'s robot is welding at sample ``k`` or, on a move between seams,
    the next seam it goes to (the last one it welded after its last seam)."""
    traj = rep.trajectory
    if traj is None or len(traj.line) == 0:
        return None
    k = min(max(k, 0), len(traj.line) - 1)
    lines = traj.line
    for j in range(k, len(lines)):
        seam = rep.labels.get(int(lines[j]), (None, ""))[0]
        if seam is not None:
            return seam
    for j in range(k, -1, -1):
        seam = rep.labels.get(int(lines[j]), (None, ""))[0]
        if seam is not None:
            return seam
    return None


def conflicting_seams(world: Any, reps: Mapping[str, "RobotRepair"], margin_mm: float
                      ) -> dict[str, dict[str, str]]:
    """Robot → {seam: why} to leave out: one seam per interval where two robots of ``reps``
    come nearer than the world's robot–robot clearance. Empty when they never do (or only
    one robot has a recording)."""
    from olp_core.check.sweep import robot_robot_sweep_issues

    trajs = {r: rep.trajectory for r, rep in reps.items() if rep.trajectory is not None}
    if len(trajs) < 2:
        return {}
    labels = {r: reps[r].labels for r in trajs}
    found = robot_robot_sweep_issues(world, trajs, labels, margin_mm=margin_mm)
    out: dict[str, dict[str, str]] = {}
    for robot, issues in sorted(found.items()):
        for issue in issues:
            m, o = _SAMPLE.search(issue.detail or ""), _OTHER.search(issue.detail or "")
            k = int(m.group(1)) if m else 0
            other = o.group(1) if o else None
            who, seam = robot, issue.seam
            if seam is None and other in reps:  # the robot reported is travelling: the other one's seam
                other_seam = reps[other].labels.get(int(reps[other].trajectory.line[min(
                    k, len(reps[other].trajectory.line) - 1)]), (None, ""))[0]
                if other_seam is not None:
                    who, seam = other, other_seam
            if seam is None:
                seam = _seam_at(reps[robot], k)
            if seam is None:
                continue
            out.setdefault(who, {}).setdefault(
                seam, f"comes nearer {other if who == robot else robot} than the robot–robot clearance: "
                      f"{issue.detail}")
    return out
