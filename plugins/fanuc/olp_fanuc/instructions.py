"""The instructions of a /MN line that a FANUC controller knows (FANUC digest §1.4–1.6).

:func:`instruction_problem` tells why the text of a non-motion /MN line is not one of
them. The catalogue holds the teach-pendant instructions the digest lists (frames,
registers, I/O, flow control, timers, messages), the ArcTool and SpotTool instructions
real exports carry (``Arc Start``, ``Weave``, ``Touch Offset``, ``Search Start``,
``SPOT[...]``, ``Track``), and every instruction the olp FANUC writer emits. A line that
starts with none of them — ``FROBNICATE 7`` — is refused by the controller's ASCII
loader (ASBN-092), so :func:`olp_fanuc.checks.check_program` reports it as an error.

Motion lines (``J``/``L``/``C``/``A``/``S`` and a position) are checked by
:func:`olp_fanuc.checks.motion_problem`; this module handles everything else.
"""

from __future__ import annotations

import re

_REGISTER = r"(?:R|PR|SR|AR|VR|DI|DO|RI|RO|GI|GO|AI|AO|UI|UO|SI|SO|F|M|TIMER|TIMER_OVERFLOW|PL|PAYLOAD|UFRAME|UTOOL)"

_HEADS: tuple[str, ...] = (
    # comments, remarks, the empty line (text "")
    r"!", r"//", r"--eg:",
    # frames, payload, overrides, collision detection
    r"UFRAME_NUM\s*=", r"UTOOL_NUM\s*=", r"OVERRIDE\s*=", r"COL\s+DETECT\b", r"COL\s+GUARD\s+ADJUST\b",
    r"JOINT_MAX_SPEED\[", r"LINEAR_MAX_SPEED\s*=", r"RSR\[", r"UALM\[", r"MESSAGE\[", r"PAYLOAD\[",
    # assignments to registers and I/O: R[1]=…, PR[1,2]=…, DO[1]=ON, TIMER[1]=START, $SYSVAR=…
    _REGISTER + r"\[", r"\$",
    # flow control
    r"LBL\[", r"JMP\s+LBL\[", r"CALL\b", r"RUN\b", r"IF\b", r"ELSE\b", r"ENDIF\b", r"SELECT\b", r"=", r"FOR\b",
    r"ENDFOR\b", r"WAIT\b", r"PAUSE\b", r"ABORT\b", r"END\b", r"ERROR_PROG\b", r"RESUME_PROG\b", r"MONITOR\b",
    r"LOCK\s+PREG\b", r"UNLOCK\s+PREG\b", r"SKIP\s+CONDITION\b", r"OFFSET\s+CONDITION\b",
    r"TOOL_OFFSET\s+CONDITION\b", r"VOFFSET\s+CONDITION\b", r"TIME\s+BEFORE\b", r"TIME\s+AFTER\b",
    r"DISTANCE\s+BEFORE\b", r"DIAGNOSTIC\b", r"PTH\b", r"STOP_TRACKING\b",
    # ArcTool
    r"Arc\s+Start\b", r"Arc\s+End\b", r"Weave\b", r"Track\b", r"Touch\s+Offset\b", r"Search\s+Start\b",
    r"Search\s+End\b", r"Arc\s+Sensor\b", r"Weld\s+Speed\b",
    # SpotTool
    r"SPOT\[", r"Pressure\b", r"Backup\b", r"Gun\b",
)
_KNOWN = re.compile(r"^(?:" + "|".join(_HEADS) + r")", re.IGNORECASE)
_WORD = re.compile(r"^\s*([^\s\[\]=(;,]+)")


def instruction_problem(text: str) -> str | None:
    """Why ``text`` (a /MN instruction that is not a motion, without its line number and
    final ``;``) is not an instruction the controller knows, or ``None`` when it is."""
    body = text.strip()
    if not body or _KNOWN.match(body):
        return None
    m = _WORD.match(body)
    head = m.group(1) if m else body[:20]
    shown = body if len(body) <= 40 else body[:37] + "..."
    return (f"unknown instruction {head!r} in {shown!r}: expected a motion (J, L, C P[n] ...), a comment '!...', "
            "a frame, register, I/O, flow (LBL, JMP, CALL, IF, WAIT, ...) or ArcTool/SpotTool instruction")
