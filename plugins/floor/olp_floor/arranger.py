"""The arranger ``packer``: the job's blocks packed on the cell's floor so the robots' weld is
balanced, the floor built with the core's :func:`olp_core.floor.place.placed_floor` (markers,
merge, layout check), and the printable work order written to ``arrange/``.

A job of several blocks has its floor frame = {W} (the core refuses a ``cell.placement``
then), so the robots' zones along the gantry's X are zones of the floor's X as they are.
Blocks with a ``placement`` in the job keep it; the others are packed around them.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Literal

from pydantic import Field, model_validator

from olp_core.errors import UserInputError
from olp_core.stages import Arranger, Options

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.domain import Block, BlockSet
    from olp_core.sections import ReportSection
    from olp_core.stages import ArrangeInputs

INFO_KEY = "packer"
"""The key of the floor block's ``info`` that holds the packer's figures (JSON)."""


class PackerOptions(Options):
    """Options of the ``packer`` arranger (mm, degrees, mm/s)."""

    rotation: Literal["steps90", "free"] = Field(
        default="steps90", description="steps90: 0/90/180/270°; free: also the angles that square a footprint")
    margin_mm: float = Field(default=200.0, ge=0, le=10000, description="clear gap between blocks and to keep-outs")
    edge_mm: float = Field(default=100.0, ge=0, le=10000,
                           description="clear gap kept to the floor's edges: room for the workers' placement "
                                       "error, which the markers measure (a block measured beyond the floor is "
                                       "refused by the layout check)")
    grid_mm: float = Field(default=10.0, gt=0, le=1000, description="the grid the boxes are placed on")
    exact: Literal["auto", "off"] = Field(
        default="auto", description="auto: CP-SAT's exact optimum too when at most 5 blocks are to be placed")
    exact_limit_s: float = Field(default=10.0, gt=0, le=3600,
                                 description="CP-SAT's deterministic time limit (its work units, about seconds)")
    speed_mm_s: float = Field(default=5.0, gt=0, le=1000, description="weld speed for the work estimate")
    trials: int = Field(default=48, ge=1, le=10000, description="rectpack candidate layouts")
    piece_mm: float = Field(default=250.0, gt=0, le=10000, description="welds are cut into pieces this long")

    @model_validator(mode="after")
    def _margin_on_grid(self) -> "PackerOptions":
        q = self.margin_mm / self.grid_mm
        if abs(q - round(q)) > 1e-9:
            raise ValueError(f"margin_mm ({self.margin_mm:g}) must be a multiple of grid_mm ({self.grid_mm:g})")
        return self


def weld_pieces(block: "Block", piece_mm: float):
    """The block's welds cut into pieces of at most ``piece_mm``: each piece's midpoint in
    {O} (x, y mm) and its length (mm), as :class:`~olp_floor.problem.WeldPiece`. An arc is
    followed through its mid point (two chords, lengths scaled to the arc's length)."""
    from olp_floor.problem import WeldPiece

    out = []
    for w in block.welds():
        for s in w.segments:
            pts = [s.start, s.mid, s.end] if s.mid is not None else [s.start, s.end]
            chords = [math.dist(a[:2], b[:2]) for a, b in zip(pts, pts[1:])]
            total = sum(chords)
            length = float(s.length_mm())
            if total <= 0:
                out.append(WeldPiece(float(s.start[0]), float(s.start[1]), length))
                continue
            for (a, b), c in zip(zip(pts, pts[1:]), chords):
                n = max(1, math.ceil(c / piece_mm))
                for i in range(n):
                    t = (i + 0.5) / n
                    out.append(WeldPiece(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), length * c / total / n))
    return tuple(out)


def floor_problem(cad: "BlockSet", ctx: "StageContext", opts: PackerOptions):
    """The :class:`~olp_floor.problem.FloorProblem` of the job: the cell's floor and keep-outs,
    the gantry robots' zones (one zone over the whole floor when no robot has one), each
    block's footprint (:func:`olp_core.floor.layout.footprint_mm`) and weld pieces."""
    from olp_core.floor.layout import footprint_mm
    from olp_floor.problem import BlockToPack, FloorProblem, Pose, Rect, RobotZone

    fl = ctx.cell.floor
    if fl is None:
        raise UserInputError("the packer arranger needs the cell's 'floor' (x_mm, y_mm and keep_out, mm)")
    zones = tuple(RobotZone(r.name, r.zone.x_min_mm, r.zone.x_max_mm) for r in ctx.cell.robots if r.zone is not None)
    if not zones:
        zones = (RobotZone("+".join(r.name for r in ctx.cell.robots), fl.x_mm[0], fl.x_mm[1]),)
    blocks = []
    for e in cad.blocks:
        poly = footprint_mm(e.block)
        if len(poly) < 3:
            raise UserInputError(f"block {e.name!r} ({e.block.source or 'no file'}): no footprint to pack (its plates "
                                 "and welds have no area in xy)")
        fixed = None if e.placement is None else Pose(e.placement.x_mm, e.placement.y_mm, e.placement.rz_deg)
        blocks.append(BlockToPack(e.name, tuple((float(x), float(y)) for x, y in poly),
                                  weld_pieces(e.block, opts.piece_mm), fixed))
    keep = tuple(Rect(k.x_mm[0], k.y_mm[0], k.x_mm[1], k.y_mm[1], k.label) for k in fl.keep_out)
    e = opts.edge_mm
    if 2 * e >= min(fl.x_mm[1] - fl.x_mm[0], fl.y_mm[1] - fl.y_mm[0]):
        raise UserInputError(f"packer option edge_mm ({e:g} mm) leaves no floor to pack on")
    inner = Rect(fl.x_mm[0] + e, fl.y_mm[0] + e, fl.x_mm[1] - e, fl.y_mm[1] - e)
    return FloorProblem(floor=inner, blocks=tuple(blocks),
                        zones=zones, keep_outs=keep, rotation=opts.rotation, margin_mm=opts.margin_mm,
                        grid_mm=opts.grid_mm, speed_mm_s=opts.speed_mm_s)


class PackerArranger(Arranger):
    """Packs the blocks on the floor (rectpack, CP-SAT on small cases) for the robots' balance."""

    Options = PackerOptions

    def run(self, inputs: "ArrangeInputs", ctx: "StageContext") -> "Block":
        """The floor: the packed poses through :func:`~olp_core.floor.place.placed_floor`, the
        blocks that do not fit left off with the packer's reason; ``arrange/work_order.pdf``,
        ``.png`` and ``.csv`` written; the packer's figures in the floor's ``info``."""
        from olp_core.domain import Placement
        from olp_core.floor.place import placed_floor
        from olp_floor.solve import arrange_floor

        cad = inputs.cad
        if cad.single_input:
            return cad.blocks[0].block
        opts: PackerOptions = self.options  # type: ignore[assignment]
        problem = floor_problem(cad, ctx, opts)
        ctx.progress(f"packing {len(problem.blocks)} blocks")
        arr = arrange_floor(problem, exact="auto" if opts.exact == "auto" else "off", seed=ctx.seed,
                            trials=opts.trials, time_limit_s=opts.exact_limit_s)
        lay = arr.layout
        nominal = {}
        for e in cad.blocks:
            p = lay.poses.get(e.name)
            if p is not None:
                z = e.placement.z_mm if e.placement is not None else 0.0
                nominal[e.name] = Placement(x_mm=p.x_mm, y_mm=p.y_mm, z_mm=z, rz_deg=p.rz_deg)
        floor = placed_floor(cad, nominal, ctx)
        for m in floor.left_off:
            if m.name in lay.not_fit:
                m.reason = f"does not fit: {lay.not_fit[m.name]}"
        files = self._work_order(cad, problem, nominal, lay, ctx)
        figures = packer_figures(arr, problem.speed_mm_s, [ctx.relative(f) for f in files])
        floor.info[INFO_KEY] = json.dumps(figures, sort_keys=True)
        return floor

    def _work_order(self, cad, problem, nominal, lay, ctx):
        from olp_floor.markers import block_markers_mm
        from olp_floor.problem import Pose, Rect
        from olp_floor.work_order import OrderEntry, write_work_order

        entries = []
        for e, b in zip(cad.blocks, problem.blocks):
            p = nominal.get(e.name)
            pose = None if p is None else Pose(p.x_mm, p.y_mm, p.rz_deg)
            try:
                marks = tuple(block_markers_mm(e.block))
            except UserInputError as exc:
                ctx.warn(f"work order: block {e.name!r} has no nominal markers: {exc}")
                marks = ()
            entries.append(OrderEntry(e.name, b.footprint_mm, marks, pose, lay.not_fit.get(e.name, "not placed"),
                                      fixed=b.fixed is not None))
        g = ctx.cell.gantry
        fl = ctx.cell.floor  # the whole floor, not the packers' (inside the edge gap)
        return write_work_order(ctx.output_path("arrange"), Rect(fl.x_mm[0], fl.y_mm[0], fl.x_mm[1], fl.y_mm[1]),
                                list(problem.keep_outs),
                                list(problem.zones), entries, gantry_x_mm=g.span_x_mm if g else None,
                                title=f"Work order — {ctx.job_name}: {len(lay.poses)} of {len(entries)} blocks")

    def report_sections(self, artifact) -> list["ReportSection"]:
        return super().report_sections(artifact) + packer_sections(artifact)


def packer_figures(arr, speed_mm_s: float, files: list[str]) -> dict:
    """The packer's figures as saved in the floor's ``info`` (no timings: the artifact stays
    the same for the same inputs)."""
    def one(lay):
        return {"utilisation_pct": lay.utilisation_pct, "cycle_s": lay.cycle_s, "status": lay.status,
                "weld_mm_by_robot": lay.weld_mm_by_robot, "not_fit": lay.not_fit}

    lay = arr.layout
    return {
        "method": lay.method, "utilisation_pct": lay.utilisation_pct, "cycle_s": lay.cycle_s,
        "cycle_lower_bound_s": arr.cycle_lower_bound_s,
        "weld_mm_by_robot": lay.weld_mm_by_robot, "unreached_mm": lay.unreached_mm, "not_fit": lay.not_fit,
        "speed_mm_s": speed_mm_s,
        "heuristic": one(arr.heuristic), "exact": one(arr.exact) if arr.exact is not None else None,
        "gap": None if arr.gap is None else {"cycle_pct": arr.gap.cycle_pct, "utilisation_pts": arr.gap.utilisation_pts,
                                             "more_blocks": arr.gap.more_blocks},
        "files": files,
    }


def _above(cycle_s: float, bound_s: float) -> str:
    return f"{100.0 * (cycle_s - bound_s) / bound_s:.2f} % above it" if bound_s > 0 else "no weld"


def packer_sections(floor: "Block") -> list["ReportSection"]:
    """The report's ``packer`` section from the floor's ``info`` (none when the packer did
    not arrange it): utilisation, the cycle and each robot's weld and weld time, the gap to
    the exact optimum, the blocks that do not fit and why. Its data: the figures as saved."""
    from olp_core.sections import ReportSection

    raw = floor.info.get(INFO_KEY)
    if not raw:
        return []
    d = json.loads(raw)
    speed = d["speed_mm_s"]
    robots = ", ".join(f"{r} {mm / 1000.0:,.2f} m / {mm / speed:,.1f} s" for r, mm in d["weld_mm_by_robot"].items())
    lines = [f"floor utilisation {d['utilisation_pct']:.1f} % of the usable floor; layout from the {d['method']} "
             "packer",
             f"cycle {d['cycle_s']:,.1f} s, the most loaded robot's weld time at {speed:g} mm/s: {robots}",
             f"cycle lower bound {d['cycle_lower_bound_s']:,.1f} s (the weld spread evenly over the robots): "
             f"{_above(d['cycle_s'], d['cycle_lower_bound_s'])}"]
    if d["gap"] is not None:
        g = d["gap"]
        lines.append(f"heuristic's gap to the exact optimum ({d['exact']['status']}): cycle {g['cycle_pct']:+.2f} %, "
                     f"utilisation {g['utilisation_pts']:+.2f} points, {g['more_blocks']} more block(s)")
    else:
        lines.append("exact optimum not run (more than 5 blocks to place, or exact: off)")
    if d["unreached_mm"]:
        lines.append(f"{d['unreached_mm'] / 1000.0:,.2f} m of weld lies outside every robot's zone")
    lines += [f"{n} does not fit: {why}" for n, why in d["not_fit"].items()]
    return [ReportSection(key="packer", title="Arrangement (packer)", lines=lines, data=d,
                          style="warning" if d["not_fit"] else "normal")]
