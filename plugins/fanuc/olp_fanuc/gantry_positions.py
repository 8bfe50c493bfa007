"""Where the gantry stands for every point of a gantry robot's program, and the arm's IK:
the writer's own rule, the fallback for points the plan gives no configuration for.

The ``fanuc`` writer writes the configurations of the plan's simulation (the check
stage's; :func:`olp_fanuc.writer.planned_configurations`). This module places only what
that leaves open: every point of a plan without seam choices (a test's program), and the
points of a seam no configuration reaches or a via without one.

A FANUC controller drives the gantry of ``fanuc_m6ib_gantry`` as motion group 2: every
position carries the four gantry axes (GP2) beside the arm's pose (GP1). This module
chooses those gantry values, point by point in program order, with the station rule of
:mod:`olp_core.kinematics.gantry` (the rule the kinematic checker and the DSME emulator use):

- **a seam** (its approach, touch start, weld points and retreat): the gantry *holds* the
  seam's station — heading from the seam's mean torch direction, mount behind and above
  the middle of the weld points' bounding box (:meth:`GantryRule.station` of
  :meth:`GantryRule.heading_deg`) — so the arm alone welds and the controller's linear
  moves of group 1 are straight in the cell. When the arm cannot reach every point from
  there, the gantry *tracks* the TCP at that fixed heading (rule 2 per point; on a
  straight seam the arm then stands still relative to the head and group 2 carries the
  torch along the seam). When that fails too, the station rule per point (heading per
  pose); then holding stations at headings turned by ±90°, 180°, ±45°, ±135° (the arm
  beside or behind the seam: a seam near the robot's zone border, where the station's X
  is clamped, may need it). The first mode that reaches every point is taken, else the
  one reaching most (the first of equals).
- **touch sensing**: FANUC searches along an axis of group 1's frame (``Search[+X]``),
  which turns with the gantry head. A seam with a horizontal search direction (the web's
  normal) is first tried at the heading ``azimuth + k·90°`` nearest the rule's heading,
  so the search runs exactly along the arm's X or Y axis (the vertical search is along
  its Z axis anyway: the hanging arm's z points down); the rule's own heading only when
  the arm cannot weld the seam from there.
- **a via point** straight above a seam point (the previous retreat, or the next
  approach, as the planner puts them): that point's gantry values with Z raised by the
  height difference, so the arm keeps its pose and the torch rises (sinks) vertically;
  where Z cannot rise so far, or for other via points, the station rule per point.

The arm's configuration of each point is the IK branch nearest the previous point's
(the first nearest the robot's home). Units: mm, degrees; joint values in the model's
controller convention (FANUC: J3 against the horizontal).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from olp_core.errors import UnreachableError
from olp_core.geometry.rotations import pose_from_xyzwpr

if TYPE_CHECKING:
    from olp_core.domain import NeutralProgram
    from olp_core.kinematics.solver import RobotSolver

WELD_ROLES = ("start", "mid", "end")
HORIZONTAL_TOUCH = 0.9
"""A touch direction is horizontal when its horizontal part is at least this fraction of it."""
ABOVE_TOL_MM = 1.0
TURNED_DEG = (90.0, -90.0, 180.0, 45.0, -45.0, 135.0, -135.0)
"""Heading changes (deg) tried, holding the station, for a seam no other mode reaches."""
"""A via point is 'straight above' a seam point when their x and y differ by at most this, mm."""


@dataclass
class PointSolution:
    """One program point: the gantry values (4,) (x, y, z mm, r deg), the robot's full
    configuration ``q`` (n,) (None when unreachable) with the error, and the ``mode``
    that placed the gantry (``hold``, ``track``, ``rule``, ``above``)."""

    gantry: np.ndarray
    q: np.ndarray | None
    error: UnreachableError | None
    mode: str


def _pose(pt) -> np.ndarray:
    return pose_from_xyzwpr(np.array([*pt.position, *pt.rpy_deg], float))


def _solve_with_gantry(solver: "RobotSolver", t_world, gantry, q_prev) -> tuple[np.ndarray | None,
                                                                              UnreachableError | None]:
    """The IK solution nearest ``q_prev`` of TCP pose ``t_world`` (4×4 mm, {W}) with the
    gantry at ``gantry`` (4,), or the error."""
    g = np.asarray(gantry, float)
    q_near = np.concatenate([g, np.asarray(q_prev, float)[4:]])
    try:
        return solver.ik.solve(solver.base_world @ t_world, q_near, g).best, None
    except UnreachableError as exc:
        return None, exc


def _chain(solver, poses, gantries, q_prev) -> tuple[list, list, np.ndarray]:
    qs, errs = [], []
    q = np.asarray(q_prev, float)
    for t, g in zip(poses, gantries):
        sol, err = _solve_with_gantry(solver, t, g, q)
        qs.append(sol)
        errs.append(err)
        if sol is not None:
            q = sol
    return qs, errs, q


def _blocks(prog: "NeutralProgram") -> list[tuple[str | None, list[str]]]:
    """The program's point names in order of first use, grouped: (seam id, names) for a
    seam's points, (None, names) for the points between seams."""
    out: list[tuple[str | None, list[str]]] = []
    seen: set[str] = set()
    for st in prog.steps:
        for name in (st.via, st.point):
            if name is None or name in seen:
                continue
            seen.add(name)
            if out and out[-1][0] == st.seam:
                out[-1][1].append(name)
            else:
                out.append((st.seam, [name]))
    return out


def touch_azimuths(prog: "NeutralProgram", rot_root) -> dict[str, list[float]]:
    """Per seam: azimuths (deg) in the gantry's root frame of its horizontal touch-sensing
    directions (the web normals; ``rot_root`` (3, 3) turns {W} directions into the root
    frame)."""
    out: dict[str, list[float]] = {}
    for st in prog.steps:
        if st.kind != "touch" or st.direction is None or st.seam is None:
            continue
        d = np.asarray(rot_root, float) @ np.asarray(st.direction, float)
        if np.hypot(d[0], d[1]) >= HORIZONTAL_TOUCH * np.linalg.norm(d):
            out.setdefault(st.seam, []).append(float(np.degrees(np.arctan2(d[1], d[0]))))
    return out


def aligned_heading_deg(heading_deg: float, azimuth_deg: float, r_range: tuple[float, float]) -> float | None:
    """The heading of the form ``azimuth + k·90°`` nearest ``heading_deg`` inside
    ``r_range`` (deg), or None: the arm's X or Y axis then lies along the search direction."""
    ks = np.arange(-12, 13)
    cands = azimuth_deg + 90.0 * ks
    cands = cands[(cands >= r_range[0]) & (cands <= r_range[1])]
    if len(cands) == 0:
        return None
    return float(cands[np.argmin(np.abs(cands - heading_deg))])


def _seam_modes(rule, roots: list[np.ndarray], weld: list[np.ndarray], previous_deg: float,
                azimuths: list[float] | None = None) -> list[tuple[str, np.ndarray]]:
    """The gantry values (K, 4) of a seam's K points in each mode, in order of preference.
    With touch ``azimuths``, the hold and track modes are first tried at the heading
    aligned with the first of them (:func:`aligned_heading_deg`)."""
    p = np.array([r[:3, 3] for r in weld])
    mid = 0.5 * (p.min(axis=0) + p.max(axis=0))
    pos = np.array([r[:3, 3] for r in roots])
    heading = rule.heading_deg(np.array([r[:3, 2] for r in weld]), previous_deg)
    headings = [heading]
    if azimuths:
        aligned = aligned_heading_deg(heading, azimuths[0], rule.r_deg)
        if aligned is not None and abs(aligned - heading) > 1e-9:
            headings.insert(0, aligned)
    out: list[tuple[str, np.ndarray]] = []
    for h in headings:
        out += [("hold", np.repeat(rule.station(mid, h), len(roots), axis=0)), ("track", rule.station(pos, h))]
    out.append(("rule", rule.station(pos, rule.headings_for_poses(np.array(roots), previous_deg))))
    for d in TURNED_DEG:  # the arm beside or behind the seam, when the station rule's side fails
        h = _wrapped_deg(headings[0] + d, headings[0], rule.r_deg)
        if h is not None:
            out.append(("hold", np.repeat(rule.station(mid, h), len(roots), axis=0)))
    return out


def _wrapped_deg(angle_deg: float, near_deg: float, r_range: tuple[float, float]) -> float | None:
    """``angle_deg + k·360°`` inside ``r_range`` nearest ``near_deg``, or None."""
    cands = angle_deg + 360.0 * np.arange(-3, 4)
    cands = cands[(cands >= r_range[0] - 1e-9) & (cands <= r_range[1] + 1e-9)]
    return None if len(cands) == 0 else float(cands[np.argmin(np.abs(cands - near_deg))])


def gantry_solutions(prog: "NeutralProgram", solver: "RobotSolver", align_touch: bool = True
                     ) -> dict[str, PointSolution]:
    """Gantry values and IK of every point of ``prog`` for a gantry robot (module docstring).

    Seams are solved first, in program order (each seam's first point nearest the
    previous seam's last configuration), then the via points between them.

    Parameters
    ----------
    prog : the robot's neutral program (points in {W}, mm and degrees).
    solver : the robot's :class:`~olp_core.kinematics.solver.RobotSolver`; its ``gantry``
        (:class:`~olp_core.kinematics.gantry.GantryRule`) must not be None.
    align_touch : turn the heading of a seam with touch sensing so that its horizontal
        search direction lies along an axis of the arm's frame (module docstring).

    Returns
    -------
    dict of point name → :class:`PointSolution`.
    """
    rule = solver.gantry
    if rule is None:
        raise ValueError("gantry_solutions needs a gantry robot's solver")
    out: dict[str, PointSolution] = {}
    blocks = _blocks(prog)
    q_prev = solver.home()
    azimuths = touch_azimuths(prog, solver.base_world[:3, :3]) if align_touch else {}
    for seam, names in blocks:
        if seam is None:
            continue
        poses = [_pose(prog.point(n)) for n in names]
        roots = [solver.base_world @ t for t in poses]
        weld = [r for n, r in zip(names, roots) if prog.point(n).role in WELD_ROLES] or roots
        best = None
        for mode, gs in _seam_modes(rule, roots, weld, float(q_prev[3]), azimuths.get(seam)):
            qs, errs, q_end = _chain(solver, poses, gs, q_prev)
            bad = sum(e is not None for e in errs)
            if best is None or bad < best[0]:
                best = (bad, mode, gs, qs, errs, q_end)
            if bad == 0:
                break
        _, mode, gs, qs, errs, q_prev = best
        for n, g, q, e in zip(names, gs, qs, errs):
            out[n] = PointSolution(np.array(g, float), q, e, mode)
    q_prev = solver.home()
    refs = _via_references(prog)
    for st in prog.steps:
        if st.point is None:
            continue
        if st.point not in out:
            out[st.point] = _via_solution(prog, solver, st.point, _pose(prog.point(st.point)), refs[st.point], out,
                                          q_prev)
        if out[st.point].q is not None:
            q_prev = out[st.point].q
    return out


def _via_references(prog: "NeutralProgram") -> dict[str, list[str]]:
    """Per point between seams: the seam points a via may stand above — the point of the
    last seam step before its first use and of the first seam step after it."""
    steps = [st for st in prog.steps if st.point is not None]
    refs: dict[str, list[str]] = {}
    for i, st in enumerate(steps):
        if st.seam is not None or st.point in refs:
            continue
        before = next((s.point for s in reversed(steps[:i]) if s.seam is not None), None)
        after = next((s.point for s in steps[i + 1:] if s.seam is not None), None)
        refs[st.point] = [r for r in (before, after) if r is not None]
    return refs


def _via_solution(prog, solver, name: str, t_world, refs: list[str], solved: dict[str, PointSolution],
                  q_prev) -> PointSolution:
    """A via point: above a reference seam point (its gantry raised, its arm pose kept),
    else by the station rule per point."""
    rule = solver.gantry
    vp = prog.point(name).position
    for ref in refs:
        rp = prog.point(ref).position
        sol = solved[ref]
        if max(abs(rp[0] - vp[0]), abs(rp[1] - vp[1])) > ABOVE_TOL_MM:
            continue
        g = sol.gantry.copy()
        g[2] = min(max(g[2] + (vp[2] - rp[2]), rule.z_mm[0]), rule.z_mm[1])
        q, _ = _solve_with_gantry(solver, t_world, g, sol.q if sol.q is not None else q_prev)
        if q is not None:
            return PointSolution(g, q, None, "above")
    root = solver.base_world @ t_world
    g = rule.station(root[:3, 3], rule.headings_for_poses(root[None], float(q_prev[3])))[0]
    q, err = _solve_with_gantry(solver, t_world, g, q_prev)
    return PointSolution(g, q, err, "rule")
