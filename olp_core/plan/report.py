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
    return [ReportSection(key="plan", title=f"Plan: {plan.planner}", table=table,
                          data={"robots": data, "skipped": [s.model_dump() for s in plan.skipped],
                                "untouched": [s.model_dump() for s in plan.untouched]})]
