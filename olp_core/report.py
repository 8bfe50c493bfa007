"""The terminal report of a run (rich). Reads the run's artifacts through the core's own
models and the sections each implementation gave (:mod:`olp_core.sections`); prints only.
It names no plugin's payload keys."""

from __future__ import annotations

from collections import Counter
from typing import Any

from rich.console import Console
from rich.panel import Panel
from rich.table import Table

from olp_core.sections import ReportSection, fmt


def _grouped(files: list[str]) -> str:
    """``dsme/A.pgm, dsme/A.rpy`` → ``dsme/A.{pgm,rpy}`` where the stems agree."""
    stems = {f.rsplit(".", 1)[0] for f in files}
    if len(files) > 1 and len(stems) == 1 and all("." in f for f in files):
        return f"{stems.pop()}.{{{','.join(f.rsplit('.', 1)[1] for f in files)}}}"
    return ", ".join(files)


def render_section(section: ReportSection) -> Any:
    """A rich renderable of one implementation's section: its table, or its lines in a panel."""
    border = {"normal": "none", "warning": "yellow", "error": "red"}[section.style]
    if section.table is not None:
        tb = section.table
        t = Table(title=section.title, title_justify="left")
        for i, col in enumerate(tb.columns):
            t.add_column(col, justify="left" if i == 0 or col in tb.left else "right")
        for row in tb.rows:
            t.add_row(*row)
        caption = "\n".join(([tb.caption] if tb.caption else []) + section.lines)
        if caption:
            t.caption = caption
            t.caption_justify = "left"
        return t
    return Panel("\n".join(section.lines), title=section.title, title_align="left", expand=False,
                 border_style=border if border != "none" else "default")


def _stages_table(s: dict) -> Table:
    stages = Table(title="Stages", title_justify="left", expand=False)
    for col in ("stage", "implementation", "plugin"):
        stages.add_column(col)
    stages.add_column("time (s)", justify="right")
    for t in s["stages"]:
        stages.add_row(t["stage"], t["use"] + (" (implied)" if t.get("implied") else ""), t["plugin"],
                       f"{t['seconds']:.3f}" + ("" if t.get("rerun", True) else " (saved)"))
    return stages


def _seams_table(seam_set) -> Table:
    seams = seam_set.seams
    cases = sorted({str(x.torch_case) if x.torch_case else "—" for x in seams})
    counts = Counter((x.geometry_class.value, str(x.torch_case) if x.torch_case else "—") for x in seams)
    lengths: Counter = Counter()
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
    return t


def _robots_table(robots: list[dict]) -> Table:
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
            row.append(fmt(v, 2 if k == "cycle_time_s" else 1))
        t.add_row(*row)
    return t


def _sequence_panel(seq) -> Panel:
    lines = [f"[bold]{seq.sequencer}[/bold]: {seq.metric} cost {seq.cost:,.3f}"]
    if seq.optimal is not None:
        lines.append("optimality: " + ("proven by the exact solver" if seq.optimal else "not proven (heuristic)"))
    return Panel("\n".join(lines), title="Sequence", title_align="left", expand=False)


def _files_table(result) -> Table | None:
    s, st = result.summary, result.state
    files = s.get("programs", [])
    others = [f for f in s.get("files", []) if f not in files]
    if not files and not others:
        return None
    t = Table(title=f"Files written to {result.out_dir}", title_justify="left", show_header=False)
    t.add_column("kind")
    t.add_column("file")
    if st.programs is not None:
        for w in st.programs.written:
            t.add_row(f"program {w.robot}", _grouped(w.files))
    for f in others:
        t.add_row("", f)
    t.add_row("", "summary.json, artifacts/*.json")
    return t


def render_run_report(result, console: Console) -> None:
    """Print the report of :class:`olp_core.runner.RunResult` ``result``: stages, seams,
    robots, the sequence, every implementation's own sections, files, warnings."""
    s = result.summary
    st = result.state
    parts: list[Any] = [_stages_table(s)]
    if st.seams is not None:
        parts.append(_seams_table(st.seams))
    if s.get("robots"):
        parts.append(_robots_table(s["robots"]))
    if st.sequence is not None:
        parts.append(_sequence_panel(st.sequence))
    parts.extend(render_section(x) for x in result.sections)
    manual = getattr(result, "manual", None)
    if manual is not None:
        from olp_core.manual_list import manual_section

        parts.append(render_section(manual_section(manual)))
    problems = _problems_panel(s)
    if problems is not None:
        parts.append(problems)
    files = _files_table(result)
    if files is not None:
        parts.append(files)
    if result.warnings:
        parts.append(Panel("\n".join(f"• {w}" for w in result.warnings[:30])
                           + (f"\n… and {len(result.warnings) - 30} more" if len(result.warnings) > 30 else ""),
                           title=f"Warnings ({len(result.warnings)})", title_align="left", border_style="yellow",
                           expand=False))
    console.rule(f"[bold]olp run: {s['job']}[/bold]", align="left")
    for part in parts:
        console.print(part)
    if "ok" in s:
        from olp_core.run_status import status_line

        console.print(status_line(s, result.out_dir), style="bold green" if s["ok"] else "bold red",
                      markup=False, highlight=False, soft_wrap=True)


def _problems_panel(s: dict) -> Panel | None:
    """The run's problems (check and controller), one line each, in red; ``None`` when ok."""
    reasons = (s.get("problems") or {}).get("reasons") or []
    if not reasons:
        return None
    allowed = " (allowed: --allow-issues / allow_issues)" if s.get("allow_issues") else ""
    return Panel("\n".join(f"• {r}" for r in reasons), title=f"Problems: the programs are not verified{allowed}",
                 title_align="left", border_style="red", expand=False)
