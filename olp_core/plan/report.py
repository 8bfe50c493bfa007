"""The standard planner's report section: per robot the seam visits by gantry mode, the
touch-sensed ones, and the seams left out."""

from __future__ import annotations

from collections import Counter

from olp_core.domain.plan import Plan
from olp_core.sections import ReportSection, ReportTable

MODES = ("hold", "track", "floor", "fallback", "unreachable")


def plan_sections(plan: Plan) -> list[ReportSection]:
    """One section: a row per robot (steps, seams, seams per gantry mode, touched)."""
    modes = [m for m in MODES if any(s.mode == m for r in plan.robots for s in r.seams)]
    rows, data = [], {}
    for r in plan.robots:
        count = Counter(s.mode for s in r.seams)
        touched = sum(1 for s in r.seams if s.touch)
        seams = len({st.seam for st in r.program.steps if st.seam is not None})
        rows.append([r.robot, str(len(r.program.steps)), str(seams), *[str(count.get(m, 0)) for m in modes],
                     str(touched)])
        data[r.robot] = {"steps": len(r.program.steps), "seams": seams, "touched": touched,
                         "modes": {m: count.get(m, 0) for m in modes}}
    caption = []
    if plan.skipped:
        caption.append(f"left out: {', '.join(s.seam for s in plan.skipped)}")
    if plan.untouched:
        caption.append(f"welded without touch sensing: {', '.join(s.seam for s in plan.untouched)}")
    table = ReportTable(columns=["robot", "steps", "seams", *modes, "touched"], rows=rows, caption="; ".join(caption))
    return [ReportSection(key="plan", title=f"Plan: {plan.planner}", table=table,
                          data={"robots": data, "skipped": [s.model_dump() for s in plan.skipped],
                                "untouched": [s.model_dump() for s in plan.untouched]})]
