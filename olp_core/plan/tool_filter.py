"""Can a torch attitude be welded at all? The tool alone along the weld, before any simulation.

The torch is fixed to the TCP, so its clearance from the plates along a seam follows
from the teaching points alone (:func:`olp_core.collision.tool_clearance.tool_slack_mm`).
An attitude whose nozzle comes closer to a plate than the nozzle's clearance somewhere
on the weld fails whatever the gantry station, IK branch or via points are: the repair
search skips it without simulating it.

The poses tested are the weld's teaching points, ``between`` poses on each linear move
between them (position linear, orientation slerped, as the controller moves), and the
approach and retreat points. Units: mm, {W}.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from olp_core.geometry.rotations import matrix_from_rpy_deg

if TYPE_CHECKING:
    from olp_core.domain import Seam
    from olp_core.domain.seam import TeachingPoint


def _pose(tp: "TeachingPoint") -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = matrix_from_rpy_deg(*tp.rpy_deg)
    t[:3, 3] = tp.position
    return t


def weld_poses_mm(seam: "Seam", between: int = 3) -> list[tuple[str, np.ndarray]]:
    """(where, TCP pose in {W}, mm) along ``seam``: approach, the teaching points with
    ``between`` poses on each move between them, retreat."""
    from olp_core.motion.moves import rotation_between

    pts = list(seam.points)
    out: list[tuple[str, np.ndarray]] = [("approach", _pose(seam.approach))]
    for k, tp in enumerate(pts):
        t0 = _pose(tp)
        out.append((f"weld point {k + 1}", t0))
        if k + 1 < len(pts):
            t1 = _pose(pts[k + 1])
            for j in range(1, between + 1):
                s = j / (between + 1)
                t = np.eye(4)
                t[:3, :3] = rotation_between(t0[:3, :3], t1[:3, :3], s)
                t[:3, 3] = (1.0 - s) * t0[:3, 3] + s * t1[:3, 3]
                out.append((f"weld {k + 1}-{k + 2}", t))
    out.append(("retreat", _pose(seam.retreat)))
    return out


def tool_problem(world: Any, robot: str, seam: "Seam", between: int = 3) -> tuple[str | None, bool]:
    """Why the tool cannot weld ``seam`` with its teaching points' attitudes (the first
    pose where a tool body is nearer a plate than its clearance), or None; and whether
    that holds for every roll of the torch about its axis (the failing body is coaxial
    with it, as the gas nozzle)."""
    from olp_core.collision.tool_clearance import tool_slack_mm, worst_tool_body

    poses = weld_poses_mm(seam, between)
    at = [p for _, p in poses]
    for coaxial in (True, False):
        slack = tool_slack_mm(world, robot, at, coaxial=coaxial)
        bad = np.flatnonzero(slack < 0.0)
        if len(bad):
            where, pose = poses[int(bad[0])]
            label, s, plate = worst_tool_body(world, robot, pose)
            near = f"touches {plate}" if s < -900.0 else f"{-s:.1f} mm inside its clearance from {plate}"
            return f"tool: {label} {near} at the {where} (no arm pose can help)", coaxial
    return None, False
