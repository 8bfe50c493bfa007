"""``olp inspect``: read one CAD file with a registered reader and describe it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from olp_core.errors import CadFileError, UserInputError
from olp_core.limits import check_regular_file
from olp_core.plugins import Plugins


def reader_for_file(path: Path, plugins: Plugins) -> str:
    """The name of the registered CAD reader that recognises ``path`` by content."""
    check_regular_file(path, what="a CAD file", error=CadFileError)  # never opens a FIFO or a device
    try:
        with open(path, "rb") as fh:
            head = fh.read(4096)
    except OSError as exc:
        raise CadFileError(f"cannot read: {exc.strerror or exc}", path=path) from None
    reg = plugins.registry
    names = reg.names("cad_reader")
    for name in names:
        if reg.get("cad_reader", name).impl.sniff(head):
            return name
    raise CadFileError(f"no CAD reader recognises this file; readers: {', '.join(names) or 'none'} "
                       "(choose one with --reader)", path=path)


def read_cad_file(path: Path, plugins: Plugins, reader: str | None = None):
    """Read ``path``; returns ``(block, reader name, warnings)``."""
    path = Path(path)
    name = reader or reader_for_file(path, plugins)
    entry = plugins.registry.get("cad_reader", name)
    impl = entry.impl(entry.impl.Options())
    check_regular_file(path, what="a CAD file", error=CadFileError)
    block = impl.read(path, None)
    return block, name, list(getattr(impl, "warnings", []))


def block_report(block, reader: str) -> dict[str, Any]:
    """``{"block": …, "welds": [...]}`` with lengths computed from the geometry (mm)."""
    welds = []
    for w in block.welds():
        welds.append({
            "id": w.id,
            "joint": w.joint,
            "position": w.position,
            "length_mm": round(w.length_mm, 3),
            "declared_length_mm": w.declared_length_mm,
            "torch": list(w.torch),
            "passes": w.passes,
            "leg_mm": w.leg_mm,
            "segments": [
                {"kind": s.kind, "start": list(s.start), "mid": list(s.mid) if s.mid else None, "end": list(s.end),
                 "length_mm": round(s.length_mm(), 3)}
                for s in w.segments
            ],
            "line": w.source_line,
        })
    bounds = block.geometry.bounds_mm()
    return {
        "reader": reader,
        "block": {
            "name": block.name,
            "source": block.source,
            "base": list(block.base) if block.base else None,
            "info": block.info,
            "joints": [{"id": j.id, "parts": [j.part_a, j.part_b], "thickness_mm": [j.thickness_a_mm, j.thickness_b_mm],
                        "welds": len(j.welds)} for j in block.joints],
            "parts": [p.model_dump() for p in block.parts],
            "plates": len(block.geometry.meshes),
            "bounds_mm": [list(bounds[0]), list(bounds[1])] if bounds else None,
            "weld_length_mm": round(sum(w.length_mm for w in block.welds()), 3),
        },
        "welds": welds,
    }


RICH_TABLE_ROWS = 1000
"""Up to this many welds the text report is a rich table; beyond, plain columns (a rich
table of 20,000 rows takes about 10 s to lay out)."""


def render_block(data: dict[str, Any], warnings: list[str], console) -> None:
    """Print the report of :func:`block_report` (and the reader's warnings) on ``console``."""
    from rich.markup import escape
    from rich.table import Table

    b = data["block"]
    console.print(f"[bold]{escape(b['name'])}[/bold] ({data['reader']}): {len(b['joints'])} joints, "
                  f"{len(data['welds'])} welds, {b['weld_length_mm']:,.1f} mm of weld, {b['plates']} plates")
    header = ("weld", "joint", "pos", "segments", "length (mm)", "declared (mm)", "line")
    rows = []
    for w in data["welds"]:
        kinds = "+".join(s["kind"] for s in w["segments"])
        rows.append((w["id"], w["joint"], w["position"], kinds, f"{w['length_mm']:,.1f}",
                     "—" if w["declared_length_mm"] is None else f"{w['declared_length_mm']:,.1f}",
                     str(w["line"] or "")))
    if len(rows) <= RICH_TABLE_ROWS:
        t = Table(*header)
        for row in rows:
            t.add_row(*row)
        console.print(t)
    else:
        widths = [max(len(r[k]) for r in [header, *rows]) for k in range(len(header))]
        right = {4, 5, 6}
        lines = ["  ".join(c.rjust(wd) if k in right else c.ljust(wd) for k, (c, wd) in enumerate(zip(r, widths)))
                 for r in [header, *rows]]
        console.file.write("\n".join(line.rstrip() for line in lines) + "\n")
    for msg in warnings:
        console.print(f"[yellow]warning:[/yellow] {escape(msg)}")


__all__ = ["reader_for_file", "read_cad_file", "block_report", "render_block", "UserInputError"]
