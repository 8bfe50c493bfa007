"""The terminal report of a run (rich). Reads the state and the summary; prints only."""

from __future__ import annotations

from collections import Counter
from typing import Any

from rich.console import Console
from rich.panel import Panel
from rich.table import Table

SPARK = "▁▂▃▄▅▆▇█"


def sparkline(values: list[float], width: int = 48) -> str:
    """A one-line chart of ``values`` (resampled to at most ``width`` characters)."""
    if not values:
        return ""
    if len(values) > width:
        step = len(values) / width
        values = [values[int(i * step)] for i in range(width)]
    lo, hi = min(values), max(values)
    span = hi - lo or 1.0
    return "".join(SPARK[min(len(SPARK) - 1, int((v - lo) / span * (len(SPARK) - 1) + 0.5))] for v in values)


def _fmt(x: Any, nd: int = 1) -> str:
    if x is None:
        return "—"
    if isinstance(x, float):
        return f"{x:,.{nd}f}"
    return str(x)


def _grouped(files: list[str]) -> str:
    """``dsme/A.pgm, dsme/A.rpy`` → ``dsme/A.{pgm,rpy}`` where the stems agree."""
    stems = {f.rsplit(".", 1)[0] for f in files}
    if len(files) > 1 and len(stems) == 1 and all("." in f for f in files):
        return f"{stems.pop()}.{{{','.join(f.rsplit('.', 1)[1] for f in files)}}}"
    return ", ".join(files)


def controller_table(link) -> Table:
    """What the controller executed, per robot; touch sensing: deviation found vs injected (mm)."""
    t = Table(title=f"Controller: {link.link} at {link.endpoint or '—'}", title_justify="left")
    for col, just in (("robot", "left"), ("state", "left"), ("lines", "right"), ("cycle s", "right"),
                      ("touches", "right"), ("|found − injected| max, mm", "right")):
        t.add_column(col, justify=just)
    for r in link.robots:
        touches = r.extra.get("touches") or []
        gaps = [abs(float(x["cad_deviation_mm"]) - float(x["injected_mm"])) for x in touches
                if isinstance(x, dict) and x.get("cad_deviation_mm") is not None and x.get("injected_mm") is not None]
        t.add_row(r.robot, str(r.extra.get("state", "done" if r.executed else "—")), _fmt(r.lines_executed),
                  _fmt(r.cycle_time_s, 2), str(len(touches)), f"{max(gaps):.3f}" if gaps else "—")
    dev = link.extra.get("injected_deviation")
    notes = []
    if dev:
        notes.append("injected block deviation: " + ", ".join(f"{k} {v:g}" for k, v in dev.items()))
    if any(r.errors for r in link.robots):
        notes.append("errors: see the warnings below")
    if notes:
        t.caption = "; ".join(notes)
        t.caption_justify = "left"
    return t


def robots_comparison(seq) -> Table:
    """One robot versus the cell's robots (seed 1 Fig. 18: 17 000 mm versus 7 250 mm)."""
    d = seq.details
    n = len(seq.robots)
    t = Table(title=f"One robot versus {n} (seed 1 Fig. 18)", title_justify="left")
    t.add_column("")
    t.add_column("1 robot", justify="right")
    t.add_column(f"{n} robots", justify="right")
    weld = sum(r.weld_mm for r in seq.robots)
    t.add_row("travel between seams (mm)", _fmt(d.get("single_robot_travel_mm")),
              _fmt(sum(r.travel_mm for r in seq.robots)))
    t.add_row("longest robot: travel (mm)", _fmt(d.get("single_robot_travel_mm")),
              _fmt(d.get("multi_robot_max_travel_mm")))
    t.add_row("longest robot: weld + travel (mm)", _fmt(d.get("single_robot_makespan_mm")), _fmt(d.get("makespan_mm")))
    t.add_row("weld length (mm)", _fmt(weld), " / ".join(_fmt(r.weld_mm, 0) for r in seq.robots))
    return t


def render_run_report(result, console: Console) -> None:
    """Print the report of :class:`olp_core.runner.RunResult` ``result``."""
    s = result.summary
    st = result.state
    parts: list[Any] = []

    stages = Table(title="Stages", title_justify="left", expand=False)
    for col in ("stage", "implementation", "plugin"):
        stages.add_column(col)
    stages.add_column("time (s)", justify="right")
    for t in s["stages"]:
        stages.add_row(t["stage"], t["use"], t["plugin"],
                       f"{t['seconds']:.3f}" + ("" if t.get("rerun", True) else " (saved)"))
    parts.append(stages)

    if st.seams is not None:
        seams = st.seams.seams
        cases = sorted({str(x.torch_case) if x.torch_case else "—" for x in seams})
        counts = Counter((x.geometry_class.value, str(x.torch_case) if x.torch_case else "—") for x in seams)
        lengths = Counter()
        for x in seams:
            lengths[x.geometry_class.value] += x.length_mm
        t = Table(title=f"Seams: {len(seams)}, by class and torch case", title_justify="left")
        t.add_column("class")
        for c in cases:
            t.add_column(f"case {c}", justify="right")
        t.add_column("seams", justify="right")
        t.add_column("length (mm)", justify="right")
        for cls in sorted({x.geometry_class.value for x in seams}):
            row = [str(counts.get((cls, c), 0) or "") for c in cases]
            t.add_row(cls, *row, str(sum(counts.get((cls, c), 0) for c in cases)), f"{lengths[cls]:,.1f}")
        parts.append(t)

    robots = s.get("robots", [])
    if robots:
        models = sorted({str(r.get("model")) for r in robots})
        single_model = len(models) == 1
        t = Table(title=f"Robots{': ' + models[0] if single_model else ''}", title_justify="left")
        cols = [("robot", "robot"), ("model", "model"), ("seams", "seams"), ("weld mm", "weld_mm"),
                ("travel mm", "travel_mm"), ("reach", "reachable"), ("hits", "collisions"),
                ("cycle s", "cycle_time_s"), ("joints °", "joint_travel_deg")]
        present = [(h, k) for h, k in cols if any(k in r for r in robots) and not (k == "model" and single_model)]
        for h, k in present:
            t.add_column(h, justify="left" if k in ("robot", "model") else "right")
        if any(k == "reachable" for _, k in present):
            t.caption = "reach: reachable teaching points; hits: collisions found"
            t.caption_justify = "left"
        for r in robots:
            row = []
            for _, k in present:
                v = r.get(k)
                if k == "reachable" and v is not None:
                    v = f"{v}/{r.get('points', '?')}"
                row.append(_fmt(v, 2 if k == "cycle_time_s" else 1))
            t.add_row(*row)
        parts.append(t)

    if st.sequence is not None:
        seq = st.sequence
        lines = [f"[bold]{seq.sequencer}[/bold]: {seq.metric} cost {seq.cost:,.3f}"]
        conv = seq.details.get("convergence") if isinstance(seq.details, dict) else None
        if isinstance(conv, dict) and conv.get("best"):
            best = [float(v) for v in conv["best"]]
            lines.append(f"best  {sparkline(best)}  {best[0]:,.1f} → {best[-1]:,.1f}")
            if conv.get("mean"):
                mean = [float(v) for v in conv["mean"]]
                lines.append(f"mean  {sparkline(mean)}  {mean[0]:,.1f} → {mean[-1]:,.1f}")
        d = seq.details
        if "optimal" in d:
            lines.append("optimality: " + ("proven by the exact solver" if d["optimal"] else "not proven (heuristic)"))
        parts.append(Panel("\n".join(lines), title="Sequence", title_align="left", expand=False))
        if "single_robot_makespan_mm" in d and len(seq.robots) > 1:
            parts.append(robots_comparison(seq))

    if st.link is not None and st.link.robots:
        parts.append(controller_table(st.link))

    comparison = st.check.extra.get("comparison") if st.check is not None else None
    if comparison:
        parts.append(Panel("\n".join(str(x) for x in comparison), title="Against the paper", title_align="left",
                           expand=False))

    files = s.get("programs", [])
    others = [f for f in s.get("files", []) if f not in files]
    if files or others:
        t = Table(title=f"Files written to {result.out_dir}", title_justify="left", show_header=False)
        t.add_column("kind")
        t.add_column("file")
        if st.programs is not None:
            for w in st.programs.written:
                t.add_row(f"program {w.robot}", _grouped(w.files))
        for f in others:
            t.add_row("", f)
        t.add_row("", "summary.json, artifacts/*.json")
        parts.append(t)

    if result.warnings:
        parts.append(Panel("\n".join(f"• {w}" for w in result.warnings[:30])
                           + (f"\n… and {len(result.warnings) - 30} more" if len(result.warnings) > 30 else ""),
                           title=f"Warnings ({len(result.warnings)})", title_align="left", border_style="yellow",
                           expand=False))
    console.rule(f"[bold]olp run: {s['job']}[/bold]", align="left")
    for part in parts:
        console.print(part)
