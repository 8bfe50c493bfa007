"""The ``kinematic`` checker: the plan verified on the cell's robots — reachability,
followable paths, cycle time and joint travel per robot, and collisions.

Per robot of the plan (``inputs.plan``; the check does not plan again):

1. **Motion**: :mod:`olp_core.simulate` simulates every step of the robot's
   program with the shared motion library (5 ms interpolation, trapezoidal profiles within
   the joint limits, the plan's :class:`~olp_core.domain.MotionSettings`), each seam from
   the plan's gantry mode, station and approach configuration. A seam whose planned moves
   fail (or that the planner could not weld from any configuration) has its unreachable
   points reported (seam id, point ``approach``/``start``/``mid1``/``end``/``retreat``,
   reason ``out_of_reach``/``joint_limit``/``singular``) and its failing Cartesian move as
   ``path:<from>-<to>``; it is then simulated with joint moves in place of the failing
   ones. Touch searches are simulated as linear moves to the nominal contact point.
2. **Points**: every seam's approach, weld points and retreat count as teaching points.
3. **Trajectory**: the 16 ms samples, URDF convention, written to
   ``check/<robot>.trajectory.json`` (or ``.npz`` when long; see :mod:`olp_core.motion.io`)
   and listed in ``CheckReport.files``. ``line`` numbers the motions (1, 2, …); ``segments``
   says which seam and kind each is.
4. **Collisions** (option ``collision``): :func:`olp_core.check.sweep.sweep_issues` along
   each trajectory — every sample is covered: a sample is either tested with python-fcl or
   proven free because no point of the robot can have moved as far as the clearance
   measured at the last test (conservative advancement) — and robot–robot between the
   robots, all starting at t = 0. Each body keeps its minimum clearance (option
   ``clearance_mm``, :mod:`olp_core.collision.clearance`: arm and gantry 25 mm, torch body
   10 mm, gas nozzle 3 mm, robot–robot 25 mm; the wire tip is left out where it is meant
   to touch): a violation says how near the body came (``R1/link_4 is 12.3 mm from plate
   FR66-FL (needs 25 mm) from t=… to t=…``, reason ``clearance``; ``touches`` with reason
   ``collision`` when they touch). ``clearance_mm: 0`` checks contacts only.

``cycle_time_s`` is the simulated program time; ``joint_travel_deg`` the summed |Δq| of
the revolute joints (controller convention) along the samples; ``extra`` has the gantry
travel (mm), weld time, gantry modes per seam, slow-downs and the smallest singularity
measure met.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

from pydantic import Field

from olp_core.collision.clearance import Clearances
from olp_core.domain.seam import point_names
from olp_core.stages import Checker, CheckReport, Options, PointIssue, RobotCheck

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.stages import CheckInputs


class KinematicChecker(Checker):
    """Simulates the planned programs: reachability, followable paths, cycle time,
    joint travel, collisions."""

    class Options(Options):
        trajectory: Literal["auto", "json", "npz", "none"] = "auto"
        collision: bool = Field(True, description="check collisions when olp_core.collision is available")
        collision_every: int = Field(8, ge=1, description="with collision_sweep off: check every n-th 16 ms sample")
        collision_sweep: bool = Field(True, description="cover every sample by conservative advancement")
        collision_margin_mm: float = Field(1.0, ge=0, description="clearance kept in reserve by the sweep, mm")
        clearance_mm: Clearances = Field(default_factory=Clearances,
                                         description="minimum clearance per body (arm, gantry, torch_body, gas_nozzle, "
                                         "wire_tip, robot_robot, links), mm; a number sets all; 0: contacts only")

    def run(self, inputs: "CheckInputs", ctx: "StageContext") -> CheckReport:
        o = self.options
        by_id = inputs.seams.by_id()
        plans = {r.robot: r for r in inputs.plan.robots}
        report = CheckReport(checker="kinematic", robots=[])
        sampled: dict[str, Any] = {}
        labels: dict[str, dict[int, tuple[str | None, str]]] = {}
        contact: dict[str, set[int]] = {}
        self._moves: dict[str, Any] = {}
        for mount in ctx.cell.robots:
            rc, traj, lab, cl = self._check_robot(ctx, mount, plans.get(mount.name), by_id, inputs.plan.motion)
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
            ctx.progress("collisions")
            found = self.collision_issues(ctx, inputs.block, sampled, labels, contact)
            if found is None:
                report.extra["collision"] = "not checked: olp_core.collision is not available"
            else:
                for rc in report.robots:
                    rc.collisions.extend(found.get(rc.robot, []))
                report.extra["collision"] = ("every sample (conservative advancement)" if o.collision_sweep
                                             else f"checked every {o.collision_every} samples, contacts only")
                if o.collision_sweep:
                    report.extra["clearance_mm"] = o.clearance_mm.model_dump()
                if getattr(self, "sweep_stats", None):
                    report.extra["collision_tests"] = self.sweep_stats
        return report

    # ------------------------------------------------------------------ collision hook
    def collision_issues(self, ctx: "StageContext", block, trajectories: dict[str, Any],
                         labels: dict[str, dict[int, tuple[str | None, str]]],
                         contact_lines: dict[str, set[int]] | None = None) -> dict[str, list[PointIssue]] | None:
        """Collisions along the simulated trajectories, per robot; None when the
        collision package is missing. ``block`` is the block (its plates in {O}, placed by
        the cell's placement); ``trajectories`` maps robot name →
        :class:`~olp_core.motion.io.SampledTrajectory`; ``labels`` robot → line → (seam,
        motion); ``contact_lines`` robot → the lines where the torch-tip allowance holds."""
        try:
            from olp_core.collision import CollisionWorld, collision_issues, robot_robot_issues
        except ImportError:
            return None
        from olp_core.check.program_motion import CONTACT_KINDS
        from olp_core.collision.world import CollisionOptions

        o = self.options
        world = CollisionWorld.for_cell(block, ctx.cell, ctx.robot_model,
                                        CollisionOptions(clearance_mm=o.clearance_mm if o.collision_sweep else
                                                         Clearances.contact_only()))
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
    def _check_robot(self, ctx: "StageContext", mount, robot_plan, by_id, motion):
        import numpy as np

        from olp_core.motion.planner import TrajectoryRecorder
        from olp_core.simulate import pose_of_point, record_program, robot_simulator

        model = ctx.robot_model(mount.model)
        sim = robot_simulator(model, mount, ctx.cell, motion, by_id)
        solver, kin = sim.solver, sim.solver.kin
        rc = RobotCheck(robot=mount.name)
        home = solver.home()
        rec = TrajectoryRecorder(home)
        if robot_plan is not None:
            choices = {s.seam: s for s in robot_plan.seams}
            out = record_program(sim, robot_plan.program, home, rec, choices=choices or None,
                                 on_seam=lambda done, total: ctx.progress(f"{mount.name}: seams", done, total))
        else:
            out = {"labels": {}, "seams": [], "contact_lines": set(), "weld_s": 0.0, "slowdowns": []}
        modes: dict[str, int] = {}
        sig_min = float("inf")
        simulated = skipped = 0
        for res in out["seams"]:
            seam = by_id[res.seam]
            tps = [seam.approach, *seam.points, seam.retreat]
            names = ["approach", *point_names(seam.points), "retreat"]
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
            "seams": len(robot_plan.seams) if robot_plan is not None else 0,
            "seams_simulated": simulated, "seams_skipped": skipped,
            "gantry_modes": dict(sorted(modes.items())),
            "weld_time_s": round(out["weld_s"], 3),
            "joint_travel_per_joint": {n: round(float(t), 3) for n, t in zip(model.joint_names, travel)},
            "min_singularity_measure": None if sig_min == float("inf") else round(sig_min, 5),
            "slowdowns": out["slowdowns"],
            "samples": int(len(traj.positions)),
        })
        if kin.prismatic.any():
            rc.extra["gantry_travel_mm"] = round(float(travel[kin.prismatic].sum()), 3)
        self._moves[mount.name] = out.get("moves", {})
        return rc, traj, out["labels"], out["contact_lines"]


def _role(tp) -> str:
    return tp.role
