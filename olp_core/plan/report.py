"""The standard planner's report section: per robot the seam visits by gantry mode, the
touch-sensed ones, and the seams left out."""

from __future__ import annotations

from collections import Counter

from olp_core.domain.plan import Plan
from olp_core.sections import ReportSection, ReportTable

MODES = ("hold", "track", "floor", "fallback", "unreachable")


def plan_sections(plan: Plan) -> list[ReportSection]:
    """One section: a row per robot (steps, seams, seams per gantry mode, touched; for a
    verified plan the visits verified, those repaired with another attitude than the
    nominal one, and the attitudes tried)."""
    modes = [m for m in MODES if any(s.mode == m for r in plan.robots for s in r.seams)]
    rows, data = [], {}
    any_verified = any(s.attitude is not None for r in plan.robots for s in r.seams)
    for r in plan.robots:
        count = Counter(s.mode for s in r.seams)
        touched = sum(1 for s in r.seams if s.touch)
        seams = len({st.seam for st in r.program.steps if st.seam is not None})
        verified = [s for s in r.seams if s.attitude is not None]
        turned = Counter(s.attitude for s in verified if s.attitude != "nominal")
        row = [r.robot, str(len(r.program.steps)), str(seams), *[str(count.get(m, 0)) for m in modes], str(touched)]
        if any_verified:
            row += [str(len(verified)), str(sum(turned.values())), str(sum(s.attempts for s in verified))]
        rows.append(row)
        data[r.robot] = {"steps": len(r.program.steps), "seams": seams, "touched": touched,
                         "modes": {m: count.get(m, 0) for m in modes}, "verified": len(verified),
                         "repaired": dict(sorted(turned.items())),
                         "attitudes_tried": sum(s.attempts for s in verified)}
    caption = []
    if plan.skipped:
        caption.append(f"left out: {', '.join(s.seam for s in plan.skipped)}")
    if plan.untouched:
        caption.append(f"welded without touch sensing: {', '.join(s.seam for s in plan.untouched)}")
    extra = ["verified", "repaired", "attitudes tried"] if any_verified else []
    table = ReportTable(columns=["robot", "steps", "seams", *modes, "touched", *extra], rows=rows,
                        caption="; ".join(caption))
    out = [ReportSection(key="plan", title=f"Plan: {plan.planner}", table=table,
                         data={"robots": data, "skipped": [s.model_dump() for s in plan.skipped],
                               "untouched": [s.model_dump() for s in plan.untouched]})]
    if plan.library is not None:
        out.append(library_section(plan))
    return out


def library_section(plan: Plan) -> ReportSection:
    """The program library's section: per block reused (exact / variable form / new), the
    seams hinted and kept at the first attempt, the plan time now against the stored one."""
    def s(x: float | None) -> str:
        return "" if x is None else f"{x:.1f}"

    rows = [[u.block, u.reuse, u.stored_block or "", str(u.seams), str(u.hinted), str(u.kept_first),
             str(u.left_from_library), s(u.plan_s), s(u.stored_plan_s), s(u.saved_s), "yes" if u.stored else "no"]
            for u in plan.library]
    saved = sum(u.saved_s or 0.0 for u in plan.library)
    reused = sum(1 for u in plan.library if u.reuse != "new")
    table = ReportTable(columns=["block", "reuse", "stored block", "seams", "hinted", "kept at first attempt",
                                 "left as stored", "plan s", "stored plan s", "saved s", "stored"], rows=rows,
                        caption=f"{reused} of {len(plan.library)} blocks reused; {saved:.1f} s saved")
    return ReportSection(key="library", title="Program library", table=table,
                         data={"blocks": [u.model_dump() for u in plan.library], "reused": reused,
                               "saved_s": round(saved, 3)})
