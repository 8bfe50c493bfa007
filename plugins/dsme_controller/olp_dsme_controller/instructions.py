"""The interpreter loop: the instructions of a program, one after the other, as motions.

:func:`run_program` executes ``Execution.program`` instruction by instruction on a
:class:`~olp_dsme_controller.run_state.RunState` and yields every 16 ms
:class:`~olp_dsme_controller.runtime.Sample`; the semantics of each instruction are listed
in :mod:`olp_dsme_controller.interpreter`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Iterator

from olp_dsme_controller.run_state import RunState
from olp_dsme_controller.runtime import ProgramRuntimeError, Sample, Stopped, TouchRecord, error_from_unreachable

if TYPE_CHECKING:
    from olp_dsme_controller.controller import Execution


def run_program(ex: "Execution") -> Iterator[Sample]:
    """Execute ``ex.program`` instruction by instruction; yield every 16 ms sample.

    Raises
    ------
    ProgramRuntimeError
        At the line of the instruction that failed (the samples up to the failure
        have been yielded).
    """
    it = RunState(ex)
    it.line = ex.program.pgm.instructions[0].line if ex.program.pgm.instructions else 1
    yield it.sample(it.q)  # t = 0
    it.next_sample = 1
    try:
        for i, ins in enumerate(ex.program.pgm.instructions):
            it.index = i
            it.line = ins.line or ins.number
            it.check_stop()
            if ins.mnemonic not in ("RIMOV", "RTOUCH", "PSET", "GETP"):
                it.after_touch = False
            try:
                yield from execute_instruction(it, ins)
            except ProgramRuntimeError as exc:
                exc.instruction = ins.number
                yield from it.final_samples()  # the robot stands where its last move ended
                raise
            ex.lines_executed += 1
            if ins.mnemonic == "END":
                break
        yield from it.final_samples()
    except Stopped:
        return
    finally:
        ex.registers = dict(ex.registers)


def execute_instruction(it: RunState, ins: Any) -> Iterator[Sample]:
    """Execute one :class:`~olp_dsme_controller.standard.Instruction`; yield the samples of its motion."""
    np = it.np
    m = ins.mnemonic
    a = ins.args()
    ex = it.ex
    what = f"{m} {a.get('point', '')}".strip()
    if m == "RHOME":
        it.seam_gantry = None
        it.seams.use_rule(None)
        home = np.asarray(it.k.home(), float)
        q1 = home.copy()
        if a["home"] != 1 and it.k.gantry_axes:  # HF=2..: the arm's home, the gantry stays
            q1[:it.k.gantry_axes] = it.q[:it.k.gantry_axes]
        yield from it.joint_move(q1, a["speed_pct"], "RHOME")
    elif m == "PSET":
        ex.registers[a["register"]] = (a["x_mm"], a["y_mm"], a["z_mm"])
    elif m == "GETP":
        t = it.k.tcp(it.q)
        off = np.array([a["dx_mm"], a["dy_mm"], a["dz_mm"]])
        if a["frame"] == "TOOL":
            off = t[:3, :3] @ off
        ex.registers[a["register"]] = tuple(float(v) for v in t[:3, 3] + off)
    elif m in ("GMOVJ", "RMOVJ"):
        target = it.point_pose(a["point"])
        it.seams.use_rule(None)
        q1 = it.seams.joint_target(it.index)
        it.seam_gantry = it.seams.gantry_mode(it.index)
        if q1 is None:
            q1 = joint_target(it, target, gantry=(m == "GMOVJ"), what=what)
        yield from it.joint_move(q1, a["speed_pct"], what)
        it.seams.use_rule(it.index)
        it.moved_to(a["point"])
    elif m == "RMOVL":
        yield from it.linear_to(it.point_pose(a["point"]), a["speed_mm_s"], what)
        it.moved_to(a["point"])
        if a.get("dwell_s"):
            yield from it.dwell(a["dwell_s"])
    elif m == "RMOVC":
        yield from it.circular_to(it.point_pose(a["via"]), it.point_pose(a["point"]), a["speed_mm_s"],
                                  f"RMOVC {a['via']} {a['point']}")
        it.moved_to(a["point"])
        if a.get("dwell_s"):
            yield from it.dwell(a["dwell_s"])
    elif m == "RTOUCH":
        yield from touch_search(it, a)
    elif m == "RIMOV":
        t0 = it.k.tcp(it.q)
        off = np.array([a["dx_mm"], a["dy_mm"], a["dz_mm"]])
        if a["frame"] == "TOOL":
            off = t0[:3, :3] @ off
        target = t0.copy()
        target[:3, 3] += off
        it.touching = True  # the back-off of a touch search: still sensing
        try:
            yield from it.linear_to(target, a["speed_mm_s"], "RIMOV")
        finally:
            it.touching = False
    elif m == "ARCON":
        it.arc = True
        if len(ex.arcs) < 10000:
            ex.arcs.append({"line": it.line, **{k: v for k, v in a.items()}})
    elif m == "ARCOF":
        it.arc = False
    elif m == "END":
        return
    else:  # the parser knows more mnemonics than this controller executes
        raise ProgramRuntimeError("unknown_instruction", f"instruction {m} is not executable", line=it.line,
                                  file=it.file)


def joint_target(it: RunState, target: Any, *, gantry: bool, what: str) -> Any:
    """The controller values reaching TCP pose ``target`` (4×4, mm, {W}) by IK, nearest the
    current ones; ``gantry``: the head turns to the target's torch heading (GMOVJ)."""
    from olp_core.errors import UnreachableError

    np = it.np
    k = it.k
    solver = k.solver
    try:
        if k.gantry_axes:
            # GMOVJ: the head turns to the target's torch heading; RMOVJ keeps the heading.
            # Both put the gantry on the station rule's position for the target (the rule
            # the checker plans with), the arm reaches the point.
            heading = solver.gantry.heading_deg(target[:3, 2], previous_deg=float(it.q[3])) if gantry \
                else float(it.q[3])
            return solver.solve(target, q_near=it.q, heading_deg=heading).best
        sols = solver.ik.solve(solver.base_world @ target, it.q, None)
        inside = [q for q in sols.q if solver.within_limits(q)]
        if not inside:
            raise UnreachableError("every solution is outside the cell's axis ranges", "joint_limit")
        return np.asarray(inside[0])
    except UnreachableError as exc:
        raise error_from_unreachable(exc, what, it.line, it.file) from None


def touch_search(it: RunState, a: dict[str, Any]) -> Iterator[Sample]:
    """RTOUCH with operand values ``a``: search along the direction up to the contact with
    the real block (at most ``L`` mm), set the register, record the touch."""
    np = it.np
    ex = it.ex
    d = np.array([a["dir_x"], a["dir_y"], a["dir_z"]], float)
    d /= np.linalg.norm(d)
    length = float(a["distance_mm"])
    t0 = it.k.tcp(it.q)
    if ex.world is None:
        raise ProgramRuntimeError("touch", "RTOUCH needs the block geometry: send the block to the controller "
                                  "before running a touch-sensing program", line=it.line, file=it.file)
    res = ex.world.touch(t0[:3, 3], d, length)
    travel = res.found_mm if res.found_mm is not None else length
    target = t0.copy()
    target[:3, 3] += travel * d
    it.touching = True
    try:
        yield from it.linear_to(target, a["speed_mm_s"], "RTOUCH")
    finally:
        it.touching = False
    it.after_touch = True
    if res.found_mm is None:
        raise ProgramRuntimeError("touch", f"RTOUCH found no plate within {length:g} mm along "
                                  f"({d[0]:g}, {d[1]:g}, {d[2]:g})", line=it.line, file=it.file)
    reg = a["register"]
    old = np.array(ex.registers.get(reg, (0.0, 0.0, 0.0)), float)
    contact = t0[:3, 3] + res.found_mm * d
    if it.a52_ref is not None:  # δ = (c − p1)·d replaces the register's component along d
        delta = float((contact - it.a52_ref) @ d)
        reference = "a52"
    else:  # no A52 point reached yet: measure against the CAD contact
        delta = res.deviation_mm if res.deviation_mm is not None else float(old @ d)
        reference = "cad"
    ex.registers[reg] = tuple(float(v) for v in old + (delta - float(old @ d)) * d)
    ex.touches.append(TouchRecord(line=it.line, register=reg, direction=tuple(float(v) for v in d),
                                  found_mm=round(res.found_mm, 4),
                                  nominal_mm=None if res.nominal_mm is None else round(res.nominal_mm, 4),
                                  deviation_mm=round(delta, 4), reference=reference,
                                  cad_deviation_mm=None if res.deviation_mm is None else round(res.deviation_mm, 4),
                                  injected_mm=None if res.injected_mm is None else round(res.injected_mm, 4)))
