"""Per-seam re-planning: the checker's choices, made again on the program the controller runs.

At a seam's approach (a joint move followed by Cartesian moves) the controller plans the
seam once on its nominal points (``P00`` = 0) with the core's
:class:`~olp_core.simulate.ProgramSimulator`: the gantry mode (hold at the seam's station /
track at its heading), the station rule, and the IK branch and wrist turns that carry the
whole seam; the via points before it are placed as the checker places them
(:meth:`~olp_core.simulate.ProgramSimulator.via_configuration`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from olp_dsme_controller.run_state import RunState

_JOINT = ("GMOVJ", "RMOVJ")
_CARTESIAN = ("RMOVL", "RMOVC", "RTOUCH", "RIMOV")
_SEAM_END = ("GMOVJ", "RMOVJ", "RHOME", "END", "PSET")


class PlanPoint:
    """A teaching point as the checker's simulator reads it (nominal: ``P00`` = 0)."""

    def __init__(self, position: Any, rpy_deg: Any, role: str) -> None:
        self.position = tuple(float(v) for v in position)
        self.rpy_deg = tuple(float(v) for v in rpy_deg)
        self.role = role


class PlanProgram:
    """The teaching points of a program for :class:`~olp_core.simulate.ProgramSimulator`."""

    def __init__(self) -> None:
        self.points: dict[str, PlanPoint] = {}

    def point(self, name: str) -> PlanPoint:
        return self.points[name]


class SeamPlans:
    """The per-seam choices of the checker (:mod:`olp_core.simulate`): at a
    seam's approach (a joint move followed by Cartesian moves) the gantry mode (hold at
    the seam's station / track at its heading) and the IK branch and wrist turns that
    carry the whole seam, planned once on the nominal points; the via points before it
    as the checker places them (:meth:`ProgramSimulator.via_configuration`).
    """

    def __init__(self, it: "RunState") -> None:
        from olp_core.simulate import program_simulator

        self.it = it
        self.ins = list(it.program.pgm.instructions)
        self.sim = program_simulator(it.k.solver, it.planner, it.k.settings)
        self.starts = {i for i in range(len(self.ins)) if self._is_seam_start(i)}
        self.plans: dict[int, Any] = {}
        self.base_rule = it.k.solver.gantry
        self.rules: dict[int, Any] = {}
        """Per tracking seam: the station rule the plan chose (the gantry follows the TCP on it)."""

    def _is_seam_start(self, i: int) -> bool:
        if self.ins[i].mnemonic not in _JOINT:
            return False
        j = i + 1
        while j < len(self.ins) and self.ins[j].mnemonic not in _SEAM_END:
            if self.ins[j].mnemonic in ("RMOVL", "RMOVC"):
                return True
            j += 1
        return False

    def _nominal(self, name: str, role: str, prog: PlanProgram) -> None:
        it = self.it
        if name not in it.rule or name not in it.rpy:
            raise KeyError(name)
        if name not in prog.points or prog.points[name].role in ("approach", "retreat"):
            prog.points[name] = PlanPoint(it.rule[name].position_mm((0.0, 0.0, 0.0)), it.rpy[name].rpy_deg, role)

    def plan(self, i: int) -> Any:
        """The checker's :class:`SeamResult` for the seam starting at instruction ``i``
        (None when it cannot be planned, e.g. a move in the tool frame)."""
        if i in self.plans:
            return self.plans[i]
        from olp_core.domain.program import Step

        self.plans[i] = None
        prog = PlanProgram()
        steps: list[Any] = []
        block = [self.ins[i]]
        j = i + 1
        while j < len(self.ins) and self.ins[j].mnemonic not in _SEAM_END:
            block.append(self.ins[j])
            j += 1
        arc_on = next((k for k, x in enumerate(block) if x.mnemonic == "ARCON"), None)
        arc_off = next((k for k, x in enumerate(block) if x.mnemonic == "ARCOF"), len(block))
        start_k = None
        if arc_on is not None:
            start_k = max((k for k in range(arc_on) if block[k].mnemonic == "RMOVL"), default=None)
        last_weld = max((k for k in range(len(block)) if block[k].mnemonic in ("RMOVL", "RMOVC")
                         and arc_on is not None and arc_on < k < arc_off), default=None)
        try:
            for k, x in enumerate(block):
                a = x.args()
                m = x.mnemonic
                if k == 0:
                    self._nominal(a["point"], "approach", prog)
                    steps.append(Step(kind="move_joint", point=a["point"], speed_pct=a["speed_pct"], seam="s"))
                elif m in ("RMOVL", "RMOVC"):
                    weld = arc_on is not None and arc_on < k < arc_off
                    role = ("start" if k == start_k else ("end" if k == last_weld else "mid") if weld
                            else ("retreat" if k > arc_off else "approach"))
                    self._nominal(a["point"], role, prog)
                    if m == "RMOVC":
                        self._nominal(a["via"], "mid" if weld else role, prog)
                        steps.append(Step(kind="move_circular", point=a["point"], via=a["via"],
                                          speed_mm_s=a["speed_mm_s"], seam="s"))
                    else:
                        steps.append(Step(kind="move_linear", point=a["point"], speed_mm_s=a["speed_mm_s"], seam="s"))
                elif m == "RTOUCH":
                    d = [a["dir_x"], a["dir_y"], a["dir_z"]]
                    n = sum(c * c for c in d) ** 0.5
                    steps.append(Step(kind="touch", direction=tuple(c / n for c in d), distance_mm=a["distance_mm"],
                                      speed_mm_s=a["speed_mm_s"], seam="s"))
                elif m == "RIMOV":
                    if a["frame"] == "TOOL":
                        return None
                    steps.append(Step(kind="shift", offset_mm=(a["dx_mm"], a["dy_mm"], a["dz_mm"]),
                                      speed_mm_s=a["speed_mm_s"], seam="s"))
                elif m in ("ARCON", "ARCOF"):
                    steps.append(Step(kind="arc_on" if m == "ARCON" else "arc_off", seam="s"))
                else:
                    return None
        except (KeyError, ValueError):
            return None
        self.prog = prog
        res = self.sim.plan_seam("s", steps, prog, self.it.q)
        if res.mode in ("hold", "track", "floor"):
            self.plans[i] = res
        if res.mode == "track":
            self.rules[i] = self.sim.station_rule_of(prog.point(block[0].args()["point"]), res.q_approach)
        return self.plans[i]

    def use_rule(self, i: int | None) -> None:
        """Put the gantry on the station rule of the seam starting at ``i`` (None: the default rule)."""
        if self.base_rule is not None:
            self.it.k.solver.gantry = self.rules.get(i, self.base_rule) if i is not None else self.base_rule

    def _next_seam(self, i: int) -> int | None:
        """The seam start reached from the via point at ``i`` through via points only."""
        j = i + 1
        while j < len(self.ins) and self.ins[j].mnemonic in ("GMOVJ", "PSET") and j not in self.starts:
            j += 1
        return j if j in self.starts else None

    def joint_target(self, i: int) -> Any:
        """The configuration for the joint move at instruction ``i`` the checker would use, or None."""
        it = self.it
        if i in self.starts:
            res = self.plan(i)
            return None if res is None else it.np.asarray(res.q_approach, float)
        name = self.ins[i].args()["point"]
        if name not in it.rule or name not in it.rpy:
            return None
        pt = PlanPoint(it.rule[name].position_mm(it.ex.registers.get("P00", (0.0, 0.0, 0.0))),
                       it.rpy[name].rpy_deg, "via")
        after_seam = i > 0 and self.ins[i - 1].mnemonic in _CARTESIAN + ("ARCOF",)
        k = None if after_seam else self._next_seam(i)
        res = self.plan(k) if k is not None else None
        below = it.q if res is None else res.q_approach
        return self.sim.via_configuration(pt, below, it.q)

    def gantry_mode(self, i: int) -> dict[str, Any] | None:
        """The Cartesian moves' gantry mode of the seam starting at ``i`` (None: no plan)."""
        if i not in self.starts or self.plan(i) is None or not self.it.k.gantry_axes:
            return None
        res = self.plans[i]
        if res.mode == "hold":
            return {"hold_gantry": True}
        return {"heading_deg": float(res.q_approach[3])}
