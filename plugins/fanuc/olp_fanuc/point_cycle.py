"""The ``point-cycle`` checker: joint travel and cycle time of an ordered point task, beside
the paper's figures (seed 2, Table I).

For each robot's sequence of point tasks (seams whose teaching point carries
``joints_deg``):

- **joint travel** of the order under seed 2 eq. 5 read literally (``l1``: Σ_i Σ_j
  |θ_i,j − θ_i+1,j|, degrees) and as the Euclidean joint distance (``l2``: Σ_i ‖Θ_i −
  Θ_i+1‖, degrees), for our order and for the file's order (for seed 2's CSV that is the
  order of Table II, the paper's GA result);
- **cycle time at the tool speed** (seed 2 Table I, columns IV and VI: "the speed of the
  tool held by the robot is set at 160 mm/s"): the TCP path length between consecutive
  configurations (forward kinematics of the robot model, mm) / ``tool_speed_mm_s``;
- **cycle time with the model's joint speeds**: the sum of synchronised joint moves
  (each joint's top speed and acceleration, :func:`olp_core.motion.profiles.move_time_s`),
  rest to rest, at 100 %;
- configurations outside the model's joint limits are reported (``joint_limit``).

``RobotCheck.cycle_time_s`` is the joint-speed estimate and ``joint_travel_deg`` the
l1 travel; everything else is in ``RobotCheck.extra`` and ``CheckReport.extra`` and in
``check/point_cycle.json`` and ``check/point_cycle.txt`` (a table for people).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pydantic import BaseModel, ConfigDict, Field

from olp_core.stages import Checker, Options

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.sections import ReportSection
    from olp_core.stages import CheckInputs, CheckReport


class PaperReference(BaseModel):
    """Published figures to compare with: joint displacement (deg) and cycle time (s)."""

    model_config = ConfigDict(extra="forbid")

    label: str = Field(description="where the figures come from, e.g. 'seed 2 Table I, path 15'")
    designated_deg: float | None = Field(None, ge=0, description="the user-designated order's displacement, deg")
    optimised_deg: float | None = Field(None, ge=0, description="the paper's optimised displacement, deg")
    designated_s: float | None = Field(None, ge=0, description="cycle time of the designated order, s")
    optimised_s: float | None = Field(None, ge=0, description="cycle time of the optimised order, s")


def path_metrics(q_deg) -> dict[str, float]:
    """Joint travel of consecutive configurations ``q_deg`` (k, n), degrees:
    ``l1`` (eq. 5 literally), ``l2`` (Euclidean) and ``max`` (largest joint per move)."""
    import numpy as np

    q = np.asarray(q_deg, float)
    if len(q) < 2:
        return {"l1": 0.0, "l2": 0.0, "max": 0.0}
    d = np.diff(q, axis=0)
    return {"l1": float(np.abs(d).sum()), "l2": float(np.linalg.norm(d, axis=1).sum()),
            "max": float(np.abs(d).max(axis=1).sum())}


def tool_path_mm(tcp_positions_mm) -> float:
    """Length of the polyline through TCP positions (k, 3), mm."""
    import numpy as np

    p = np.asarray(tcp_positions_mm, float)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


class PointCycleChecker(Checker):
    """Joint travel and cycle time of ordered point tasks, beside the paper's (seed 2 Table I)."""

    class Options(Options):
        tool_speed_mm_s: float = Field(160.0, gt=0, description="tool speed of the cycle-time estimate (seed 2: 160)")
        reference: PaperReference | None = Field(None, description="published figures to set beside ours")

    def run(self, inputs: "CheckInputs", ctx: "StageContext") -> "CheckReport":
        import json

        import numpy as np

        from olp_core.errors import UserInputError
        from olp_core.kinematics.solver import RobotSolver
        from olp_core.motion.profiles import move_time_s
        from olp_core.stages import CheckReport, PointIssue, RobotCheck

        seams, seq = inputs.seams, inputs.sequence
        by_id = seams.by_id()
        o = self.options
        robots, summary = [], {}
        for rs in seq.robots:
            if not rs.visits:
                continue
            mount = ctx.cell.robot(rs.robot)
            model = ctx.robot_model(mount.model)
            solver = RobotSolver(model, mount, ctx.cell)
            order = [by_id[v.seam] for v in rs.visits]
            missing = [s.id for s in order if s.points[0].joints_deg is None]
            if missing:
                raise UserInputError(f"point-cycle needs joint configurations; seams without: {', '.join(missing[:5])}")
            ids = {s.id for s in order}
            file_order = [s for s in seams.seams if s.id in ids]
            q = np.array([s.points[0].joints_deg for s in order], float)
            qf = np.array([s.points[0].joints_deg for s in file_order], float)
            issues = [PointIssue(seam=s.id, point="start", reason="joint_limit", detail="; ".join(bad))
                      for s in order if (bad := solver.kin.limit_violations(s.points[0].joints_deg))]
            tcp = np.array([solver.tcp_world(x)[:3, 3] for x in q])
            tcp_f = np.array([solver.tcp_world(x)[:3, 3] for x in qf])
            ours, theirs = path_metrics(q), path_metrics(qf)
            tool_mm, tool_mm_f = tool_path_mm(tcp), tool_path_mm(tcp_f)
            joint_s = float(move_time_s(q[:-1], q[1:], model).sum()) if len(q) > 1 else 0.0
            joint_s_f = float(move_time_s(qf[:-1], qf[1:], model).sum()) if len(qf) > 1 else 0.0
            extra = {
                "order": [s.id for s in order],
                "metric": seq.metric, "sequence_cost": seq.cost, "optimal": bool(seq.optimal),
                "ours_l1_deg": ours["l1"], "ours_l2_deg": ours["l2"], "ours_max_deg": ours["max"],
                "file_order_l1_deg": theirs["l1"], "file_order_l2_deg": theirs["l2"],
                "file_order_max_deg": theirs["max"],
                "tool_path_mm": tool_mm, "file_order_tool_path_mm": tool_mm_f,
                "tool_speed_mm_s": o.tool_speed_mm_s,
                "cycle_tool_speed_s": tool_mm / o.tool_speed_mm_s,
                "file_order_cycle_tool_speed_s": tool_mm_f / o.tool_speed_mm_s,
                "cycle_joint_speed_s": joint_s, "file_order_cycle_joint_speed_s": joint_s_f,
                "model": model.name,
            }
            robots.append(RobotCheck(robot=rs.robot, points=len(order), reachable=len(order) - len(issues),
                                     unreachable=issues, cycle_time_s=joint_s, joint_travel_deg=ours["l1"],
                                     extra=extra))
            summary[rs.robot] = extra
        report_extra: dict = {"robots": summary}
        if o.reference is not None:
            report_extra["reference"] = o.reference.model_dump()
            report_extra["comparison"] = comparison_lines(summary, o.reference)
        jp = ctx.output_path("check", "point_cycle.json")
        jp.write_text(json.dumps(report_extra, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        tp = ctx.output_path("check", "point_cycle.txt")
        tp.write_text("\n".join(report_table(summary, o.reference)) + "\n", encoding="utf-8")
        return CheckReport(checker="point-cycle", robots=robots, files=[ctx.relative(jp), ctx.relative(tp)],
                           extra=report_extra)

    def report_sections(self, artifact: "CheckReport") -> list["ReportSection"]:
        """Our order beside the paper's figures (seed 2 Table I), when a reference is given."""
        from olp_core.sections import ReportSection

        lines = artifact.extra.get("comparison") or []
        if not lines:
            return []
        return [ReportSection(key="point_cycle_paper", title="Against the paper", lines=[str(x) for x in lines],
                              data={"reference": artifact.extra.get("reference"),
                                    "robots": artifact.extra.get("robots")})]


def comparison_lines(summary: dict, ref: PaperReference) -> list[str]:
    """One line per figure: ours beside the paper's."""
    out = []
    for robot, e in summary.items():
        opt = " (proven optimal)" if e["optimal"] else ""
        out.append(f"{robot}: our order {e['metric']} cost {e['sequence_cost']:.3f}{opt}; "
                   f"l1 {e['ours_l1_deg']:.3f} deg, l2 {e['ours_l2_deg']:.3f} deg")
        if ref.optimised_deg is not None:
            near = ("l2" if abs(e["file_order_l2_deg"] - ref.optimised_deg)
                    < abs(e["file_order_l1_deg"] - ref.optimised_deg) else "l1")
            out.append(f"{robot}: {ref.label}: {ref.optimised_deg:.3f} deg after the paper's GA"
                       + (f", {ref.designated_deg:.3f} deg as designated" if ref.designated_deg is not None else "")
                       + f"; the file's order measures l1 {e['file_order_l1_deg']:.3f}, "
                         f"l2 {e['file_order_l2_deg']:.3f} deg"
                       + f" (the paper's figure matches {near})")
        out.append(f"{robot}: cycle at {e['tool_speed_mm_s']:g} mm/s tool speed {e['cycle_tool_speed_s']:.3f} s "
                   f"(file order {e['file_order_cycle_tool_speed_s']:.3f} s"
                   + (f", paper {ref.optimised_s:.3f} s" if ref.optimised_s is not None else "")
                   + f"); with {e['model']}'s joint speeds {e['cycle_joint_speed_s']:.3f} s "
                   f"(file order {e['file_order_cycle_joint_speed_s']:.3f} s)")
    return out


def report_table(summary: dict, ref: PaperReference | None) -> list[str]:
    """A plain-text table of ours, the file's order and the paper's figures."""
    rows = [("", "ours", "file order", "paper")]
    for robot, e in summary.items():
        rows += [
            (f"[{robot}] points", str(len(e["order"])), str(len(e["order"])), ""),
            ("eq. 5 literal, l1 (deg)", f"{e['ours_l1_deg']:.3f}", f"{e['file_order_l1_deg']:.3f}", ""),
            ("Euclidean joint, l2 (deg)", f"{e['ours_l2_deg']:.3f}", f"{e['file_order_l2_deg']:.3f}",
             f"{ref.optimised_deg:.3f}" if ref and ref.optimised_deg is not None else ""),
            ("tool path (mm)", f"{e['tool_path_mm']:.1f}", f"{e['file_order_tool_path_mm']:.1f}", ""),
            (f"cycle at {e['tool_speed_mm_s']:g} mm/s (s)", f"{e['cycle_tool_speed_s']:.3f}",
             f"{e['file_order_cycle_tool_speed_s']:.3f}",
             f"{ref.optimised_s:.3f}" if ref and ref.optimised_s is not None else ""),
            ("cycle, joint speeds (s)", f"{e['cycle_joint_speed_s']:.3f}",
             f"{e['file_order_cycle_joint_speed_s']:.3f}", ""),
            ("order", " ".join(e["order"]), "", ""),
        ]
    w = [max(len(r[i]) for r in rows if i < 3 or True) for i in range(4)]
    out = []
    if ref is not None:
        out.append(f"reference: {ref.label}"
                   + (f"; designated {ref.designated_deg:.3f} deg" if ref.designated_deg is not None else "")
                   + (f" / {ref.designated_s:.3f} s" if ref.designated_s is not None else ""))
    for r in rows:
        if r[0] == "order":
            out.append(f"{r[0]:<{w[0]}}  {r[1]}")
        else:
            out.append("  ".join(c.ljust(w[i]) if i == 0 else c.rjust(min(w[i], 12)) for i, c in enumerate(r)).rstrip())
    return out
