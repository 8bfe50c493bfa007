"""The GA sequencers' own report sections: convergence and one robot versus the cell's
robots (seed 1 Fig. 18). Reads only the sequencer's own ``details``."""

from __future__ import annotations

from olp_core.domain import Sequence
from olp_core.sections import ReportSection, ReportTable, fmt


def convergence_section(seq: Sequence) -> ReportSection | None:
    """Best and mean cost per generation as sparklines (the unit is the metric's)."""
    from olp_ga.pictures import sparkline

    conv = seq.details.get("convergence") or {}
    best = [float(v) for v in conv.get("best") or []]
    if not best:
        return None
    mean = [float(v) for v in conv.get("mean") or []]
    lines = [f"best  {sparkline(best, 48)}  {best[0]:,.1f} → {best[-1]:,.1f}"]
    if mean:
        lines.append(f"mean  {sparkline(mean, 48)}  {mean[0]:,.1f} → {mean[-1]:,.1f}")
    lines.append(f"{len(best) - 1} generations, mode {seq.details.get('mode', '?')}, "
                 f"unit {seq.details.get('unit', seq.metric)}")
    return ReportSection(key="ga_convergence", title=f"Convergence ({seq.sequencer})", lines=lines,
                         data={"generations": len(best) - 1, "best_first": best[0], "best_last": best[-1],
                               "mode": seq.details.get("mode"), "unit": seq.details.get("unit")})


def robots_comparison_section(seq: Sequence) -> ReportSection | None:
    """One robot versus the cell's robots (seed 1 Fig. 18: 17 000 mm versus 7 250 mm)."""
    d = seq.details
    n = len(seq.robots)
    if "single_robot_makespan_mm" not in d or n < 2:
        return None
    weld = sum(r.weld_mm for r in seq.robots)
    rows = [
        ["travel between seams (mm)", fmt(d.get("single_robot_travel_mm")), fmt(sum(r.travel_mm for r in seq.robots))],
        ["longest robot: travel (mm)", fmt(d.get("single_robot_travel_mm")), fmt(d.get("multi_robot_max_travel_mm"))],
        ["longest robot: weld + travel (mm)", fmt(d.get("single_robot_makespan_mm")), fmt(d.get("makespan_mm"))],
        ["weld length (mm)", fmt(weld), " / ".join(fmt(r.weld_mm, 0) for r in seq.robots)],
    ]
    return ReportSection(key="ga_one_robot_versus_cell", title=f"One robot versus {n} (seed 1 Fig. 18)",
                         table=ReportTable(columns=["", "1 robot", f"{n} robots"], rows=rows),
                         data={"robots": n,
                               "single_robot_travel_mm": d.get("single_robot_travel_mm"),
                               "single_robot_makespan_mm": d.get("single_robot_makespan_mm"),
                               "multi_robot_max_travel_mm": d.get("multi_robot_max_travel_mm"),
                               "multi_robot_makespan_mm": d.get("makespan_mm")})


def sequence_sections(seq: Sequence) -> list[ReportSection]:
    """The GA's sections about its sequence ``seq``."""
    return [s for s in (convergence_section(seq), robots_comparison_section(seq)) if s is not None]
