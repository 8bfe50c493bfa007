"""Controller joint conventions ↔ the URDF's joint values (degrees; mm for prismatic).

- ``urdf``: the controller reports the URDF's joint values unchanged.
- ``fanuc``: FANUC measures J3 against the horizontal (FANUC digest §3, J23 factor 1 of
  the M-6iB): ``J3_urdf = J3_fanuc + J2`` and ``J3_fanuc = J3_urdf − J2``; the other joints
  are unchanged. For a model with more joints than six (an arm behind gantry axes) the
  coupling applies to the arm's J2/J3, found by ``arm_offset`` (index of J1).

A robot model's limits, home, speeds and accelerations are given in its controller
convention; :class:`~olp_core.motion.trajectory.Trajectory` holds URDF values.
"""

from __future__ import annotations

import numpy as np

from olp_core.errors import RobotModelError

CONVENTIONS = ("urdf", "fanuc")


def _check(convention: str) -> None:
    if convention not in CONVENTIONS:
        raise RobotModelError(f"unknown joint convention {convention!r}; known: {', '.join(CONVENTIONS)}")


def urdf_from_controller_deg(q, convention: str, arm_offset: int = 0) -> np.ndarray:
    """URDF joint values from controller joint values ``q`` (..., n), degrees/mm."""
    _check(convention)
    out = np.array(q, dtype=float, copy=True)
    if convention == "fanuc":
        out[..., arm_offset + 2] = out[..., arm_offset + 2] + out[..., arm_offset + 1]
    return out


def controller_from_urdf_deg(q, convention: str, arm_offset: int = 0) -> np.ndarray:
    """Controller joint values from URDF joint values ``q`` (..., n), degrees/mm."""
    _check(convention)
    out = np.array(q, dtype=float, copy=True)
    if convention == "fanuc":
        out[..., arm_offset + 2] = out[..., arm_offset + 2] - out[..., arm_offset + 1]
    return out
