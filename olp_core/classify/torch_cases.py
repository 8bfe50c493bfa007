"""Seed 1's torch cases (eqs. 1–9) on a weld's vertex chain.

The paper gathers "three adjacent points" of the edges "listed line by line in
accordance with the sequence of composing the object". Here a triple
``(p1, p2, p3)`` is evaluated for every straight piece ``p2 → p3`` of a weld whose
preceding straight leg ``p1 → p2`` is known:

- inside the weld: the previous segment;
- for the weld's first segment: the weld's own last segment when the weld is a
  closed path, otherwise the last segment of the nearest weld *of the same joint*,
  searching backwards in file order (and wrapping around), that ends at this weld's
  start (within ``join_tol_mm``).

A triple is evaluated only when both legs are straight, both lie on the plate
(within ``horizontal_deg`` of horizontal: the paper's u_TB is "projected on a
plate") and they turn by at least ``corner_min_deg`` (smaller turns are a straight
continuation, not a corner). The seam's case is 3 if any triple is case 3, else
the first case 1 or 2 in chain order, else 4; None when no triple was evaluated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from olp_core.classify.shapes import PathPiece, ShapeRules, line_band
from olp_core.geometry.torch_pose import TorchPose, torch_pose_from_points


@dataclass(frozen=True)
class Leg:
    """A straight leg preceding a weld's first piece: its start and end (mm, {O}) and where it comes from."""

    start: np.ndarray
    end: np.ndarray
    label: str


@dataclass(frozen=True)
class CornerPose:
    """Eqs. 1–9 for piece ``piece`` of a weld (``p2`` = vertex ``piece``, ``p3`` = vertex ``piece + 1``)."""

    piece: int
    pose: TorchPose
    predecessor: str


def leading_leg(index: int, joint_paths: list[list[PathPiece]], weld_ids: list[str],
                rules: ShapeRules) -> Leg | None:
    """The straight leg that precedes the first piece of weld ``index`` of a joint, or None.

    Parameters
    ----------
    index : int
        Position of the weld in its joint (file order).
    joint_paths : list of list of PathPiece
        The joint's welds as paths, in file order.
    weld_ids : list of str
        Their ids (for the label).
    rules : ShapeRules
        ``join_tol_mm`` decides "ends at".
    """
    own = joint_paths[index]
    start = own[0].start
    if len(own) >= 2 and float(np.linalg.norm(own[-1].end - start)) <= rules.join_tol_mm:
        last = own[-1]
        return Leg(last.start, last.end, f"segment {len(own)} of the same weld") if last.arc is None else None
    n = len(joint_paths)
    for step in range(1, n):
        j = (index - step) % n
        other = joint_paths[j][-1]
        if float(np.linalg.norm(other.end - start)) <= rules.join_tol_mm:
            return Leg(other.start, other.end, f"weld {weld_ids[j]}") if other.arc is None else None
    return None


def _turn_deg(a: np.ndarray, b: np.ndarray) -> float:
    ua, ub = a / np.linalg.norm(a), b / np.linalg.norm(b)
    return math.degrees(math.acos(max(-1.0, min(1.0, float(np.dot(ua, ub))))))


def corner_poses(pieces: list[PathPiece], leg: Leg | None, rules: ShapeRules, *, thin_mm: float,
                 long_mm: float, corner_min_deg: float) -> list[CornerPose]:
    """Eqs. 1–9 at every evaluable corner of a weld path, in chain order.

    Parameters
    ----------
    pieces : list of PathPiece
        The weld in {O}.
    leg : Leg or None
        The straight leg before the first piece (:func:`leading_leg`).
    rules : ShapeRules
        ``horizontal_deg`` decides "on the plate".
    thin_mm, long_mm : float
        Seed 1's 20 mm and 200 mm, mm.
    corner_min_deg : float
        Smallest turn between the legs for a corner, degrees.
    """
    out: list[CornerPose] = []
    for k, piece in enumerate(pieces):
        if piece.arc is not None:
            continue
        if k == 0:
            if leg is None:
                continue
            p1, label = leg.start, leg.label
            prev_dir = leg.end - leg.start
        else:
            prev = pieces[k - 1]
            if prev.arc is not None:
                continue
            p1, label = prev.start, f"segment {k} of the same weld"
            prev_dir = prev.end - prev.start
        if float(np.linalg.norm(prev_dir)) < 1e-9:
            continue
        if line_band(prev_dir, rules) != "horizontal" or line_band(piece.direction, rules) != "horizontal":
            continue
        if _turn_deg(prev_dir, piece.end - piece.start) < corner_min_deg:
            continue
        pose = torch_pose_from_points(p1, piece.start, piece.end, thin_mm=thin_mm, long_mm=long_mm)
        out.append(CornerPose(k, pose, label))
    return out


def seam_case(poses: list[CornerPose]) -> int | None:
    """The case reported for a seam: 3 if any corner is case 3, else the first 1 or 2, else 4; None without corners."""
    if not poses:
        return None
    cases = [c.pose.case for c in poses]
    if 3 in cases:
        return 3
    for c in cases:
        if c in (1, 2):
            return c
    return 4
