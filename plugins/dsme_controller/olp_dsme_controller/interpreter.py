"""The DSME robot-language interpreter: runs a standard (or job) program on one robot.

This is the controller's own code path (seed 1 §3: kinematics, motion planning and
interpreter "identical to those of the real controller's"): instructions are turned
into motions by the shared motion library (:mod:`olp_core.motion`, 5 ms interpolation,
16 ms samples) with the shared kinematics (:mod:`olp_core.kinematics`, Pinocchio FK and
the analytic IK), and every 16 ms sample is yielded to the caller (the server's run
thread, which keeps the trace and streams the state).

Instruction semantics (the instruction set is documented in the plugin README):

===========  ==========================================================================
``RHOME``    joint move of the arm to the home configuration (``HF=1``: the model's
             home; ``HF=2``: the same arm home with the gantry axes where they are)
``GETP``     ``Pnn`` ← current TCP position + (dx, dy, dz) mm (``CRD=BASE``/``WORLD``:
             axes of {W}; ``CRD=TOOL``: axes of the tool)
``PSET``     ``Pnn`` ← (x, y, z) mm
``GMOVJ``    joint move of all axes to a teaching point: the gantry's heading turns to
             the point's torch direction and its station follows the rule of
             :mod:`olp_core.kinematics.gantry` (the checker's rule), the arm from the IK
``RMOVJ``    the same joint move keeping the gantry's heading (the gantry still goes to
             the station rule's position: the rule the checker plans every point with)
``RMOVL``    linear TCP move (orientation slerped) at V mm/s, trapezoidal; the gantry
             follows the TCP on the station rule (its start offset fading out along
             the move); ``D`` dwell s
``RMOVC``    circular TCP move through the mid point to the end point, likewise
``RTOUCH``   touch search along (X, Y, Z) for at most L mm at V mm/s, contact by ray
             casting against the real block; with p1 the reference point of the last
             A52 point moved to, δ = (c − p1)·d replaces the register's component along
             d (``P00``: the touch shift that A52 rules add to their points)
``RIMOV``    relative linear move by (x, y, z) mm (``CRD=BASE``/``WORLD``/``TOOL``)
``ARCON``    arc on with condition ``Cnn`` (and, in a job program, its values)
``ARCOF``    arc off
``END``      end of program
===========  ==========================================================================

Errors stop the program and carry the program line (:class:`ProgramRuntimeError`):
``undefined_point``, ``unreachable`` (out of reach or singular), ``joint_limit``,
``collision`` (when the collision world is available), ``touch`` (no plate within L),
``register`` (a register read before it was set).

The code lives in modules of one concern each; this module gathers their public names:

- :mod:`olp_dsme_controller.controller` — :class:`RobotController`, :class:`Execution`;
- :mod:`olp_dsme_controller.instructions` — the interpreter loop (:func:`run_program`);
- :mod:`olp_dsme_controller.run_state` — the 5 ms clock, the 16 ms sampler, the moves;
- :mod:`olp_dsme_controller.seam_plans` — per-seam re-planning with the checker's simulator;
- :mod:`olp_dsme_controller.controller_kinematics` — :class:`ControllerKinematics`;
- :mod:`olp_dsme_controller.collision_probe` — collisions along the run;
- :mod:`olp_dsme_controller.runtime` — :class:`Sample`, :class:`TouchRecord`,
  :class:`ProgramRuntimeError` and the controller's constants;
- :func:`~olp_dsme_controller.program_files.program_from_texts` parses a received program.
"""

from __future__ import annotations

from olp_dsme_controller.controller import Execution, RobotController
from olp_dsme_controller.controller_kinematics import ControllerKinematics
from olp_dsme_controller.instructions import run_program
from olp_dsme_controller.program_files import program_from_texts
from olp_dsme_controller.runtime import (
    CONTROLLER_SINGULAR_FRACTION,
    MAX_REPORTED_COLLISIONS,
    TICK_S,
    TIP_CONTACT_MM,
    TOOL_ACCEL_MM_S2,
    ProgramRuntimeError,
    Sample,
    TouchRecord,
)

__all__ = [
    "CONTROLLER_SINGULAR_FRACTION", "MAX_REPORTED_COLLISIONS", "TICK_S", "TIP_CONTACT_MM", "TOOL_ACCEL_MM_S2",
    "ControllerKinematics", "Execution", "ProgramRuntimeError", "RobotController", "Sample", "TouchRecord",
    "program_from_texts", "run_program",
]
