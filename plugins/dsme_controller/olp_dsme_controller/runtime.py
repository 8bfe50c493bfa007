"""What one program run produces and how it stops: samples, touch records, runtime errors,
and the controller's constants (5 ms interpolation, acceleration, tip allowance).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

from olp_core.motion.trajectory import INTERPOLATION_S

class Sample(NamedTuple):
    """The robot's state at one 16 ms sample.

    ``joints``: URDF joint values (deg; mm for the gantry's linear axes); ``tcp``:
    x, y, z (mm) and roll, pitch, yaw (deg) of the TCP in {W}; ``arc_on``; ``line``:
    the program line (1-based line of the ``.pgm`` file) being executed.
    """

    joints: tuple[float, ...]
    tcp: tuple[float, float, float, float, float, float]
    arc_on: bool
    line: int


class ProgramRuntimeError(Exception):
    """An error that stops a running program, at a line of its ``.pgm`` file."""

    def __init__(self, code: str, message: str, *, line: int | None, file: str | None = None,
                 instruction: int | None = None) -> None:
        self.code, self.message, self.line, self.file = code, message, line, file
        self.instruction = instruction
        """The instruction number (``003``) of the failing line, when known."""
        where = f"{file}:{line}: " if file and line else (f"line {line}: " if line else "")
        super().__init__(f"{where}{message}")



class Stopped(Exception):
    """The stop event was set: the run ends where it is."""


@dataclass
class TouchRecord:
    """One executed RTOUCH.

    ``found_mm``: search distance to the contact on the real block; ``nominal_mm``: to
    the contact on the CAD block; ``deviation_mm``: the deviation the controller found,
    δ = (c − p1)·d against the reference point p1 of the last A52 point (``reference``
    ``"a52"``) or found − nominal (``"cad"``) before any A52 point; ``cad_deviation_mm``:
    found − nominal; ``injected_mm``: the emulator's injected offset seen along d. mm.
    """

    line: int
    register: str
    direction: tuple[float, float, float]
    found_mm: float | None
    nominal_mm: float | None
    deviation_mm: float | None
    reference: str
    cad_deviation_mm: float | None
    injected_mm: float | None



TICK_S = INTERPOLATION_S
"""Interpolation period of the controller, s (seed 1 §3): 0.005."""
TOOL_ACCEL_MM_S2 = 2000.0
"""TCP acceleration of linear and circular moves, mm/s²."""
TIP_CONTACT_MM = 10.0
"""The torch tip (the last 20 mm, radius 8 mm) may touch plates while the TCP is this close
to one, mm: the nozzle at a seam or a touch point is not a crash; any other contact is."""
MAX_REPORTED_COLLISIONS = 200
"""Collisions kept in a run's report in ``report`` mode (the first per program line)."""
CONTROLLER_SINGULAR_FRACTION = 0.5
"""The controller's singularity stop, as a fraction of the checker's ``singular_below``."""


def error_from_unreachable(exc: Any, what: str, line: int | None, file: str) -> ProgramRuntimeError:
    """The :class:`ProgramRuntimeError` (``joint_limit`` or ``unreachable``) for an
    :class:`~olp_core.errors.UnreachableError` ``exc`` met by the instruction ``what``."""
    code = "joint_limit" if getattr(exc, "reason", "") == "joint_limit" else "unreachable"
    reason = getattr(exc, "reason", "out_of_reach")
    return ProgramRuntimeError(code, f"{what}: {reason.replace('_', ' ')}: {exc}", line=line, file=file)
