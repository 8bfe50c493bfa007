"""The manual-welding work list: the seams no robot program welds, for the welders.

Built from the plan (which seams its programs weld, which it left out and why:
:attr:`olp_core.domain.Plan.skipped`), the classified seams (joint, length, welding
position, path) and, when given, the block (the joint's plates) and the cell's placement
(to give the seam's place in the block's own frame {O}, the frame of the drawings).

A seam is robot-welded when a step of a robot program belongs to it. Every other seam of
the seam set is on the list: with the plan's reason when the plan left it out, else
``in no robot program``. ``robot_welded_share`` is the robot-welded weld length over the
whole weld length (0–1; ``None`` when the seams have no length, e.g. spot or drilling
tasks).

Written as ``manual_welding.csv`` and ``manual_welding.md`` in the output folder
(:func:`manual_csv`, :func:`manual_markdown`), shown in the report (:func:`manual_section`)
and stored in ``summary.json`` (:meth:`ManualList.summary_fields`). Lengths in mm.
"""

from __future__ import annotations

import csv
import io
import math
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, Field

from olp_core.sections import ReportSection, ReportTable, fmt

if TYPE_CHECKING:
    from olp_core.domain import Block, Placement, Plan, Seam, SeamSet

CSV_FILE = "manual_welding.csv"
MARKDOWN_FILE = "manual_welding.md"
NOT_PROGRAMMED = "in no robot program"
"""The reason of a seam no program welds and the plan did not list as left out."""

CSV_COLUMNS = ["seam", "joint", "plates", "length_mm", "x_mm", "y_mm", "z_mm", "welding_position",
               "geometry_class", "robot", "reason", "part"]


class ManualSeam(BaseModel):
    """One seam to weld by hand.

    ``x_mm``/``y_mm``/``z_mm``: the middle of the seam's path (half its length along the
    teaching points), in the block's frame {O} when the placement was given, else in {W};
    ``welding_position``: the CAD file's welding position code (H, V, ...);
    ``geometry_class``: the seam's simple geometry; ``robot``: the robot the sequence gave
    it to (empty when none); ``reason``: why no robot welds it; ``part``: ``whole``, or
    ``start``/``end`` for the first/last ``length_mm`` of a seam a robot welds the rest of
    (then ``x_mm``/``y_mm``/``z_mm`` is that end of the seam)."""

    model_config = ConfigDict(extra="forbid")

    seam: str
    joint: str
    plates: list[str] = Field(default_factory=list)
    length_mm: float
    x_mm: float
    y_mm: float
    z_mm: float
    welding_position: str
    geometry_class: str
    robot: str = ""
    reason: str
    part: str = "whole"

    @property
    def label(self) -> str:
        """``W-12``, or ``W-12 (start)`` for a part."""
        return self.seam if self.part == "whole" else f"{self.seam} ({self.part})"


class ManualList(BaseModel):
    """The work list and the share of the weld length the robots weld.

    ``frame``: ``"block"`` ({O}) or ``"world"`` ({W}) for the seams' ``x_mm``/``y_mm``/``z_mm``."""

    model_config = ConfigDict(extra="forbid")

    block: str
    frame: str
    seams_total: int
    seams_achieved: int
    weld_mm_total: float
    weld_mm_robot: float
    robot_welded_share: float | None
    seams: list[ManualSeam] = Field(default_factory=list)

    def summary_fields(self) -> dict[str, Any]:
        """The ``summary.json`` keys: ``manual_welding`` (the list), ``robot_welded_share``,
        ``seams_achieved``, ``seams_total``, ``weld_mm_robot``, ``weld_mm_manual``, ``manual_welding_frame``."""
        return {"manual_welding": [s.model_dump() for s in self.seams],
                "manual_welding_frame": self.frame,
                "robot_welded_share": self.robot_welded_share,
                "seams_achieved": self.seams_achieved,
                "seams_total": self.seams_total,
                "weld_mm_robot": round(self.weld_mm_robot, 1),
                "weld_mm_manual": round(self.weld_mm_total - self.weld_mm_robot, 1)}


def _path_middle(seam: "Seam") -> tuple[float, float, float]:
    """The point half-way along the polyline of the seam's weld teaching points ({W}, mm)."""
    pts = [p.position for p in seam.points]
    legs = [math.dist(a, b) for a, b in zip(pts, pts[1:])]
    half = sum(legs) / 2.0
    for (a, b), leg in zip(zip(pts, pts[1:]), legs):
        if half <= leg and leg > 0:
            t = half / leg
            return tuple(a[i] + t * (b[i] - a[i]) for i in range(3))  # type: ignore[return-value]
        half -= leg
    return pts[0]


def _to_block_frame(p: tuple[float, float, float], placement: "Placement") -> tuple[float, float, float]:
    """``p`` ({W}, mm) in the block's frame {O}: the inverse of seed 1 eq. 13."""
    th = math.radians(placement.rz_deg)
    c, s = math.cos(th), math.sin(th)
    dx, dy, dz = p[0] - placement.x_mm, p[1] - placement.y_mm, p[2] - placement.z_mm
    return (c * dx + s * dy, -s * dx + c * dy, dz)


def programmed_seams(plan: "Plan") -> set[str]:
    """The seams a step of some robot program of ``plan`` belongs to."""
    return {st.seam for prog in plan.programs for st in prog.steps if st.seam is not None}


def manual_welding_list(plan: "Plan", seams: "SeamSet", block: "Block | None" = None,
                        placement: "Placement | None" = None) -> ManualList:
    """The manual-welding list of ``plan`` over ``seams`` (in seam-set order).

    :param block: gives each seam's plates (its joint's two parts); without it ``plates`` is empty.
    :param placement: the cell's block placement; with it the seams' places are in {O}, else {W}.
    """
    done = programmed_seams(plan)
    trims = {sp.seam: sp for r in plan.robots for sp in r.seams if any(sp.trim_mm)}
    robot_of = {sp.seam: r.robot for r in plan.robots for sp in r.seams}
    left_out = {}
    for s in plan.skipped:
        left_out.setdefault(s.seam, s)
    joints = {j.id: j for j in block.joints} if block is not None else {}
    out: list[ManualSeam] = []
    total = robot = 0.0
    for seam in seams.seams:
        total += seam.length_mm
        j = joints.get(seam.joint)
        if seam.id in done:
            sp = trims.get(seam.id)
            if sp is None:
                robot += seam.length_mm
                continue
            robot += max(seam.length_mm - sum(sp.trim_mm), 0.0)
            for part, mm, end in (("start", sp.trim_mm[0], seam.points[0]), ("end", sp.trim_mm[1], seam.points[-1])):
                if mm <= 0:
                    continue
                at = tuple(end.position) if placement is None else _to_block_frame(tuple(end.position), placement)
                out.append(ManualSeam(
                    seam=seam.id, joint=seam.joint, plates=[j.part_a, j.part_b] if j is not None else [],
                    length_mm=round(mm, 1), x_mm=round(at[0], 1) + 0.0, y_mm=round(at[1], 1) + 0.0,
                    z_mm=round(at[2], 1) + 0.0, welding_position=seam.position,
                    geometry_class=seam.geometry_class.value, robot=robot_of.get(seam.id, ""), part=part,
                    reason=f"the {part}'s {mm:g} mm: no torch attitude reaches it with the tool's clearances "
                           f"({sp.trim_reason or 'see the plan'})"))
            continue
        mid = _path_middle(seam)
        if placement is not None:
            mid = _to_block_frame(mid, placement)
        skipped = left_out.get(seam.id)
        out.append(ManualSeam(seam=seam.id, joint=seam.joint, plates=[j.part_a, j.part_b] if j is not None else [],
                              length_mm=round(seam.length_mm, 1), x_mm=round(mid[0], 1) + 0.0,
                              y_mm=round(mid[1], 1) + 0.0, z_mm=round(mid[2], 1) + 0.0,
                              welding_position=seam.position, geometry_class=seam.geometry_class.value,
                              robot=skipped.robot if skipped is not None else "",
                              reason=skipped.reason if skipped is not None else NOT_PROGRAMMED))
    share = round(robot / total, 4) if total > 0 else None
    n = len(seams.seams)
    return ManualList(block=seams.block, frame="block" if placement is not None else "world", seams_total=n,
                      seams_achieved=n - sum(1 for m in out if m.part == "whole"), weld_mm_total=total,
                      weld_mm_robot=robot, robot_welded_share=share, seams=out)


def manual_csv(ml: ManualList) -> str:
    """The list as CSV (one header row, :data:`CSV_COLUMNS`; plates joined with ``;``)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for s in ml.seams:
        w.writerow([s.seam, s.joint, ";".join(s.plates), f"{s.length_mm:.1f}", f"{s.x_mm:.1f}", f"{s.y_mm:.1f}",
                    f"{s.z_mm:.1f}", s.welding_position, s.geometry_class, s.robot, s.reason, s.part])
    return buf.getvalue()


def _md_cell(text: str) -> str:
    return text.replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ")


def _share_text(ml: ManualList) -> str:
    share = "—" if ml.robot_welded_share is None else f"{100 * ml.robot_welded_share:.1f} %"
    return (f"robot-welded: {ml.seams_achieved} of {ml.seams_total} seams, {share} of the weld length "
            f"({ml.weld_mm_robot:,.1f} of {ml.weld_mm_total:,.1f} mm)")


def manual_markdown(ml: ManualList, job: str) -> str:
    """The list as a printable Markdown page: a heading, the robot-welded share, a table."""
    frame = "the block's frame {O}" if ml.frame == "block" else "the world frame {W}"
    lines = [f"# Manual welding: {_md_cell(job)} (block {_md_cell(ml.block)})", "",
             _share_text(ml) + ".", ""]
    if not ml.seams:
        lines.append("No seam to weld by hand: the robot programs weld every seam.")
        return "\n".join(lines) + "\n"
    lines += [f"{len(ml.seams)} seam(s) or seam end(s) to weld by hand, "
              f"{ml.weld_mm_total - ml.weld_mm_robot:,.1f} mm. Position: the middle of the seam "
              f"(of a seam end: the end), mm, in {frame}.", "",
              "| seam | joint | plates | length (mm) | x (mm) | y (mm) | z (mm) | position | class | robot | why |",
              "|---|---|---|---:|---:|---:|---:|---|---|---|---|"]
    for s in ml.seams:
        lines.append("| " + " | ".join(_md_cell(c) for c in (
            s.label, s.joint, ", ".join(s.plates) or "—", f"{s.length_mm:,.1f}", f"{s.x_mm:,.1f}", f"{s.y_mm:,.1f}",
            f"{s.z_mm:,.1f}", s.welding_position, s.geometry_class, s.robot or "—", s.reason)) + " |")
    return "\n".join(lines) + "\n"


def manual_section(ml: ManualList) -> ReportSection:
    """The report's section: the seams to weld by hand (a table), captioned with the share;
    one line when there is none."""
    if not ml.seams:
        return ReportSection(key="manual_welding", title="Manual welding: none", lines=[_share_text(ml)])
    rows = [[s.label, s.joint, ", ".join(s.plates) or "—", fmt(s.length_mm),
             f"{s.x_mm:,.0f}, {s.y_mm:,.0f}, {s.z_mm:,.0f}", f"{s.welding_position} {s.geometry_class}", s.reason]
            for s in ml.seams]
    frame = "{O}" if ml.frame == "block" else "{W}"
    table = ReportTable(columns=["seam", "joint", "plates", "length mm", f"x, y, z mm {frame}", "position", "why"],
                        rows=rows, left=["joint", "plates", "position", "why"],
                        caption=_share_text(ml) + f"; work list: {CSV_FILE}, {MARKDOWN_FILE}")
    return ReportSection(key="manual_welding", title=f"Manual welding: {len(ml.seams)} seam(s)", table=table,
                         style="warning" if ml.seams else "normal")
