"""Hand-made seams, cells and sequences for the DSME plugin tests (mm, degrees, {W})."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from olp_core.domain import (Cell, Gantry, RobotMount, RobotSequence, Seam, SeamSet, SeamVisit, Sequence,
                             WeldingConditions, Zone)
from olp_core.domain.seam import TeachingPoint

FILLET_TORCH = (0.7071, 0.0, -0.7071)
"""Torch of a horizontal fillet against a web facing -X: 45° down, pointing +X."""


def torch_rpy(torch, travel) -> tuple[float, float, float]:
    """The teaching-point orientation of a torch and travel direction (tool z along the torch)."""
    from olp_core.geometry.rotations import matrix_from_torch, rpy_deg_from_matrix

    return tuple(round(a, 3) for a in rpy_deg_from_matrix(matrix_from_torch(torch, travel)))


def _tp(role, p, rpy):
    return TeachingPoint(role=role, position=p, rpy_deg=rpy)


def make_seam(sid, points, *, geometry="horizontal_line", position="H", torch=FILLET_TORCH, leg=6.0,
              thickness=15.5, roles=None, clearance=100.0, **kw) -> Seam:
    """A seam through ``points`` (mm); approach/retreat ``clearance`` mm back along the torch."""
    roles = roles or (["start"] + ["end"] * (len(points) - 1) if len(points) > 1 else ["start"])
    a, b = points[0], points[-1]
    back = lambda p: tuple(p[i] - clearance * torch[i] for i in range(3))  # noqa: E731
    travel = tuple(points[1][i] - a[i] for i in range(3)) if len(points) > 1 else (0.0, 1.0, 0.0)
    rpy = torch_rpy(torch, travel)
    return Seam(id=sid, joint="J-1", position=position, geometry_class=geometry, length_mm=500.0,
                thickness_mm=thickness, leg_mm=leg, torch=torch,
                points=[_tp(r, p, rpy) for r, p in zip(roles, points)],
                approach=_tp("approach", back(a), rpy), retreat=_tp("retreat", back(b), rpy), **kw)


def two_robot_cell() -> Cell:
    return Cell(gantry=Gantry(), robots=[
        RobotMount(name="R1", model="dsme-hanging", gantry=True, zone=Zone(x_min_mm=0.0, x_max_mm=4000.0)),
        RobotMount(name="R2", model="dsme-hanging", gantry=True, zone=Zone(x_min_mm=4000.0, x_max_mm=9000.0)),
    ])


def two_seam_job():
    s1 = make_seam("W-1", [(1836.0, -25.0, 314.0), (1836.0, 500.0, 314.0)])
    s2 = make_seam("W-2", [(6000.0, 0.0, 20.0), (6000.0, 600.0, 20.0)], leg=None, thickness=12.0)
    seams = SeamSet(block="B1", classifier="test", seams=[s1, s2])
    seq = Sequence(sequencer="test", robots=[
        RobotSequence(robot="R1", visits=[SeamVisit(seam="W-1")]),
        RobotSequence(robot="R2", visits=[SeamVisit(seam="W-2", reversed=True)]),
    ])
    return seams, seq, two_robot_cell()


@pytest.fixture
def kit():
    return SimpleNamespace(make_seam=make_seam, two_robot_cell=two_robot_cell, two_seam_job=two_seam_job,
                           WeldingConditions=WeldingConditions, FILLET_TORCH=FILLET_TORCH)
