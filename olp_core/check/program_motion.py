"""Simulating a planned :class:`~olp_core.domain.NeutralProgram` on one robot.

The checker runs the programs the writers write (:func:`olp_core.plan.steps.plan_programs`):
home, via points, approach, touch sensing, the weld path, retreat, via points, home.
Each step becomes a move of :class:`~olp_core.motion.planner.MotionPlanner`:

- ``home``: a joint move to the robot's home configuration.
- ``move_joint`` to a via point: a joint move. For a gantry robot the via configuration
  is the configuration of the seam point below it (the previous retreat, or the next
  approach) with the gantry's Z axis raised by the height difference, so the torch
  rises or sinks vertically with the arm pose unchanged; the traverse between the two
  via points is a joint move at the safe height. Where the Z axis cannot rise that far
  (or for a floor robot) the via point is solved by IK, nearest the previous pose.
- ``move_joint`` to an approach point: a joint move to the configuration chosen for the
  whole seam (below).
- ``move_linear`` / ``move_circular``: Cartesian moves at their speeds.
- ``touch`` is simulated as a linear search move at its speed to the **nominal contact
  point** (where the search ray meets the plate through the seam's entry point, whose
  normal is the search direction, i.e. the CAD position of the plate), ``shift`` as the
  relative linear move. A real search stops where the plate really is; the nominal
  contact is what the CAD data predicts.
- ``arc_on``/``arc_off`` switch the arc flag of the following moves.

**One configuration per seam.** Before a seam's first move the simulator chooses, for the
whole seam (approach → touch → weld → retreat):

1. the gantry mode: ``hold`` — the gantry stands still at the seam's station
   (:meth:`~olp_core.kinematics.gantry.GantryRule.seam_station`) and the arm alone welds;
   when the arm cannot follow the seam from there, ``track`` — the gantry follows the TCP at
   the station's fixed heading. Floor robots have one mode.
2. the IK branch and the turns of the wrist joints (J4/J6 ± 360° where the range allows)
   at the approach point: candidates nearest the previous configuration first, each
   tried by planning every Cartesian move of the seam from it; the first whose moves
   all stay inside the joint limits, away from singularities and without branch jumps
   wins. A hole that winds J6 by 360° thus starts at the turn that leaves room for the
   whole circle.

A seam no candidate can weld is reported (``path:<from>-<to>`` with the reason of the
attempt that got farthest) and simulated with joint moves in place of the Cartesian
moves that fail, so the simulation goes on.

Units: mm, mm/s, degrees, % of maximum joint speed; joint values in the controller
convention (deg, mm for the gantry axes).

Plugins reach this module through :mod:`olp_core.simulate` (docs/simulation.md), which
re-exports its public names.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Iterator

import numpy as np

from olp_core.errors import UnreachableError
from olp_core.geometry.rotations import pose_from_xyzwpr

if TYPE_CHECKING:
    from olp_core.domain import NeutralProgram, Seam, SeamPlan, Step
    from olp_core.kinematics.solver import RobotSolver
    from olp_core.motion.planner import MotionPlanner, TrajectoryRecorder

TOUCH_HORIZONTAL = 0.9
"""A touch search is horizontal when its horizontal part is at least this fraction of it."""

CONTACT_KINDS = frozenset({"weld", "touch", "to_start", "from_end"})
"""Motion labels during which the torch tip may touch the plates at the seam (the
collision check's tip allowance): welding, touch sensing, and the last/first millimetres
of the linear moves onto and off the seam."""


def pose_of_point(pt) -> np.ndarray:
    """4×4 pose (mm) in {W} of a :class:`~olp_core.domain.ProgramPoint` or teaching point."""
    return pose_from_xyzwpr(np.array([*pt.position, *pt.rpy_deg], float))


@dataclass
class _Motion:
    """One planned motion of a seam block: the step, the move and its label."""

    label: str
    move: Any
    arc: bool
    names: tuple[str, str]
    step: Any = None
    """The :class:`~olp_core.domain.Step` this motion carries out (None: not one of the program's)."""


@dataclass
class SeamResult:
    """What simulating one seam gave: ``motions`` to record, the chosen ``mode``
    (``hold``/``track``/``floor``/``fallback``), the approach configuration and issues."""

    seam: str
    motions: list[_Motion]
    mode: str
    q_approach: np.ndarray
    issues: list[tuple[str, UnreachableError]] = field(default_factory=list)
    candidates_tried: int = 0
    gantry: dict = field(default_factory=dict)
    """The mode's gantry values: ``{"station": (4,)}`` (hold), ``{"heading_deg": h}``
    (track), ``{}`` (floor)."""
    rule: tuple[float, float] | None = None
    """(standoff, height) mm of the station rule the seam was planned with (gantry robots)."""
    alternative: int = 1
    """Which of :meth:`ProgramSimulator.seam_alternatives` this is (1: the first)."""


def blocks_of_program(program: "NeutralProgram") -> list[tuple[str, Any]]:
    """The program's steps grouped: ``("home", step)``, ``("via", [steps])`` and
    ``("seam", (seam id, [steps]))`` in order."""
    out: list[tuple[str, Any]] = []
    for st in program.steps:
        if st.kind == "home":
            out.append(("home", st))
        elif st.seam is None:
            if out and out[-1][0] == "via":
                out[-1][1].append(st)
            else:
                out.append(("via", [st]))
        else:
            if out and out[-1][0] == "seam" and out[-1][1][0] == st.seam:
                out[-1][1][1].append(st)
            else:
                out.append(("seam", (st.seam, [st])))
    return out


class ProgramSimulator:
    """Turns one robot's neutral program into moves (see the module docstring).

    Parameters
    ----------
    solver : RobotSolver
    planner : MotionPlanner
    seams : dict of seam id → Seam (for the stations and the point names).
    max_candidates : most approach configurations tried per gantry mode.
    """

    def __init__(self, solver: "RobotSolver", planner: "MotionPlanner", seams: dict[str, "Seam"],
                 max_candidates: int = 24, stations_mm: list[tuple[float, float]] | None = None,
                 touch_aligned_heading: bool = False) -> None:
        self.solver = solver
        self.planner = planner
        self.seams = seams
        self.max_candidates = max_candidates
        self.base_rule = solver.gantry
        self.stations_mm = list(stations_mm) if stations_mm else []
        self.touch_aligned_heading = touch_aligned_heading
        """Gantry robots: a seam with a horizontal touch search is first tried at the headings
        that put the search along an axis of the arm's frame (see ``MotionSettings.gantry_touch_aligned``)."""

    # ------------------------------------------------------------------ seam planning
    def station_rules(self) -> list:
        """The gantry station rules (:class:`~olp_core.kinematics.gantry.GantryRule`) tried
        per seam, in order: each (standoff, height) of ``stations_mm`` (the mount high above
        and close behind the seam first: the elbow stays high above the plates), then the
        solver's own rule. Empty for a floor robot."""
        from dataclasses import replace

        if self.base_rule is None:
            return []
        rules = [replace(self.base_rule, standoff_mm=float(a), height_mm=float(b)) for a, b in self.stations_mm]
        if not any(r == self.base_rule for r in rules):
            rules.append(self.base_rule)
        return rules

    _rules = station_rules  # the former private name

    def station_rule_of(self, point, q_approach) -> Any:
        """The station rule a seam plan used: the first of :meth:`station_rules` whose
        gantry values, tracking at ``q_approach``'s heading, put the gantry at
        ``q_approach[:4]`` for the TCP at ``point`` (a teaching point: ``position`` mm,
        ``rpy_deg``). The solver's own rule when none matches (or for a floor robot:
        None). The solver's rule is unchanged afterwards."""
        s = self.solver
        if self.base_rule is None:
            return None
        q = np.asarray(q_approach, float)
        t = pose_of_point(point)[None]
        heading = float(q[3])
        try:
            for rule in self.station_rules():
                s.gantry = rule
                ups = s.gantry_values(t, heading, heading_deg=heading)[0]
                if np.allclose(ups, q[:4], atol=1e-6):
                    return rule
        finally:
            s.gantry = self.base_rule
        return self.base_rule

    def _station_modes(self, seam_id: str, steps: list["Step"], program, q_ref) -> list[tuple[str, dict]]:
        s = self.solver
        if s.gantry is None:
            return [("floor", {})]
        pts = [program.point(st.point) for st in steps if st.kind in ("move_linear", "move_circular") and
               program.point(st.point).role in ("start", "mid", "end", "via")]
        poses = np.array([pose_of_point(p) for p in pts]) if pts else np.array(
            [pose_of_point(program.point(steps[0].point))])
        root = s.base_world @ poses
        station = s.gantry.seam_station(root[:, :3, 3], root[:, :3, 2], float(q_ref[3]))
        modes = [("hold", {"station": station}), ("track", {"heading_deg": float(station[3])})]
        aligned = self._touch_aligned_heading(steps, float(station[3])) if self.touch_aligned_heading else None
        if aligned is None:
            return modes
        p = root[:, :3, 3]
        at = s.gantry.station(0.5 * (p.min(axis=0) + p.max(axis=0)), aligned)[0]
        return [("hold", {"station": at}), ("track", {"heading_deg": float(at[3])}), *modes]

    def _touch_aligned_heading(self, steps: list["Step"], heading_deg: float) -> float | None:
        """The heading ``azimuth + k·90°`` nearest ``heading_deg`` inside the gantry's
        rotation range, for the azimuth (in the gantry's root frame) of the seam's first
        horizontal touch search (horizontal part ≥ 90 % of it): the arm's X or Y axis then
        lies along the search. None when the seam has none, or the rule's heading is that
        already (within 1e-6°)."""
        s = self.solver
        rot = s.base_world[:3, :3]
        for st in steps:
            if st.kind != "touch" or st.direction is None:
                continue
            d = rot @ np.asarray(st.direction, float)
            if np.hypot(d[0], d[1]) < TOUCH_HORIZONTAL * np.linalg.norm(d):
                continue
            az = float(np.degrees(np.arctan2(d[1], d[0])))
            cands = az + 90.0 * np.arange(-12, 13)
            lo, hi = s.gantry.r_deg
            cands = cands[(cands >= lo - 1e-9) & (cands <= hi + 1e-9)]
            if len(cands) == 0:
                return None
            best = float(cands[np.argmin(np.abs(cands - heading_deg))])
            return None if abs(best - heading_deg) <= 1e-6 else best
        return None

    def _approach_candidates(self, t_app: np.ndarray, gantry: dict, q_ref: np.ndarray) -> np.ndarray:
        """Configurations (m, n) reaching the approach pose with the mode's gantry values,
        inside the limits and away from singularities, nearest ``q_ref`` first."""
        from olp_core.kinematics.ik import nearness_key

        s = self.solver
        ups = s.gantry_values(t_app[None], float(q_ref[3]), **gantry) if s.gantry is not None else None
        if s.ik.analytic is None:
            try:
                return s.solve(t_app, q_ref).q[: self.max_candidates]
            except UnreachableError:
                return np.zeros((0, s.n))
        cand, status = s.ik.candidates_batch(s.base_world @ t_app[None], ups)
        c = cand[0][(status[0] == 0) & s.within_limits(cand[0])]
        if len(c) == 0:
            return c
        ref = q_ref if ups is None else np.concatenate([ups[0], q_ref[4:]])
        c = c[np.argsort(nearness_key(c, ref, s.kin.vmax), kind="stable")]
        sig = np.array([s.kin.singularity_measure(x) for x in c[: self.max_candidates]])
        return c[: self.max_candidates][sig >= s.ik.singular_below]

    def _seam_motions(self, seam_id: str, steps: list["Step"], program, q0: np.ndarray, gantry: dict
                      ) -> tuple[list[_Motion], int, UnreachableError | None]:
        """Plan the seam's Cartesian moves from the approach configuration ``q0``;
        returns the motions, how many moves succeeded and the first error."""
        pl = self.planner
        hold = "station" in gantry
        heading = gantry.get("heading_deg")
        names = _PointNames(self.seams.get(seam_id))
        out: list[_Motion] = []
        q = q0
        arc = False
        entry = _entry_pose(steps, program)
        cur_name = names.of(program.point(steps[0].point))
        pose_now = pose_of_point(program.point(steps[0].point))
        k_arc_off = max([i for i, st in enumerate(steps) if st.kind == "arc_off"], default=len(steps))
        done = 0
        for i, st in enumerate(steps[1:], start=1):
            try:
                if st.kind == "arc_on":
                    arc = True
                    continue
                if st.kind == "arc_off":
                    arc = False
                    continue
                if st.kind in ("move_linear", "move_circular"):
                    p = program.point(st.point)
                    target = pose_of_point(p)
                    nm = names.of(p)
                    if st.kind == "move_circular":
                        mv = pl.circular(q, pose_of_point(program.point(st.via)), target, st.speed_mm_s,
                                         hold_gantry=hold, heading_deg=heading)
                    else:
                        mv = pl.linear(q, target, st.speed_mm_s, hold_gantry=hold, heading_deg=heading)
                    if arc:
                        label = "weld"
                    elif p.role == "start":
                        label = "to_start"
                    elif i > k_arc_off:
                        label = "from_end"
                    else:
                        label = "approach"
                elif st.kind == "touch":
                    d = np.asarray(st.direction, float)
                    dist = float(np.dot(entry[:3, 3] - pose_now[:3, 3], d))
                    dist = min(max(dist, 0.0), float(st.distance_mm or dist))
                    target = pose_now.copy()
                    target[:3, 3] = pose_now[:3, 3] + dist * d
                    nm = "touch"
                    mv = pl.linear(q, target, st.speed_mm_s, hold_gantry=hold, heading_deg=heading)
                    label = "touch"
                elif st.kind == "shift":
                    target = pose_now.copy()
                    target[:3, 3] = pose_now[:3, 3] + np.asarray(st.offset_mm, float)
                    nm = "touch"
                    mv = pl.linear(q, target, st.speed_mm_s, hold_gantry=hold, heading_deg=heading)
                    label = "touch"
                else:  # a joint move inside a seam block (not produced by the planner)
                    p = program.point(st.point)
                    target, nm = pose_of_point(p), names.of(p)
                    qs, errs = self.solver.solve_chain(target[None], q, **gantry)
                    if errs[0] is not None:
                        raise errs[0]
                    mv = pl.joint(q, qs[0], st.speed_pct or 100.0)
                    label = "travel"
            except UnreachableError as e:
                e.names = (cur_name, nm)  # type: ignore[attr-defined]
                return out, done, e
            out.append(_Motion(label, mv, arc, (cur_name, nm), st))
            q = mv.q_end
            pose_now, cur_name = target, nm
            done += 1
        return out, done, None

    def plan_seam(self, seam_id: str, steps: list["Step"], program, q_ref: np.ndarray,
                  choice: "SeamPlan | SeamResult | None" = None, alternative: int = 1) -> SeamResult:
        """Choose the gantry mode and the approach configuration for one seam block
        (``steps[0]`` is the ``move_joint`` to the approach) and plan its moves.

        The choice is the ``alternative``-th (1: the first) of :meth:`seam_alternatives`;
        when there are fewer, the seam is reported as no candidate could weld it.

        With ``choice`` (a :class:`~olp_core.domain.SeamPlan` of the plan stage) of mode
        ``hold``/``track``/``floor`` nothing is chosen: the seam's moves are planned from
        the chosen station rule, gantry values and approach configuration; when they fail
        the seam is reported as no candidate could weld it (a plan that does not verify).
        A :class:`SeamResult` (the planner's own simulation of the choice) is taken as it is."""
        if isinstance(choice, SeamResult):
            return choice
        if choice is not None and choice.mode in ("hold", "track", "floor"):
            return self._replay(seam_id, steps, program, q_ref, choice)
        state: dict = {}
        for k, res in enumerate(self.seam_alternatives(seam_id, steps, program, q_ref, state=state), start=1):
            if k >= alternative:
                return res
        return self._fallback(seam_id, steps, program, q_ref, state.get("best"), state.get("tried", 0))

    def seam_alternatives(self, seam_id: str, steps: list["Step"], program, q_ref: np.ndarray, *,
                          state: dict | None = None) -> Iterator[SeamResult]:
        """Every way to weld one seam block from one configuration, in the controller's
        order: per station rule (:meth:`station_rules`), ``hold`` before ``track``, the
        approach configurations nearest ``q_ref`` first (at most ``max_candidates`` per
        mode); each a :class:`SeamResult` whose moves all stay inside the joint limits,
        away from singularities and without branch jumps, numbered by
        ``SeamResult.alternative`` (1, 2, …). ``state`` receives ``best`` (the attempt that
        got farthest) and ``tried`` for :meth:`plan_seam`'s report of a seam none welds."""
        app = program.point(steps[0].point)
        t_app = pose_of_point(app)
        st = state if state is not None else {}
        st.setdefault("best", None)
        st.setdefault("tried", 0)
        names = _PointNames(self.seams.get(seam_id))
        pts = [program.point(x.point) for x in steps if x.point is not None]
        poses = np.array([pose_of_point(p) for p in pts])
        rules = self.station_rules() if self.solver.gantry is not None else [None]
        k = 0
        for rule in rules:
            try:
                if rule is not None:
                    self.solver.gantry = rule
                modes = self._station_modes(seam_id, steps, program, q_ref)
            finally:
                if self.base_rule is not None:
                    self.solver.gantry = self.base_rule
            for mode, gantry in modes:
                it = self._mode_results(seam_id, steps, program, q_ref, t_app, mode, gantry, pts, poses, names, st,
                                        rule)
                for res in it:
                    k += 1
                    res.alternative = k
                    yield res

    def _replay(self, seam_id, steps, program, q_ref, choice: "SeamPlan") -> SeamResult:
        """The seam's moves from the plan's choice (see :meth:`plan_seam`)."""
        from dataclasses import replace

        gantry: dict = {}
        if choice.station is not None:
            st = choice.station
            gantry = {"station": np.array([st.x_mm, st.y_mm, st.z_mm, st.heading_deg], float)}
        elif choice.heading_deg is not None:
            gantry = {"heading_deg": float(choice.heading_deg)}
        q0 = np.asarray(choice.approach_joints, float)
        try:
            if choice.rule is not None and self.base_rule is not None:
                self.solver.gantry = replace(self.base_rule, standoff_mm=choice.rule.standoff_mm,
                                             height_mm=choice.rule.height_mm)
            motions, done, err = self._seam_motions(seam_id, steps, program, q0, gantry)
        finally:
            if self.base_rule is not None:
                self.solver.gantry = self.base_rule
        if err is None:
            return SeamResult(seam_id, motions, choice.mode, q0)
        return self._fallback(seam_id, steps, program, q_ref, (done, err, choice.mode, q0), 0)

    def _mode_results(self, seam_id, steps, program, q_ref, t_app, mode, gantry, pts, poses, names, st, rule
                      ) -> Iterator[SeamResult]:
        """One gantry mode under station ``rule``: every point solvable, then each approach
        candidate that welds the whole seam (``st`` keeps the best failure and the count)."""
        def on_rule():
            if rule is not None:
                self.solver.gantry = rule

        def off_rule():
            if self.base_rule is not None:
                self.solver.gantry = self.base_rule

        try:
            on_rule()
            # every teaching point must have a solution with this gantry mode at all
            _, errs = self.solver.solve_chain(poses, q_ref, **gantry)
            bad = [i for i, e in enumerate(errs) if e is not None]
            if bad:
                if st["best"] is None:
                    e = errs[bad[0]]
                    e.names = (names.of(pts[max(0, bad[0] - 1)]), names.of(pts[bad[0]]))  # type: ignore[attr-defined]
                    st["best"] = (-1, e, mode, q_ref)
                return
            cands = self._approach_candidates(t_app, gantry, q_ref)
        finally:
            off_rule()
        for q0 in cands:
            st["tried"] += 1
            try:
                on_rule()
                motions, done, err = self._seam_motions(seam_id, steps, program, q0, gantry)
                g = self.solver.gantry
            finally:
                off_rule()
            if err is None:
                rule_mm = None if g is None else (float(g.standoff_mm), float(g.height_mm))
                yield SeamResult(seam_id, motions, mode, q0, candidates_tried=st["tried"], gantry=dict(gantry),
                                 rule=rule_mm)
                continue
            best = st["best"]
            if best is None or done > best[0]:
                st["best"] = (done, err, mode, q0)

    def _fallback(self, seam_id, steps, program, q_ref, best, tried) -> SeamResult:
        """No candidate welds the whole seam: report, then simulate with the station
        rule per point and joint moves where a Cartesian move fails."""
        s, pl = self.solver, self.planner
        issues: list[tuple[str, UnreachableError]] = []
        names = _PointNames(self.seams.get(seam_id))
        app = program.point(steps[0].point)
        if best is None:
            try:
                sol = s.solve(pose_of_point(app), q_ref)
                q_app = sol.best
            except UnreachableError as e:
                return SeamResult(seam_id, [], "unreachable", q_ref, [(names.of(app), e)], tried)
            issues.append((f"path:{names.of(app)}-{names.of(app)}",
                           UnreachableError("no configuration at the approach point can start the seam", "singular")))
        else:
            done, err, mode, q_app = best
            a, b = getattr(err, "names", ("?", "?"))
            issues.append((f"path:{a}-{b}", err))
            if done < 0:  # no mode reached every point: start from the station rule's solution
                try:
                    q_app = s.solve(pose_of_point(app), q_ref).best
                except UnreachableError as e:
                    return SeamResult(seam_id, [], "unreachable", q_ref, [(names.of(app), e)], tried)
        motions: list[_Motion] = []
        q = q_app
        arc = False
        cur = names.of(app)
        pose_now = pose_of_point(app)
        entry = _entry_pose(steps, program)
        for st in steps[1:]:
            if st.kind in ("arc_on", "arc_off"):
                arc = st.kind == "arc_on"
                continue
            if st.kind in ("touch", "shift"):
                continue  # not simulated for a seam that cannot be welded anyway
            p = program.point(st.point)
            target, nm = pose_of_point(p), names.of(p)
            try:
                mv = (pl.circular(q, pose_of_point(program.point(st.via)), target, st.speed_mm_s)
                      if st.kind == "move_circular" else pl.linear(q, target, st.speed_mm_s or 100.0))
            except UnreachableError:
                qs, errs = s.solve_chain(target[None], q)
                if errs[0] is not None:
                    continue
                mv = pl.joint(q, qs[0], 100.0)
            motions.append(_Motion("weld" if arc else "approach", mv, arc, (cur, nm), st))
            q, cur, pose_now = mv.q_end, nm, target
        del entry, pose_now
        return SeamResult(seam_id, motions, "fallback", q_app, issues, tried)

    # ------------------------------------------------------------------ vias
    def via_configuration(self, point, q_below: np.ndarray, q_prev: np.ndarray) -> np.ndarray | None:
        """The configuration of a via point above the seam point reached at ``q_below``:
        the gantry's Z raised by the height difference (arm pose unchanged), or IK
        nearest ``q_prev`` when that is beyond the Z range / for floor robots; None
        when unreachable."""
        s = self.solver
        t = pose_of_point(point)
        if s.gantry is not None:
            tcp = s.tcp_world(q_below)
            dz = float(t[2, 3] - tcp[2, 3])
            q = np.asarray(q_below, float).copy()
            q[2] += dz
            if (s.within_limits(q) and np.allclose(s.tcp_world(q)[:3, 3], t[:3, 3], atol=0.5)
                    and np.allclose(s.tcp_world(q)[:3, :3], t[:3, :3], atol=1e-3)):
                return q
        try:
            return s.solve(t, q_prev).best
        except UnreachableError:
            return None


class _PointNames:
    """Names of a seam's teaching points as issues use them (approach, start, mid1,
    via1, end, retreat), looked up by position and orientation (0.1 mm / 0.1°)."""

    def __init__(self, seam: "Seam | None") -> None:
        self.by_key: dict[tuple, str] = {}
        if seam is None:
            return
        counts: dict[str, int] = {}
        for tp in seam.points:
            if tp.role in ("start", "end"):
                name = tp.role
            else:
                counts[tp.role] = counts.get(tp.role, 0) + 1
                name = f"{tp.role}{counts[tp.role]}"
            self.by_key.setdefault(_key(tp), name)
        self.by_key.setdefault(_key(seam.approach), "approach")
        self.by_key.setdefault(_key(seam.retreat), "retreat")

    def of(self, pt) -> str:
        return self.by_key.get(_key(pt), pt.role if pt.role != "approach" else "touch_start")


def _key(pt) -> tuple:
    return (tuple(round(float(x), 1) + 0.0 for x in pt.position), tuple(round(float(x), 1) + 0.0 for x in pt.rpy_deg))


def _entry_pose(steps, program) -> np.ndarray:
    """Pose of the seam's first weld point (the target of the move to ``start``)."""
    for st in steps:
        if st.kind == "move_linear" and program.point(st.point).role == "start":
            return pose_of_point(program.point(st.point))
    return pose_of_point(program.point(steps[0].point))


def record_program(sim: ProgramSimulator, program: "NeutralProgram", home: np.ndarray,
                   recorder: "TrajectoryRecorder", choices: "dict[str, SeamPlan] | None" = None,
                   on_seam: "Callable[[int, int], None] | None" = None, *, q0: np.ndarray | None = None,
                   after_seam: bool = False, first_line: int = 0) -> dict[str, Any]:
    """Simulate ``program`` from ``home`` into ``recorder``; with ``choices`` (seam id →
    the plan's :class:`~olp_core.domain.SeamPlan`) each seam is carried out as planned
    (:meth:`ProgramSimulator.plan_seam`) instead of chosen again. ``on_seam(done, total)``
    is called before the first seam and after each.

    A part of a program (the planner simulates one seam visit at a time) continues a
    recording: ``q0`` is the configuration the robot is in (default ``home``),
    ``after_seam`` says it has just left a seam (the first via point is then above that
    seam's retreat) and ``first_line`` is the number of the last line recorded so far.

    Returns ``{"labels": {line: (seam, label)}, "seams": [SeamResult], "contact_lines":
    set of lines where the tip allowance holds, "weld_s": float, "slowdowns": [...],
    "moves": {line: move}, "q": the final configuration, "step_q": {i: the configuration
    at the end of ``program.steps[i]``}, "circle_via_q": {i: the configuration where the
    circular move ``program.steps[i]`` passes its via point}}``. A step the simulation
    does not carry out (a seam no configuration reaches, a via point without one, the
    touch searches of a seam that cannot be welded) is not in ``step_q``.
    """
    pl = sim.planner
    labels: dict[int, tuple[str | None, str]] = {}
    moves: dict[int, Any] = {}
    contact: set[int] = set()
    results: list[SeamResult] = []
    slowdowns: list[dict] = []
    weld_s = 0.0
    line = first_line
    q = np.asarray(home if q0 is None else q0, float)
    index = {id(st): i for i, st in enumerate(program.steps)}
    step_q: dict[int, np.ndarray] = {}
    circle_via_q: dict[int, np.ndarray] = {}

    def add(move, label: str, seam: str | None, arc: bool = False, step=None) -> None:
        nonlocal line, q
        line += 1
        labels[line] = (seam, label)
        moves[line] = move
        if label in CONTACT_KINDS:
            contact.add(line)
        recorder.add(move, arc_on=arc, line=line, seam=seam)
        q = move.q_end
        i = index.get(id(step)) if step is not None else None
        if i is not None and i not in step_q:
            step_q[i] = np.array(move.q_end, float)
            if getattr(move, "kind", None) == "circular":
                circle_via_q[i] = _q_at_s(move, move.s_via)

    blocks = blocks_of_program(program)
    total = sum(1 for kind, _ in blocks if kind == "seam")
    report = on_seam or (lambda done, n: None)
    report(0, total)
    prev_seam_end: np.ndarray | None = q if after_seam else None
    for bi, (kind, val) in enumerate(blocks):
        if kind == "home":
            add(pl.joint(q, home, val.speed_pct or 100.0), "home", None, step=val)
            prev_seam_end = None
            continue
        if kind == "via":
            nxt = blocks[bi + 1] if bi + 1 < len(blocks) else None
            plan = None
            if nxt is not None and nxt[0] == "seam":
                sid, steps = nxt[1]
                plan = sim.plan_seam(sid, steps, program, q, (choices or {}).get(sid))
                results.append(plan)
                report(len(results), total)
                nxt_steps = steps
            for vi, st in enumerate(val):
                pt = program.point(st.point)
                above_prev = prev_seam_end is not None and vi == 0
                if not above_prev and plan is not None and plan.mode == "unreachable":
                    continue
                if above_prev:
                    qv = sim.via_configuration(pt, q, q)
                elif plan is not None:
                    qv = sim.via_configuration(pt, plan.q_approach, q)
                else:
                    qv = sim.via_configuration(pt, q, q)
                if qv is None:
                    continue
                add(pl.joint(q, qv, st.speed_pct or 100.0), "via", None, step=st)
            if plan is not None and plan.mode == "unreachable":
                blocks[bi + 1] = ("done", None)
            elif plan is not None:
                val_plan = plan
                sid = val_plan.seam
                add(pl.joint(q, val_plan.q_approach, nxt_steps[0].speed_pct or 100.0), "travel", sid,
                    step=nxt_steps[0])
                for m in val_plan.motions:
                    add(m.move, m.label, sid, m.arc, step=m.step)
                    if m.arc:
                        weld_s += m.move.duration_s
                    sd = float(getattr(m.move, "slowdown", 1.0))
                    if sd > 1.0 + 1e-9:
                        slowdowns.append({"seam": sid, "motion": f"{m.names[0]}-{m.names[1]}",
                                          "factor": round(sd, 4)})
                prev_seam_end = q
                blocks[bi + 1] = ("done", None)
            continue
        if kind == "seam":  # a seam without via points before it (not produced by the planner)
            sid, steps = val
            plan = sim.plan_seam(sid, steps, program, q, (choices or {}).get(sid))
            results.append(plan)
            report(len(results), total)
            add(pl.joint(q, plan.q_approach, steps[0].speed_pct or 100.0), "travel", sid, step=steps[0])
            for m in plan.motions:
                add(m.move, m.label, sid, m.arc, step=m.step)
                if m.arc:
                    weld_s += m.move.duration_s
            prev_seam_end = q
    return {"labels": labels, "seams": results, "contact_lines": contact, "weld_s": weld_s,
            "slowdowns": slowdowns, "moves": moves, "q": q, "step_q": step_q, "circle_via_q": circle_via_q}


def _q_at_s(move, s: float) -> np.ndarray:
    """The configuration of a Cartesian move at path parameter ``s`` (its IK grid interpolated,
    as the move's samples are)."""
    grid, qs = np.asarray(move.s_grid, float), np.asarray(move.q_grid, float)
    return np.array([np.interp(float(s), grid, qs[:, j]) for j in range(qs.shape[1])])


def tcp_poses_of_samples(traj, moves: dict[int, Any], interpolation_s: float = 0.005,
                         first_sample: int = 0) -> np.ndarray:
    """TCP poses (K, 4, 4) in {W}, mm, of a recorded trajectory's samples that belong to
    Cartesian moves (from each move's own path: no FK), NaN elsewhere.

    ``moves`` maps program line → the move recorded on it; sample k holds the setpoint of
    tick ``floor(k·dt / 5 ms)`` (:class:`~olp_core.motion.planner.TrajectoryRecorder`);
    ``first_sample`` is the number of ``traj``'s first sample in the whole recording
    (``traj`` a part of it)."""
    k = len(traj.positions)
    out = np.full((k, 4, 4), np.nan)
    line = np.asarray(traj.line, int)
    t0 = {int(seg.line): float(seg.t0_s) for seg in traj.segments}
    ticks = np.floor((np.arange(k) + first_sample) * traj.dt_s / interpolation_s + 1e-9) * interpolation_s
    for ln, mv in moves.items():
        if not hasattr(mv, "poses_at_s") or ln not in t0:
            continue
        idx = np.nonzero(line == ln)[0]
        if len(idx) == 0:
            continue
        local = np.clip(ticks[idx] - t0[ln], 0.0, mv.duration_s)
        out[idx] = mv.poses_at_s(mv.s_at(local)) if mv.duration_s > 0 else mv.poses_at_s(np.ones(len(idx)))
    return out


def without_final_home(program: "NeutralProgram") -> "NeutralProgram":
    """``program`` without its closing travel (the trailing via and home moves)."""
    steps = list(program.steps)
    while steps and steps[-1].kind in ("home", "move_joint") and steps[-1].seam is None:
        steps.pop()
    return program.model_copy(update={"steps": steps})
