"""The ``kinematic`` checker: the planned programs simulated on the cell's robots —
reachability, followable paths, cycle time and joint travel per robot, and collisions.

Per robot of ``ctx.cell``:

1. **Program**: :func:`olp_core.planning.plan_programs` turns the seams in sequence order
   (``ctx.state.sequence``; without one, the seams of each zone in file order) into the
   neutral program the writers write: home, via points lifted ``clearance_mm`` above the
   seams and the plates between them, approach, touch sensing, the weld path, retreat, …,
   home. The plan options are the job's (``ctx.plan_options`` when the runner provides
   them, else the defaults of :class:`~olp_core.planning.PlanOptions`); the block is
   passed so the via points clear the plates.
2. **Motion**: :mod:`olp_core.check.program_motion` simulates every step with the shared
   motion library (5 ms interpolation, trapezoidal profiles within the joint limits); for
   each seam it chooses one gantry station (the gantry stands still while the arm welds)
   or, when the arm cannot follow the seam from one station, a gantry tracking the TCP at a
   fixed heading, and the IK branch and wrist turns at the approach point that carry the
   whole seam. Touch searches are simulated as linear moves to the nominal contact point.
3. **Points**: every seam's approach, weld points and retreat count as teaching points;
   a seam no configuration can weld has its unreachable points reported (seam id, point
   ``approach``/``start``/``mid1``/``end``/``retreat``, reason
   ``out_of_reach``/``joint_limit``/``singular``) and its failing Cartesian move as
   ``path:<from>-<to>``; it is then simulated with joint moves in place of the failing ones.
4. **Trajectory**: the 16 ms samples, URDF convention, written to
   ``check/<robot>.trajectory.json`` (or ``.npz`` when long; see :mod:`olp_core.motion.io`)
   and listed in ``CheckReport.files``. ``line`` numbers the motions (1, 2, …); ``segments``
   says which seam and kind each is.
5. **Collisions** (option ``collision``): :func:`olp_core.check.sweep.sweep_issues` along
   each trajectory — every sample is covered: a sample is either tested with python-fcl or
   proven free because no point of the robot can have moved as far as the clearance
   measured at the last test (conservative advancement) — and robot–robot between the
   robots, all starting at t = 0.

``cycle_time_s`` is the simulated program time; ``joint_travel_deg`` the summed |Δq| of
the revolute joints (controller convention) along the samples; ``extra`` has the gantry
travel (mm), weld time, gantry modes per seam, slow-downs and the smallest singularity
measure met.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

from pydantic import Field

from olp_core.stages import Checker, CheckReport, Options, PointIssue, RobotCheck

if TYPE_CHECKING:
    from olp_core.context import StageContext


class KinematicChecker(Checker):
    """Simulates the planned programs: reachability, followable paths, cycle time,
    joint travel, collisions."""

    class Options(Options):
        weld_speed_mm_s: float = Field(6.0, gt=0, description="weld speed when a seam has no conditions, mm/s "
                                       "(used when the job gives no plan options)")
        accel_mm_s2: float = Field(2000.0, gt=0, description="TCP acceleration of linear moves, mm/s²")
        path_step_mm: float = Field(2.0, gt=0, description="IK grid spacing along linear/circular moves, mm")
        singular_below: float = Field(0.01, ge=0, description="singularity measure threshold (docs/robots.md)")
        gantry_standoff_mm: float = Field(1000.0, description="gantry station: mount behind the TCP, mm")
        gantry_height_mm: float = Field(1500.0, description="gantry station: mount above the TCP, mm")
        gantry_stations_mm: list[tuple[float, float]] = Field(
            default_factory=lambda: [(500.0, 1900.0), (700.0, 1700.0)],
            description="(standoff, height) of the gantry station tried per seam before the default one, mm: "
                        "close behind and high above the seam first, so the elbow stays above the plates")
        gantry_zone_margin_mm: float = Field(450.0, ge=0, description="keep the gantry's X this far inside the "
                                             "robot's zone (half the bridge/carriage width along X), mm")
        home_at_end: bool = True
        trajectory: Literal["auto", "json", "npz", "none"] = "auto"
        collision: bool = Field(True, description="check collisions when olp_core.collision is available")
        collision_every: int = Field(8, ge=1, description="with collision_sweep off: check every n-th 16 ms sample")
        collision_sweep: bool = Field(True, description="cover every sample by conservative advancement")
        collision_margin_mm: float = Field(1.0, ge=0, description="clearance kept in reserve by the sweep, mm")
        plan: dict[str, Any] = Field(default_factory=dict, description="options of the program planner "
                                     "(olp_core.planning.PlanOptions) when the runner does not pass the job's "
                                     "'plan' section as ctx.plan_options; must equal the job's 'plan'")

    def check(self, ctx: "StageContext") -> CheckReport:
        o = self.options
        seams = ctx.state.seams
        if seams is None:
            from olp_core.errors import UserInputError

            raise UserInputError("the kinematic checker needs classified seams (run the classify stage first)")
        by_id = seams.by_id()
        visits = self._visits(ctx, seams)
        programs = self._programs(ctx, seams, visits)
        report = CheckReport(checker="kinematic", robots=[])
        sampled: dict[str, Any] = {}
        labels: dict[str, dict[int, tuple[str | None, str]]] = {}
        contact: dict[str, set[int]] = {}
        for mount in ctx.cell.robots:
            rc, traj, lab, cl = self._check_robot(ctx, mount, visits.get(mount.name, []), by_id,
                                                  programs.get(mount.name))
            report.robots.append(rc)
            if traj is not None:
                sampled[mount.name] = traj
                labels[mount.name] = lab
                contact[mount.name] = cl
                if o.trajectory != "none":
                    from olp_core.motion.io import write_trajectory
                    from olp_core.naming import safe_filename

                    stem = ctx.output_path("check", safe_filename(mount.name))
                    path = write_trajectory(traj, stem, o.trajectory)
                    report.files.append(ctx.relative(path))
                    rc.extra["trajectory"] = ctx.relative(path)
        if o.collision and sampled:
            found = self.collision_issues(ctx, sampled, labels, contact)
            if found is None:
                report.extra["collision"] = "not checked: olp_core.collision is not available"
            else:
                for rc in report.robots:
                    rc.collisions.extend(found.get(rc.robot, []))
                report.extra["collision"] = ("every sample (conservative advancement)" if o.collision_sweep
                                             else f"checked every {o.collision_every} samples")
                if getattr(self, "sweep_stats", None):
                    report.extra["collision_tests"] = self.sweep_stats
        return report

    def _programs(self, ctx: "StageContext", seams, visits) -> dict[str, Any]:
        """The neutral program of each robot, as the writers get it."""
        from olp_core.domain import RobotSequence, Sequence
        from olp_core.planning import PlanOptions, plan_programs

        opts = getattr(ctx, "plan_options", None)
        if opts is None:
            from pydantic import ValidationError

            try:
                opts = PlanOptions(**{"weld_speed_mm_s": self.options.weld_speed_mm_s, **self.options.plan})
            except ValidationError as exc:
                from olp_core.errors import UserInputError

                err = exc.errors()[0]
                raise UserInputError(f"check option plan.{'.'.join(map(str, err['loc']))}: {err['msg']}") from None
        known = seams.by_id()
        seq = Sequence(sequencer="check", robots=[
            RobotSequence(robot=r.name, visits=[v for v in visits.get(r.name, []) if v.seam in known])
            for r in ctx.cell.robots])
        plan = plan_programs(seams, seq, ctx.cell, ctx.state.block.name if ctx.state.block else seams.block,
                             opts, block=ctx.state.block)
        progs = {p.robot: p for p in plan.programs}
        if not self.options.home_at_end:
            for p in progs.values():
                while p.steps and p.steps[-1].kind in ("home", "move_joint") and p.steps[-1].seam is None:
                    p.steps.pop()
        return progs

    # ------------------------------------------------------------------ collision hook
    def collision_issues(self, ctx: "StageContext", trajectories: dict[str, Any],
                         labels: dict[str, dict[int, tuple[str | None, str]]],
                         contact_lines: dict[str, set[int]] | None = None) -> dict[str, list[PointIssue]] | None:
        """Collisions along the simulated trajectories, per robot; None when the
        collision package is missing. ``trajectories`` maps robot name →
        :class:`~olp_core.motion.io.SampledTrajectory`; ``labels`` robot → line → (seam,
        motion); ``contact_lines`` robot → the lines where the torch-tip allowance holds."""
        try:
            from olp_core.collision import CollisionWorld, collision_issues, robot_robot_issues
        except ImportError:
            return None
        from olp_core.check.program_motion import CONTACT_KINDS

        world = CollisionWorld.from_context(ctx)
        o = self.options
        out: dict[str, list[PointIssue]] = {}
        contact_lines = contact_lines or {n: {ln for ln, (_, k) in labels.get(n, {}).items() if k in CONTACT_KINDS}
                                          for n in trajectories}
        if o.collision_sweep:
            from olp_core.check.program_motion import tcp_poses_of_samples
            from olp_core.check.sweep import robot_robot_sweep_issues, sweep_issues

            self.sweep_stats = {}
            for name, traj in trajectories.items():
                moves = getattr(self, "_moves", {}).get(name)
                tcp = tcp_poses_of_samples(traj, moves) if moves else None
                st: dict = {}
                out[name] = sweep_issues(world, traj, labels.get(name, {}), contact_lines.get(name, set()),
                                         tcp_poses=tcp, margin_mm=o.collision_margin_mm, stats=st)
                self.sweep_stats[name] = st
            if len(trajectories) > 1:
                st = {}
                rr = robot_robot_sweep_issues(world, trajectories, labels, margin_mm=o.collision_margin_mm, stats=st)
                self.sweep_stats["robot_robot"] = st
                for name, issues in rr.items():
                    out.setdefault(name, []).extend(issues)
            return out
        every = o.collision_every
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

    def _check_robot(self, ctx: "StageContext", mount, visits, by_id, program=None):
        import numpy as np

        from olp_core.check.program_motion import ProgramSimulator, pose_of_point, record_program
        from olp_core.kinematics.solver import RobotSolver
        from olp_core.motion.planner import MotionPlanner, TrajectoryRecorder

        o = self.options
        model = ctx.robot_model(mount.model)
        solver = RobotSolver(model, mount, ctx.cell, o.singular_below,
                             {"standoff_mm": o.gantry_standoff_mm, "height_mm": o.gantry_height_mm,
                              "zone_margin_mm": o.gantry_zone_margin_mm})
        kin = solver.kin
        vmax = kin.vmax.copy()
        if solver.gantry is not None and ctx.cell.gantry is not None:
            vmax[:3] = ctx.cell.gantry.speed_mm_s  # the cell's travel speed of the linear axes
        planner = MotionPlanner(solver, vmax=vmax, accel_mm_s2=o.accel_mm_s2, path_step_mm=o.path_step_mm,
                                exact=False)
        rc = RobotCheck(robot=mount.name)
        home = solver.home()
        rec = TrajectoryRecorder(home)
        for visit in visits:
            if visit.seam not in by_id:
                rc.unreachable.append(PointIssue(seam=visit.seam, reason="unknown_seam",
                                                 detail="the sequence names a seam the classifier did not produce"))
        sim = ProgramSimulator(solver, planner, by_id, stations_mm=o.gantry_stations_mm)
        if program is not None:
            out = record_program(sim, program, home, rec)
        else:
            out = {"labels": {}, "seams": [], "contact_lines": set(), "weld_s": 0.0, "slowdowns": []}
        modes: dict[str, int] = {}
        sig_min = float("inf")
        simulated = skipped = 0
        for res in out["seams"]:
            seam = by_id[res.seam]
            tps = [seam.approach, *seam.points, seam.retreat]
            names = ["approach", *_point_names(seam.points), "retreat"]
            rc.points += len(tps)
            modes[res.mode] = modes.get(res.mode, 0) + 1
            if res.mode in ("hold", "track", "floor"):
                rc.reachable += len(tps)
                simulated += 1
                sig_min = min(sig_min, kin.singularity_measure(res.q_approach))
                continue
            skipped += 1
            poses = np.array([pose_of_point(tp) for tp in tps])
            qs, errs = solver.solve_chain(poses, res.q_approach)
            for name, e in zip(names, errs):
                if e is None:
                    rc.reachable += 1
                else:
                    rc.unreachable.append(PointIssue(seam=seam.id, point=name, reason=e.reason, detail=str(e)))
            for point, e in res.issues:
                if point.startswith("path:") and not any(x.seam == seam.id and x.point not in (None,) and
                                                         not x.point.startswith("path:") for x in rc.unreachable):
                    rc.unreachable.append(PointIssue(seam=seam.id, point=point, reason=e.reason, detail=str(e)))
        traj = rec.sampled(mount.name, mount.model, kin)
        travel = rec.joint_travel()
        rev = ~kin.prismatic
        rc.cycle_time_s = round(rec.time_s, 3)
        rc.joint_travel_deg = round(float(travel[rev].sum()), 3)
        rc.extra.update({
            "model": mount.model,
            "seams": len(visits), "seams_simulated": simulated, "seams_skipped": skipped,
            "gantry_modes": dict(sorted(modes.items())),
            "weld_time_s": round(out["weld_s"], 3),
            "joint_travel_per_joint": {n: round(float(t), 3) for n, t in zip(model.joint_names, travel)},
            "min_singularity_measure": None if sig_min == float("inf") else round(sig_min, 5),
            "slowdowns": out["slowdowns"],
            "samples": int(len(traj.positions)),
        })
        if kin.prismatic.any():
            rc.extra["gantry_travel_mm"] = round(float(travel[kin.prismatic].sum()), 3)
        self._moves = getattr(self, "_moves", {})
        self._moves[mount.name] = out.get("moves", {})
        return rc, traj, out["labels"], out["contact_lines"]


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
