"""The robot-program database of simple geometries (seed 1 §4.2).

"The programs for these simple geometries have already been created and saved in the
robot program database ... the robot programs required for the respective simple
geometries are selected from the database and combined together." Here each simple
geometry has a :class:`Template` that turns one seam's neutral steps (see
:mod:`olp_core.planning`) into DSME instructions, checking that the steps have the shape
the geometry allows:

==================  =======  ===========================  ===========================
geometry            touch    weld motions                 notes
==================  =======  ===========================  ===========================
horizontal line     yes      RMOVL                        web and base plate touched
horizontal curve    yes      RMOVL, RMOVC                 continuous (PL=1) inside
vertical line       yes      RMOVL                        V-position conditions (weave)
scallop             no       RMOVL, RMOVC                 continuous (PL=1) inside
hole                no       RMOVC                        arcs through their mid points
spot                no       none                         ARCON, dwell, ARCOF
==================  =======  ===========================  ===========================

Every seam's block of instructions starts with ``PSET P00 0 0 0`` (clear the touch
shift), then ``RMOVJ`` to the approach point, the touch group ``RMOVL`` / ``RTOUCH`` /
``RIMOV`` / ``RTOUCH`` (when the template touches), ``RMOVL`` to the start, ``ARCON``, the
weld moves, ``ARCOF`` and ``RMOVL`` to the retreat point.
"""

from __future__ import annotations

from dataclasses import dataclass

from olp_core.domain import Step, WeldingConditions
from olp_core.domain.seam import GeometryClass
from olp_core.errors import UserInputError
from olp_dsme_controller.program import format_compact, format_speed

Op = tuple[str, tuple[str, ...]]
"""An instruction before numbering: mnemonic and operand tokens."""

TOUCH_REGISTER = "P00"


@dataclass(frozen=True)
class Template:
    """The program template of one simple geometry.

    ``weld_motions``: neutral step kinds allowed between ``arc_on`` and ``arc_off``;
    ``inner_pl``: positioning level of weld points other than the last (1 = pass through
    without stopping, 0 = stop); ``condition_position``: the welding position used to look
    the conditions up (``None``: the seam's own); ``dwell_s``: dwell after ``ARCON`` for
    a spot, s.
    """

    geometry: GeometryClass
    title: str
    touches: bool
    weld_motions: frozenset[str]
    inner_pl: int = 0
    condition_position: str | None = None
    dwell_s: float = 0.0


TEMPLATES: dict[GeometryClass, Template] = {
    t.geometry: t
    for t in (
        Template(GeometryClass.HORIZONTAL_LINE, "horizontal line", True, frozenset({"move_linear"})),
        Template(GeometryClass.HORIZONTAL_CURVE, "horizontal curve", True, frozenset({"move_linear", "move_circular"}),
                 inner_pl=1),
        Template(GeometryClass.VERTICAL_LINE, "vertical line", True, frozenset({"move_linear"}),
                 condition_position="V"),
        Template(GeometryClass.SCALLOP, "scallop", False, frozenset({"move_linear", "move_circular"}), inner_pl=1),
        Template(GeometryClass.HOLE, "hole", False, frozenset({"move_circular"}), inner_pl=1),
        Template(GeometryClass.SPOT, "spot", False, frozenset(), dwell_s=1.0),
    )
}


def template_for(geometry: GeometryClass | str) -> Template:
    """The template of a simple geometry."""
    return TEMPLATES[GeometryClass(geometry)]


def template_from_steps(steps: list[Step]) -> Template:
    """A template guessed from the steps alone (when no seam set is at hand): a curve when
    the weld has a circular move, a spot when it has no move, else a horizontal line."""
    kinds = _weld_kinds(steps)
    if not kinds:
        return TEMPLATES[GeometryClass.SPOT]
    if "move_circular" in kinds:
        return TEMPLATES[GeometryClass.HORIZONTAL_CURVE]
    return TEMPLATES[GeometryClass.HORIZONTAL_LINE]


def _weld_kinds(steps: list[Step]) -> set[str]:
    on = [i for i, s in enumerate(steps) if s.kind == "arc_on"]
    off = [i for i, s in enumerate(steps) if s.kind == "arc_off"]
    if not on or not off:
        return set()
    return {s.kind for s in steps[on[0] + 1: off[0]]}


def arcon_operands(condition: int, conditions: WeldingConditions | None) -> tuple[str, ...]:
    """``C01`` (standard program) or ``C01 A=260.0 V=29.5 S=6.0 F=9.5 W=0.0`` (job program)."""
    ops = [f"C{condition:02d}"]
    if conditions is not None:
        ops += [f"A={conditions.current_a:.1f}", f"V={conditions.voltage_v:.1f}", f"S={conditions.speed_mm_s:.1f}"]
        if conditions.wire_feed_m_min is not None:
            ops.append(f"F={conditions.wire_feed_m_min:.1f}")
        ops.append(f"W={conditions.weave_mm:.1f}")
    return tuple(ops)


def seam_instructions(template: Template, seam_id: str, steps: list[Step], *, condition: int,
                      conditions: WeldingConditions | None, fill_conditions: bool) -> list[Op]:
    """The DSME instructions of one seam's neutral steps.

    Parameters
    ----------
    template : the seam's simple-geometry template.
    seam_id : for error messages.
    steps : the seam's steps, in order (all with ``seam == seam_id``).
    condition : the welding-condition number of ``ARCON``.
    conditions : the welding conditions; their speed (mm/s) sets the weld moves' ``V``.
    fill_conditions : write the values into ``ARCON`` (job program) or only ``Cnn``.

    Raises :class:`UserInputError` when the steps do not fit the template (a touch for a
    geometry that is not touched, a circular move on a line ...).
    """
    kinds = [s.kind for s in steps]
    if kinds.count("arc_on") != 1 or kinds.count("arc_off") != 1 or kinds.index("arc_on") > kinds.index("arc_off"):
        raise UserInputError(f"seam {seam_id}: expected one arc_on followed by one arc_off, found {kinds}")
    on, off = kinds.index("arc_on"), kinds.index("arc_off")
    if "touch" in kinds and not template.touches:
        raise UserInputError(f"seam {seam_id}: the {template.title} template does not touch-sense, "
                             "but the plan has touch steps")
    weld = steps[on + 1: off]
    for s in weld:
        if s.kind not in template.weld_motions:
            raise UserInputError(f"seam {seam_id}: the {template.title} template welds with "
                                 f"{', '.join(sorted(template.weld_motions)) or 'no motion'}, found {s.kind}")
    weld_speed = conditions.speed_mm_s if conditions is not None else None
    ops: list[Op] = [("PSET", (TOUCH_REGISTER, "0", "0", "0"))]
    for i, s in enumerate(steps):
        inside = on < i < off
        if s.kind == "move_joint":
            ops.append(("RMOVJ", (s.point, f"V={format_speed(s.speed_pct or 30.0)}(%)", "PL=0")))
        elif s.kind in ("move_linear", "move_circular"):
            speed = weld_speed if (inside and weld_speed is not None) else s.speed_mm_s
            if speed is None:
                raise UserInputError(f"seam {seam_id}: a {s.kind} step has no speed")
            pl = (template.inner_pl if i < off - 1 else 0) if inside else 0
            targets = (s.via, s.point) if s.kind == "move_circular" else (s.point,)
            ops.append(("RMOVC" if s.kind == "move_circular" else "RMOVL",
                        (*targets, f"V={format_speed(speed)}", f"PL={pl}")))
        elif s.kind == "touch":
            d = s.direction
            ops.append(("RTOUCH", (f"V={format_speed(s.speed_mm_s or 35.0)}", f"X{format_compact(d[0])}",
                                   f"Y{format_compact(d[1])}", f"Z{format_compact(d[2])}",
                                   f"L{format_compact(s.distance_mm, 1)}", TOUCH_REGISTER)))
        elif s.kind == "shift":
            x, y, z = s.offset_mm
            ops.append(("RIMOV", (f"V={format_speed(s.speed_mm_s or 30.0)}", f"x={format_compact(x, 1)}",
                                  f"y={format_compact(y, 1)}", f"z={format_compact(z, 1)}", "CRD=BASE")))
        elif s.kind == "arc_on":
            ops.append(("ARCON", arcon_operands(condition, conditions if fill_conditions else None)))
            if template.dwell_s > 0 and not weld:
                # a spot: hold the arc at the point (a zero-length move with a dwell)
                prev = next((p for p in reversed(steps[:i]) if p.point), None)
                if prev is not None:
                    ops.append(("RMOVL", (prev.point, f"V={format_speed(prev.speed_mm_s or 80.0)}", "PL=0",
                                          f"D{format_compact(template.dwell_s, 1)}")))
        elif s.kind == "arc_off":
            ops.append(("ARCOF", ()))
        else:
            raise UserInputError(f"seam {seam_id}: step kind {s.kind!r} cannot occur inside a seam")
    return ops
