"""The texts of the studio's panels: a teaching point, a jog's result, the message window.

Pure functions of the studio's plain objects (Markdown, as viser's ``add_markdown`` shows it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable

import numpy as np

if TYPE_CHECKING:
    from olp_studio.jog import JogResult
    from olp_studio.points import TeachPoint


MAX_COLLISIONS_SHOWN = 6
"""A point's panel lists at most this many of its seam's contacts (fr65's worst seam has 33)."""


def _num(v: float, digits: int = 1) -> str:
    s = f"{v:.{digits}f}"
    return "0." + "0" * digits if s in ("-0." + "0" * digits,) else s


def point_lines(p: "TeachPoint") -> list[tuple[str, str]]:
    """The panel of a teaching point as (label, value) rows, units in the values."""
    x, y, z = p.position_mm
    r, pi, yw = p.rpy_deg
    rows = [
        ("seam", p.seam),
        ("point", f"{p.name} ({p.role})"),
        ("robot", p.robot or "none (manual welding)"),
        ("class", p.geometry_class),
        ("torch case", "none" if p.torch_case is None else str(p.torch_case)),
        ("position", f"x {_num(x)} mm, y {_num(y)} mm, z {_num(z)} mm"),
        ("orientation", f"roll {_num(r)} deg, pitch {_num(pi)} deg, yaw {_num(yw)} deg"),
    ]
    if p.joints is not None:
        rows.append(("joints", ", ".join(f"{n} {_num(v, 2)} {u}"
                                         for n, v, u in zip(p.joint_names, np.asarray(p.joints), p.joint_units))))
    rows.append(("joints from", p.joints_text or "not solved"))
    rows.append(("reachable", {True: "yes", False: "no", None: "not checked"}[p.reachable] + f" — {p.reach_text}"))
    if p.collisions:
        shown = p.collisions[:MAX_COLLISIONS_SHOWN]
        more = len(p.collisions) - len(shown)
        rows.append(("collision", "; ".join(shown) + (f"; … and {more} more on this seam (artifacts/check.json)"
                                                     if more else "")))
    else:
        rows.append(("collision", "none found by the check"))
    return rows


def point_markdown(p: "TeachPoint") -> str:
    """The teaching-point panel as Markdown (one line per row)."""
    return "\n\n".join(f"**{k}**: {v}" for k, v in point_lines(p))


def jog_markdown(robot: str, names: list[str], units: list[str], r: "JogResult", tcp_world_mm: np.ndarray,
                 frame: str, tcp_in_frame_mm: np.ndarray) -> str:
    """The jog readout: the TCP in {W} and in the jog frame (mm, deg), the configuration,
    the IK branch, singularity and limits."""
    from olp_core.geometry.rotations import rpy_deg_from_matrix

    def pose(t: np.ndarray) -> str:
        r_, p_, y_ = rpy_deg_from_matrix(t[:3, :3])
        return (f"x {_num(t[0, 3])} mm, y {_num(t[1, 3])} mm, z {_num(t[2, 3])} mm, "
                f"roll {_num(r_)} deg, pitch {_num(p_)} deg, yaw {_num(y_)} deg")

    lines = [f"**{robot}** {'ok' if r.ok else 'not moved'}{': ' + r.message if r.message else ''}",
             f"**TCP in world**: {pose(tcp_world_mm)}",
             f"**TCP in {frame}**: {pose(tcp_in_frame_mm)}",
             "**joints**: " + ", ".join(f"{n} {_num(v, 2)} {u}" for n, v, u in zip(names, r.q, units))]
    if r.branches is not None:
        chosen = "-" if r.branch is None else r.branch
        current = "-" if r.current_branch is None else r.current_branch
        lines.append(f"**IK**: {r.branches} branch(es) of 8, {r.inside_limits} inside the limits; chosen {chosen}, "
                     f"current {current}")
    sing = "nan" if not np.isfinite(r.singularity) else f"{r.singularity:.4f}"
    lines.append(f"**singularity measure**: {sing}{' (singular)' if r.singular else ''}")
    lines.append("**limits**: " + ("; ".join(r.near_limits) if r.near_limits else "every joint clear of its limits"))
    return "\n\n".join(lines)


def messages_markdown(warnings: Iterable[str], limit: int = 200) -> str:
    """The message window: the run's warnings and problems, numbered, at most ``limit``."""
    items = list(warnings)
    if not items:
        return "No warnings."
    shown = [f"{i}. {w}" for i, w in enumerate(items[:limit], start=1)]
    if len(items) > limit:
        shown.append(f"… and {len(items) - limit} more (summary.json)")
    return "\n".join(shown)
