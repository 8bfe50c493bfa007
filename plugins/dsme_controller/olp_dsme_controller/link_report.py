"""The DSME link's report section: what the controller executed, per robot, and how well
touch sensing found the injected block deviation (found − injected, mm)."""

from __future__ import annotations

from olp_core.sections import ReportSection, ReportTable, fmt
from olp_core.stages import LinkReport


def controller_section(link: LinkReport) -> ReportSection | None:
    """One row per robot: state, lines, cycle time (s), touches, max |found − injected| (mm)."""
    if not link.robots:
        return None
    rows, data = [], {}
    for r in link.robots:
        touches = r.extra.get("touches") or []
        gaps = [abs(float(x["cad_deviation_mm"]) - float(x["injected_mm"])) for x in touches
                if isinstance(x, dict) and x.get("cad_deviation_mm") is not None and x.get("injected_mm") is not None]
        state = str(r.extra.get("state", "done" if r.executed else "—"))
        rows.append([r.robot, state, fmt(r.lines_executed), fmt(r.cycle_time_s, 2), str(len(touches)),
                     f"{max(gaps):.3f}" if gaps else "—"])
        data[r.robot] = {"state": state, "lines": r.lines_executed, "cycle_time_s": r.cycle_time_s,
                         "touches": len(touches), "touch_error_max_mm": round(max(gaps), 4) if gaps else None}
    notes = []
    dev = link.extra.get("injected_deviation")
    if dev:
        notes.append("injected block deviation: " + ", ".join(f"{k} {v:g}" for k, v in dev.items()))
    if any(r.errors for r in link.robots):
        notes.append("errors: see the warnings below")
    table = ReportTable(columns=["robot", "state", "lines", "cycle s", "touches", "|found − injected| max, mm"],
                        rows=rows, left=["state"], caption="; ".join(notes))
    return ReportSection(key="dsme_controller", title=f"Controller: {link.link} at {link.endpoint or '—'}",
                         table=table, data={"endpoint": link.endpoint, "robots": data, "injected_deviation": dev})
