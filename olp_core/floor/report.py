"""The report's ``floor`` section: per block of a floor its pose and where it came from,
its welds and its marker residual; the blocks left off and why."""

from __future__ import annotations

from typing import TYPE_CHECKING

from olp_core.sections import ReportSection, ReportTable, fmt

if TYPE_CHECKING:
    from olp_core.domain import Block, BlockMember


def _residual(m: "BlockMember") -> float | None:
    return max(m.residuals_mm) if m.residuals_mm else None


def _row(m: "BlockMember", on_floor: bool) -> list[str]:
    p = m.placement
    worst = _residual(m)
    return [m.name, m.pose_source if on_floor else "left off", fmt(p.x_mm), fmt(p.y_mm), fmt(p.rz_deg, 2),
            str(m.welds), fmt(m.weld_length_mm / 1000.0, 2), fmt(worst, 2), m.reason or ""]


def floor_sections(block: "Block") -> list[ReportSection]:
    """The ``floor`` section of a floor (a block with ``members``); none for a single block.
    Its data: ``blocks`` (name, pose_source, x_mm, y_mm, z_mm, rz_deg, welds,
    weld_length_m, max_residual_mm, calibration_ok) and ``left_off`` (name, reason)."""
    if not block.members and not block.left_off:
        return []
    rows = [_row(m, True) for m in block.members] + [_row(m, False) for m in block.left_off]
    welds = sum(m.welds for m in block.members)
    length_m = sum(m.weld_length_mm for m in block.members) / 1000.0
    caption = f"{len(block.members)} block(s) on the floor, {welds} welds, {length_m:,.2f} m"
    if block.left_off:
        caption += f"; {len(block.left_off)} left off: " + "; ".join(f"{m.name}: {m.reason}" for m in block.left_off)
    table = ReportTable(columns=["block", "pose from", "x mm", "y mm", "rz °", "welds", "weld m",
                                 "marker residual mm", "note"],
                        rows=rows, left=["pose from", "note"], caption=caption)
    data = {
        "blocks": [{"name": m.name, "pose_source": m.pose_source, "x_mm": m.placement.x_mm,
                    "y_mm": m.placement.y_mm, "z_mm": m.placement.z_mm, "rz_deg": m.placement.rz_deg,
                    "welds": m.welds, "weld_length_m": round(m.weld_length_mm / 1000.0, 4),
                    "max_residual_mm": _residual(m), "calibration_ok": m.calibration_ok} for m in block.members],
        "left_off": [{"name": m.name, "reason": m.reason, "residuals_mm": list(m.residuals_mm)}
                     for m in block.left_off],
    }
    return [ReportSection(key="floor", title="Floor", table=table, data=data,
                          style="warning" if block.left_off else "normal")]
