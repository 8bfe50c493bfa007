"""Report sections: what a stage implementation adds to the terminal report and to
``summary.json`` about its own artifact.

An implementation overrides :meth:`olp_core.stages.Implementation.report_sections`; the
core renders every section the same way (a rich table or panel) and stores its ``data``
under ``summary.json["sections"][key]``. The core never reads a plugin's payload keys:
the plugin that wrote a payload is the one that turns it into rows.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field


class ReportTable(BaseModel):
    """A table: ``columns`` (header texts; the first is left-aligned, the rest right-aligned
    unless ``left`` names them), ``rows`` of already formatted cells, a ``caption``."""

    model_config = ConfigDict(extra="forbid")

    columns: list[str]
    rows: list[list[str]] = Field(default_factory=list)
    left: list[str] = Field(default_factory=list)
    caption: str = ""


class ReportSection(BaseModel):
    """One section of the report.

    - ``key``: where ``data`` goes in ``summary.json["sections"]`` (letters, digits, ``_``);
    - ``title``: the section's heading in the terminal report;
    - ``table`` or ``lines``: what the terminal shows (a table, or lines in a panel);
    - ``data``: JSON-serialisable figures for ``summary.json`` (units in the key names);
    - ``style``: ``warning`` draws the panel in yellow, ``error`` in red.
    """

    model_config = ConfigDict(extra="forbid")

    key: str = Field(pattern=r"^[a-z][a-z0-9_]{0,63}$")
    title: str
    table: ReportTable | None = None
    lines: list[str] = Field(default_factory=list)
    data: dict[str, Any] = Field(default_factory=dict)
    style: Literal["normal", "warning", "error"] = "normal"


def fmt(x: Any, nd: int = 1) -> str:
    """A number as the report shows it: thousands separators, ``nd`` decimals; ``—`` for None."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:,.{nd}f}"
    return str(x)
