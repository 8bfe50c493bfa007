"""The printable work order: the floor drawn with every block where the workers put it, and
the table they carry — as a PDF page (A4 landscape), a PNG of the same page and a CSV.

:func:`write_work_order` receives plain types (the floor, keep-outs, gantry span, robot zones,
and per block its footprint in {O}, pose, nominal markers in {O}) and writes
``work_order.pdf``, ``.png`` and ``.csv`` into a folder. The bytes depend on the inputs only:
no creation date in the PDF, no software tag in the PNG, one bundled font (DejaVu Sans),
fixed page size and DPI, a fixed hash salt.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

from olp_floor.problem import Pose, Rect, RobotZone

PAGE_IN = (11.69, 8.27)  # A4 landscape, inches
PNG_DPI = 120


@dataclass(frozen=True)
class OrderEntry:
    """One block on the work order: its footprint and markers in {O} (mm), its pose, or
    ``reason`` instead of a pose when it does not fit."""

    name: str
    footprint_mm: tuple[tuple[float, float], ...]
    markers_mm: tuple[tuple[float, float], ...] = ()
    pose: Pose | None = None
    reason: str = ""
    fixed: bool = False


def to_world(points, pose: Pose) -> list[tuple[float, float]]:
    """Points of {O} in {W} at ``pose``, mm."""
    c, s = math.cos(math.radians(pose.rz_deg)), math.sin(math.radians(pose.rz_deg))
    return [(c * x - s * y + pose.x_mm, s * x + c * y + pose.y_mm) for x, y in points]


def table_rows(entries: list[OrderEntry]) -> list[list[str]]:
    """The work order's table: name, x mm, y mm, rotation deg, the markers M1..M3 in {W}
    (x, y mm), and what to do (placed, kept where the job puts it, or why it does not fit)."""
    rows = []
    for e in entries:
        if e.pose is None:
            rows.append([e.name, "", "", "", "", f"does not fit: {e.reason}"])
            continue
        ms = "; ".join(f"M{i + 1} ({x:.0f}, {y:.0f})" for i, (x, y) in enumerate(to_world(e.markers_mm, e.pose)))
        rows.append([e.name, f"{e.pose.x_mm:.0f}", f"{e.pose.y_mm:.0f}", f"{e.pose.rz_deg:.1f}", ms,
                     "as the job places it" if e.fixed else "place"])
    return rows


def csv_text(entries: list[OrderEntry]) -> str:
    """The table as CSV: one row per block, markers in {W} as separate columns (mm)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["block", "x_mm", "y_mm", "rz_deg", "m1_x_mm", "m1_y_mm", "m2_x_mm", "m2_y_mm", "m3_x_mm", "m3_y_mm",
                "status"])
    for e in entries:
        if e.pose is None:
            w.writerow([e.name] + [""] * 9 + [f"does not fit: {e.reason}"])
            continue
        ms = [f"{v:.1f}" for p in to_world(e.markers_mm, e.pose) for v in p]
        ms += [""] * (6 - len(ms))
        w.writerow([e.name, f"{e.pose.x_mm:.1f}", f"{e.pose.y_mm:.1f}", f"{e.pose.rz_deg:.3f}", *ms,
                    "fixed" if e.fixed else "placed"])
    return buf.getvalue()


def _figure(floor: Rect, keep_outs: list[Rect], gantry_x_mm: tuple[float, float] | None, zones: list[RobotZone],
            entries: list[OrderEntry], title: str):
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyArrow, Polygon, Rectangle

    fig = Figure(figsize=PAGE_IN)
    ax = fig.add_axes((0.06, 0.40, 0.90, 0.52))
    tab = fig.add_axes((0.03, 0.02, 0.94, 0.33))
    tab.axis("off")
    fig.text(0.5, 0.965, title, ha="center", va="center", fontsize=12, weight="bold")
    fw, fh = floor.x_max_mm - floor.x_min_mm, floor.y_max_mm - floor.y_min_mm
    ax.add_patch(Rectangle((floor.x_min_mm, floor.y_min_mm), fw, fh, fill=False, lw=1.5, ec="black"))
    colours = ("#dbe9f6", "#fde2c8", "#d9f0d3", "#eadcf0", "#f6f2c4")
    for i, z in enumerate(sorted(zones, key=lambda z: z.x_min_mm)):
        ax.add_patch(Rectangle((z.x_min_mm, floor.y_min_mm), z.x_max_mm - z.x_min_mm, fh, color=colours[i % 5],
                               alpha=0.5, lw=0))
        ax.text((z.x_min_mm + z.x_max_mm) / 2, floor.y_max_mm + 0.02 * fh, f"{z.robot} zone", ha="center",
                va="bottom", fontsize=7)
    if gantry_x_mm is not None:
        for x in gantry_x_mm:
            ax.axvline(x, color="grey", ls="--", lw=0.8)
        span = f"gantry span {gantry_x_mm[0]:.0f}..{gantry_x_mm[1]:.0f} mm"
        ax.text(gantry_x_mm[0], floor.y_min_mm - 0.05 * fh, span, fontsize=7, color="grey", va="top")
    for k in keep_outs:
        ax.add_patch(Rectangle((k.x_min_mm, k.y_min_mm), k.x_max_mm - k.x_min_mm, k.y_max_mm - k.y_min_mm,
                               hatch="///", fill=False, ec="red", lw=0.8))
        ax.text((k.x_min_mm + k.x_max_mm) / 2, (k.y_min_mm + k.y_max_mm) / 2, k.label or "keep out", ha="center",
                va="center", fontsize=6, color="red")
    scale = 0.04 * max(fw, fh)
    for e in entries:
        if e.pose is None:
            continue
        poly = to_world(e.footprint_mm, e.pose)
        ax.add_patch(Polygon(poly, closed=True, fill=True, fc="white", ec="navy", lw=1.0, alpha=0.9))
        cx, cy = sum(p[0] for p in poly) / len(poly), sum(p[1] for p in poly) / len(poly)
        ax.text(cx, cy, f"{e.name}\n({e.pose.x_mm:.0f}, {e.pose.y_mm:.0f}) {e.pose.rz_deg:.0f}°", ha="center",
                va="center", fontsize=7)
        a = math.radians(e.pose.rz_deg)
        ax.add_patch(FancyArrow(e.pose.x_mm, e.pose.y_mm, scale * math.cos(a), scale * math.sin(a),
                                width=scale * 0.08, color="navy", length_includes_head=True))
        for i, (mx, my) in enumerate(to_world(e.markers_mm, e.pose)):
            ax.plot([mx], [my], marker="+", color="darkgreen", ms=7, mew=1.2)
            ax.text(mx, my, f" M{i + 1}", fontsize=5, color="darkgreen", va="bottom")
    ax.set_xlim(floor.x_min_mm - 0.03 * fw, floor.x_max_mm + 0.03 * fw)
    ax.set_ylim(floor.y_min_mm - 0.12 * fh, floor.y_max_mm + 0.10 * fh)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x mm (gantry axis)", fontsize=8)
    ax.set_ylabel("y mm", fontsize=8)
    ax.tick_params(labelsize=7)
    rows = table_rows(entries)
    if rows:
        t = tab.table(cellText=rows, colLabels=["block", "x mm", "y mm", "rotation °", "markers in {W}, mm", "do"],
                      loc="upper center", cellLoc="left", colWidths=[0.12, 0.07, 0.07, 0.08, 0.40, 0.26])
        t.auto_set_font_size(False)
        t.set_fontsize(6 if len(rows) > 12 else 7)
    return fig


def write_work_order(folder: Path, floor: Rect, keep_outs: list[Rect], zones: list[RobotZone],
                     entries: list[OrderEntry], gantry_x_mm: tuple[float, float] | None = None,
                     title: str = "Work order") -> list[Path]:
    """Write ``work_order.pdf``, ``work_order.png`` and ``work_order.csv`` into ``folder``
    (created when missing); returns their paths."""
    import matplotlib

    folder.mkdir(parents=True, exist_ok=True)
    rc = {"font.family": "DejaVu Sans", "svg.hashsalt": "olp", "pdf.fonttype": 42, "path.simplify": True,
          "hatch.linewidth": 0.5}
    with matplotlib.rc_context(rc):
        fig = _figure(floor, keep_outs, gantry_x_mm, zones, entries, title)
        pdf, png, csvp = folder / "work_order.pdf", folder / "work_order.png", folder / "work_order.csv"
        fig.savefig(pdf, format="pdf", metadata={"CreationDate": None, "ModDate": None, "Producer": None})
        fig.savefig(png, format="png", dpi=PNG_DPI, metadata={"Software": None})
    csvp.write_text(csv_text(entries), encoding="utf-8")
    return [pdf, png, csvp]
