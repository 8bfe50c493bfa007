"""Collision checking with python-fcl: robot links and torch against the block's plates,
self-collision, robot against robot, along trajectories.

Importing this package is cheap; the names below load their modules (numpy, fcl,
pinocchio) on first use:

- :class:`CollisionWorld`, :class:`CollisionOptions`, :class:`Contact`,
  :class:`Clearance` (:mod:`olp_core.collision.world`);
- :func:`collision_issues`, :func:`robot_robot_issues` (:mod:`olp_core.collision.along`);
- :class:`RobotInstance`, :func:`robot_instance_from_model`
  (:mod:`olp_core.collision.robot_instance`).

The collision sweep's compiled parts (numba, loaded on first use) live in
:mod:`olp_core.collision.chain` (forward kinematics of the collision geometry) and
:mod:`olp_core.collision.bounds` (lower bounds of geometry–plate and geometry–geometry
distances); see ``docs/collision.md``.
"""

from __future__ import annotations

import importlib
from typing import Any

_WHERE = {
    "CollisionWorld": "world",
    "CollisionOptions": "world",
    "Contact": "world",
    "Clearance": "world",
    "collision_issues": "along",
    "robot_robot_issues": "along",
    "RobotInstance": "robot_instance",
    "robot_instance_from_model": "robot_instance",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(importlib.import_module(f"olp_core.collision.{_WHERE[name]}"), name)
    raise AttributeError(f"module 'olp_core.collision' has no attribute {name!r}")
