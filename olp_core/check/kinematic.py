"""The ``kinematic`` checker: reachability of every teaching point, the simulated motion,
cycle time and joint travel per robot, and (when available) collisions.

Per robot of ``ctx.cell`` and its seams in ``ctx.state.sequence`` (in order; without a
sequence, the seams of ``ctx.state.seams`` by zone, in file order):

1. **Points**: approach, the weld points, retreat. A ``reversed`` visit welds from the
   end: its points run backwards and the seam's ``retreat`` point (at the end) becomes
   the approach, the ``approach`` point the retreat (issues name the points as the seam
   does). Each point's IK branch is the one
   nearest the previous point's. An unreachable point becomes a
   :class:`~olp_core.stages.PointIssue` (seam id, point ``approach``/``start``/``mid1``/
   ``end``/``retreat``, reason ``out_of_reach``/``joint_limit``/``singular``, detail);
   its seam is not simulated.
2. **Motion** of each fully reachable seam: a joint move (``travel_speed_pct``) to the
   approach point, a linear move to the start (``approach_speed_mm_s``), arc on, linear
   moves (circular through ``mid`` points) along the seam at the weld speed
   (``seam.conditions.speed_mm_s`` or ``weld_speed_mm_s``), arc off, a linear move to the
   retreat point; finally a joint move home. A Cartesian move that cannot be followed
   (a singularity or a limit on the way) is reported with point ``path:<from>-<to>``
   and replaced by a joint move, so the simulation goes on.
3. **Trajectory**: the 5 ms interpolation sampled every 16 ms, URDF convention, written
   to ``check/<robot>.trajectory.json`` (or ``.npz`` when long; see
   :mod:`olp_core.motion.io`) and listed in ``CheckReport.files``. ``line`` numbers the
   motions (1, 2, …); ``segments`` says which seam and kind each is.
4. **Collisions** (option ``collision``): :func:`olp_core.collision.collision_issues` on
   each trajectory and :func:`olp_core.collision.robot_robot_issues` between robots,
   via :meth:`KinematicChecker.collision_issues`.

``cycle_time_s`` is the simulated program time; ``joint_travel_deg`` the summed |Δq| of
the revolute joints (controller convention) along the samples; ``extra`` has the gantry
travel (mm), weld time, slow-downs and the smallest singularity measure met.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

from pydantic import Field

from olp_core.stages import Checker, CheckReport, Options, PointIssue, RobotCheck

if TYPE_CHECKING:
    from olp_core.context import StageContext


class KinematicChecker(Checker):
    """Reachability (IK), simulated motion with cycle time and joint travel, collisions."""

    class Options(Options):
        weld_speed_mm_s: float = Field(6.0, gt=0, description="weld speed when a seam has no conditions, mm/s")
        approach_speed_mm_s: float = Field(100.0, gt=0, description="approach/retreat linear speed, mm/s")
        travel_speed_pct: float = Field(100.0, gt=0, le=100, description="joint moves between seams, % of max")
        accel_mm_s2: float = Field(2000.0, gt=0, description="TCP acceleration of linear moves, mm/s²")
        path_step_mm: float = Field(1.0, gt=0, description="IK grid spacing along linear/circular moves, mm")
        singular_below: float = Field(0.01, ge=0, description="singularity measure threshold (docs/robots.md)")
        gantry_standoff_mm: float = Field(1000.0, description="gantry station: mount behind the TCP, mm")
        gantry_height_mm: float = Field(1500.0, description="gantry station: mount above the TCP, mm")
        home_at_end: bool = True
        trajectory: Literal["auto", "json", "npz", "none"] = "auto"
        collision: bool = Field(True, description="check collisions when olp_core.collision is available")
        collision_every: int = Field(8, ge=1, description="check every n-th 16 ms sample for collisions")

    def check(self, ctx: "StageContext") -> CheckReport:
        o = self.options
        seams = ctx.state.seams
        if seams is None:
            from olp_core.errors import UserInputError

            raise UserInputError("the kinematic checker needs classified seams (run the classify stage first)")
        by_id = seams.by_id()
        visits = self._visits(ctx, seams)
        report = CheckReport(checker="kinematic", robots=[])
        sampled: dict[str, Any] = {}
        labels: dict[str, dict[int, tuple[str | None, str]]] = {}
        for mount in ctx.cell.robots:
            rc, traj, lab = self._check_robot(ctx, mount, visits.get(mount.name, []), by_id)
            report.robots.append(rc)
            if traj is not None:
                sampled[mount.name] = traj
                labels[mount.name] = lab
                if o.trajectory != "none":
                    from olp_core.motion.io import write_trajectory
                    from olp_core.naming import safe_filename

                    stem = ctx.output_path("check", safe_filename(mount.name))
                    path = write_trajectory(traj, stem, o.trajectory)
                    report.files.append(ctx.relative(path))
                    rc.extra["trajectory"] = ctx.relative(path)
        if o.collision and sampled:
            found = self.collision_issues(ctx, sampled, labels)
            if found is None:
                report.extra["collision"] = "not checked: olp_core.collision is not available"
            else:
                for rc in report.robots:
                    rc.collisions.extend(found.get(rc.robot, []))
                report.extra["collision"] = f"checked every {o.collision_every} samples"
        return report

    # ------------------------------------------------------------------ collision hook
    def collision_issues(self, ctx: "StageContext", trajectories: dict[str, Any],
                         labels: dict[str, dict[int, tuple[str | None, str]]]) -> dict[str, list[PointIssue]] | None:
        """Collisions along the simulated trajectories, per robot; None when the
        collision package is missing. ``trajectories`` maps robot name →
        :class:`~olp_core.motion.io.SampledTrajectory` (duck-types
        :class:`~olp_core.motion.trajectory.Trajectory`: robot, joint_names, positions
        (K, n) URDF deg/mm, arc_on, line, dt_s); ``labels`` robot → line → (seam, motion)."""
        try:
            from olp_core.collision import CollisionWorld, collision_issues, robot_robot_issues
        except ImportError:
            return None
        world = CollisionWorld.from_context(ctx)
        every = self.options.collision_every
        out: dict[str, list[PointIssue]] = {}
        for name, traj in trajectories.items():
            lab = labels.get(name, {})
            out[name] = collision_issues(world, traj, every, labels=lambda line, _l=lab: _l.get(line, (None, "home")))
        if len(trajectories) > 1:
            rr = robot_robot_issues(world, trajectories, every,
                                    labels={n: (lambda line, _l=labels.get(n, {}): _l.get(line, (None, "home")))
                                            for n in trajectories})
            first = sorted(trajectories)[0]
            out.setdefault(first, []).extend(rr)
        return out

    # ------------------------------------------------------------------ helpers
    def _visits(self, ctx: "StageContext", seams) -> dict[str, list]:
        from olp_core.domain import SeamVisit

        seq = ctx.state.sequence
        if seq is not None:
            return {r.robot: list(r.visits) for r in seq.robots}
        from olp_core.sequencing.zones import seams_by_robot

        ctx.warn("kinematic check without a sequence: seams checked by zone in file order")
        return {name: [SeamVisit(seam=s.id) for s in ss] for name, ss in seams_by_robot(seams.seams, ctx.cell).items()}

    def _check_robot(self, ctx: "StageContext", mount, visits, by_id):
        import numpy as np

        from olp_core.errors import UnreachableError
        from olp_core.kinematics.poses import pose_from_xyzwpr
        from olp_core.kinematics.solver import RobotSolver
        from olp_core.motion.planner import MotionPlanner, TrajectoryRecorder

        o = self.options
        model = ctx.robot_model(mount.model)
        solver = RobotSolver(model, mount, ctx.cell, o.singular_below,
                             {"standoff_mm": o.gantry_standoff_mm, "height_mm": o.gantry_height_mm})
        kin = solver.kin
        vmax = kin.vmax.copy()
        if solver.gantry is not None and ctx.cell.gantry is not None:
            vmax[:3] = ctx.cell.gantry.speed_mm_s  # the cell's travel speed of the linear axes
        planner = MotionPlanner(solver, vmax=vmax, accel_mm_s2=o.accel_mm_s2, path_step_mm=o.path_step_mm,
                                exact=False)
        rc = RobotCheck(robot=mount.name)
        home = solver.home()
        rec = TrajectoryRecorder(home)
        labels: dict[int, tuple[str | None, str]] = {}
        line = 0
        q = home
        weld_s = 0.0
        slowdowns: list[dict] = []
        sig_min = float("inf")
        simulated = skipped = 0

        def add(move, label: str, seam: str | None, arc: bool = False) -> None:
            nonlocal line
            line += 1
            labels[line] = (seam, label)
            rec.add(move, arc_on=arc, line=line, seam=seam)

        for visit in visits:
            seam = by_id.get(visit.seam)
            if seam is None:
                rc.unreachable.append(PointIssue(seam=visit.seam, reason="unknown_seam",
                                                 detail="the sequence names a seam the classifier did not produce"))
                continue
            pts = list(seam.points)
            names = _point_names(pts)
            if visit.reversed:  # names stay the seam's own (its "end" is welded first)
                tps = [seam.retreat, *pts[::-1], seam.approach]
                labels_pt = ["retreat", *names[::-1], "approach"]
            else:
                tps = [seam.approach, *pts, seam.retreat]
                labels_pt = ["approach", *names, "retreat"]
            poses = pose_from_xyzwpr(np.array([[*tp.position, *tp.rpy_deg] for tp in tps], float))
            rc.points += len(tps)
            qs, errs = solver.solve_chain(poses, q)
            bad = [(labels_pt[i], e) for i, e in enumerate(errs) if e is not None]
            rc.reachable += len(tps) - len(bad)
            for name, e in bad:
                rc.unreachable.append(PointIssue(seam=seam.id, point=name, reason=e.reason, detail=str(e)))
            if bad:
                skipped += 1
                continue
            simulated += 1
            add(planner.joint(q, qs[0], o.travel_speed_pct), "travel", seam.id)
            q = qs[0]
            speed = seam.conditions.speed_mm_s if seam.conditions is not None else o.weld_speed_mm_s
            i = 0
            while i < len(tps) - 1:
                welding = 1 <= i < len(tps) - 2
                circular = welding and i + 2 < len(tps) - 1 and _role(tps[i + 1]) == "mid"
                j = i + 2 if circular else i + 1
                v = speed if welding else o.approach_speed_mm_s
                kind = "weld" if welding else ("approach" if i == 0 else "retreat")
                try:
                    mv = (planner.circular(q, poses[i + 1], poses[j], v) if circular
                          else planner.linear(q, poses[j], v))
                    if mv.slowdown > 1.0 + 1e-9:
                        slowdowns.append({"seam": seam.id, "motion": f"{labels_pt[i]}-{labels_pt[j]}",
                                          "factor": round(float(mv.slowdown), 4)})
                except UnreachableError as e:
                    rc.unreachable.append(PointIssue(seam=seam.id, point=f"path:{labels_pt[i]}-{labels_pt[j]}",
                                                     reason=e.reason, detail=str(e)))
                    mv = planner.joint(q, qs[j], o.travel_speed_pct)
                add(mv, kind, seam.id, arc=welding)
                if welding:
                    weld_s += mv.duration_s
                q = mv.q_end
                i = j
            sig_min = min(sig_min, *(kin.singularity_measure(x) for x in qs))
        if o.home_at_end:
            add(planner.joint(q, home, o.travel_speed_pct), "home", None)
        traj = rec.sampled(mount.name, mount.model, kin)
        travel = rec.joint_travel()
        rev = ~kin.prismatic
        rc.cycle_time_s = round(rec.time_s, 3)
        rc.joint_travel_deg = round(float(travel[rev].sum()), 3)
        rc.extra.update({
            "model": mount.model,
            "seams": len(visits), "seams_simulated": simulated, "seams_skipped": skipped,
            "weld_time_s": round(weld_s, 3),
            "joint_travel_per_joint": {n: round(float(t), 3) for n, t in zip(model.joint_names, travel)},
            "min_singularity_measure": None if sig_min == float("inf") else round(sig_min, 5),
            "slowdowns": slowdowns,
            "samples": int(len(traj.positions)),
        })
        if kin.prismatic.any():
            rc.extra["gantry_travel_mm"] = round(float(travel[kin.prismatic].sum()), 3)
        return rc, traj, labels


def _role(tp) -> str:
    return tp.role


def _point_names(points) -> list[str]:
    """Names of a seam's weld points: start, mid1, mid2, …, end (vias as via1, …)."""
    out, counts = [], {}
    for tp in points:
        if tp.role in ("start", "end"):
            out.append(tp.role)
        else:
            counts[tp.role] = counts.get(tp.role, 0) + 1
            out.append(f"{tp.role}{counts[tp.role]}")
    return out
