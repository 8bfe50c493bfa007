"""``olp inspect``: read one CAD file with a registered reader and describe it."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from olp_core.errors import CadFileError, UserInputError
from olp_core.plugins import Plugins


def reader_for_file(path: Path, plugins: Plugins) -> str:
    """The name of the registered CAD reader that recognises ``path`` by content."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(4096)
    except FileNotFoundError:
        raise CadFileError("file not found", path=path) from None
    except IsADirectoryError:
        raise CadFileError("is a folder, expected a CAD file", path=path) from None
    except OSError as exc:
        raise CadFileError(f"cannot read: {exc.strerror}", path=path) from None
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
    if path.is_dir():
        raise CadFileError("is a folder, expected a CAD file", path=path)
    if not path.is_file():
        raise CadFileError("file not found", path=path)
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


def render_block(data: dict[str, Any], warnings: list[str], console) -> None:
    from rich.table import Table

    b = data["block"]
    console.print(f"[bold]{b['name']}[/bold] ({data['reader']}): {len(b['joints'])} joints, "
                  f"{len(data['welds'])} welds, {b['weld_length_mm']:,.1f} mm of weld, {b['plates']} plates")
    t = Table("weld", "joint", "pos", "segments", "length (mm)", "declared (mm)", "line")
    for w in data["welds"]:
        kinds = "+".join(s["kind"] for s in w["segments"])
        t.add_row(w["id"], w["joint"], w["position"], kinds, f"{w['length_mm']:,.1f}",
                  "—" if w["declared_length_mm"] is None else f"{w['declared_length_mm']:,.1f}", str(w["line"] or ""))
    console.print(t)
    for msg in warnings:
        console.print(f"[yellow]warning:[/yellow] {msg}")


__all__ = ["reader_for_file", "read_cad_file", "block_report", "render_block", "UserInputError"]
