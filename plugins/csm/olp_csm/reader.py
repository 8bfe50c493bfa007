"""The ``csm-rig`` reader: a designation file (clicks on a camera image, see
:mod:`olp_csm.clicks`) → seed 2's camera-space manipulation on the simulated rig → a Block
of point tasks with their joint configurations, as ``joints-csv`` makes them (one
zero-length weld per target at the TCP of its configuration, ``Weld.joints_deg``; the
block's frame is the base frame of the robot), so ``point-task``, ``ga`` and the FANUC
stages take it from there.

Each target positioned is scored against the rig's truth. Targets left out (outside the
polygon, too few spots near them, out of the arm's reach) and laser spots seen by one
camera only are listed with their reason. Files (in ``read/``): ``csm_targets.csv`` (one
row per target), ``csm.json`` (everything), ``images/cameraN.png``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pydantic import Field

from olp_core.stages import CadReader, Options

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.domain import Block
    from olp_core.sections import ReportSection
    from olp_core.stages import ReadInputs


class CsmRigReader(CadReader):
    """Seed 2's camera-space manipulation on a simulated rig: clicked image points → configurations."""

    class Options(Options):
        robot: str | None = Field(None, description="cell robot that does the task (default: the first)")
        rig_seed: int = Field(2, ge=0, description="seed of the rig's noise and base error")
        surface: str = Field("plane", pattern="^(plane|curved)$", description="the panel: plane or curved (R 600 mm)")
        cameras: int = Field(3, ge=2, le=3, description="number of cameras")
        noise_px: float = Field(0.3, ge=0, le=10, description="image noise of every observation, px (1 sigma)")
        base_error_mm: float = Field(2.0, ge=0, le=50, description="true base offset from the nominal model, mm")
        base_error_deg: float = Field(0.2, ge=0, le=5, description="true base rotation from the nominal model, deg")
        droop_deg: float = Field(0.0, ge=0, le=5, description="true J2/J3 sag under gravity at full reach, deg")
        panel_centre_mm: tuple[float, float, float] = Field((1000.0, 0.0, -250.0),
                                                            description="panel centre in the robot base frame, mm")
        sample_box_mm: tuple[float, float, float, float, float, float] | None = Field(
            None, description="the pre-planned sampling volume: centre x, y, z and half sizes, mm (default: centred "
                              "120 mm above panel_centre_mm, half sizes 180, 150, 90)")
        weight_radius_mm: float = Field(25.0, gt=0, description="radius of the weighted update's kernel, mm")
        surface_radius_mm: float = Field(45.0, gt=0, description="spots within this of the click's ray, mm")
        min_spots: int = Field(6, ge=3, description="fewest laser spots that characterise the surface at a target")
        surface_model: str = Field("quadric", pattern="^(plane|quadric)$", description="local surface fitted")
        images: bool = Field(True, description="write a PNG of each camera's view")
        thickness_mm: float = Field(1.0, gt=0, description="sheet thickness of the point tasks, mm")
        name: str | None = Field(None, description="block name (default: the file name without extension)")

    def rig_spec(self):
        from olp_csm.rig import RigSpec

        o = self.options
        return RigSpec(seed=o.rig_seed, surface=o.surface, cameras=o.cameras, noise_px=o.noise_px,
                       base_error_mm=o.base_error_mm, base_error_deg=o.base_error_deg, droop_deg=o.droop_deg,
                       panel_centre_mm=tuple(o.panel_centre_mm))

    def run(self, inputs: "ReadInputs", ctx: "StageContext | None" = None) -> "Block":
        import json
        from pathlib import Path

        import numpy as np

        from olp_core.domain import Block, Joint, Part, Segment, Weld
        from olp_core.errors import CadFileError, UserInputError
        from olp_core.kinematics.solver import RobotSolver
        from olp_csm.clicks import read_designation
        from olp_csm.positioning import CsmSettings, position_targets
        from olp_csm.rig import build_rig
        from olp_csm.summary import csm_summary, targets_csv

        o = self.options
        if ctx is None:
            raise UserInputError("the csm-rig reader needs the job's cell (which robot does the task)")
        names = [r.name for r in ctx.cell.robots]
        robot = o.robot or names[0]
        if robot not in names:
            raise UserInputError(f"robot {robot!r} is not in the cell; robots: {', '.join(names)}")
        model = ctx.robot_model(ctx.cell.robot(robot).model)
        spec = self.rig_spec()
        des = read_designation(inputs.path, spec.cameras)
        for key, want in (("seed", str(spec.seed)), ("surface", spec.surface), ("cameras", str(spec.cameras))):
            if key in des.rig and des.rig[key] != want:
                raise CadFileError(f"the clicks were made on a rig with {key}={des.rig[key]}, the job's rig has "
                                   f"{key}={want}", path=inputs.path)
        rig = build_rig(spec)
        solver = RobotSolver(model)
        cx, cy, cz = o.panel_centre_mm
        box = tuple(o.sample_box_mm) if o.sample_box_mm is not None else (cx, cy, cz + 120.0, 180.0, 150.0, 90.0)
        if min(box[3:]) <= 0:
            raise UserInputError(f"sample_box_mm: the half sizes must be positive, not {box[3:]}")
        settings = CsmSettings(sample_box_mm=box, weight_radius_mm=o.weight_radius_mm,
                               surface_radius_mm=o.surface_radius_mm, min_spots=o.min_spots,
                               surface_model=o.surface_model)
        res = position_targets(rig, solver, des.labels, des.cameras, np.array(des.clicks_px), np.array(des.polygon_px),
                               des.polygon_camera, settings,
                               progress=lambda k, n: ctx.progress("csm: targets", k, n))
        summary = csm_summary(res, spec)
        ctx.output_path("read", "csm.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n",
                                                       encoding="utf-8")
        ctx.output_path("read", "csm_targets.csv").write_text(targets_csv(res), encoding="utf-8")
        if o.images:
            from olp_csm.images import camera_image_png

            for j in range(spec.cameras):
                camera_image_png(rig, j, ctx.output_path("read", "images", f"camera{j + 1}.png"),
                                 des.polygon_px if j == des.polygon_camera else None)
        welds = []
        line_of = dict(zip(des.labels, des.lines))
        for t in res.targets:
            if t.status != "ok":
                continue
            tcp = solver.kin.tcp_pose(t.joints_deg)
            p = tuple(round(float(x), 6) for x in tcp[:3, 3])
            z = tuple(round(float(x), 9) for x in tcp[:3, 2] / np.linalg.norm(tcp[:3, 2]))
            welds.append(Weld(id=f"P{t.label}", joint="points", position="spot", torch=z, declared_length_mm=0.0,
                              segments=[Segment(start=p, end=p)], source_line=line_of[t.label],
                              joints_deg=[round(float(v), 6) for v in t.joints_deg]))
        if not welds:
            reasons = "; ".join(f"{t.label}: {t.reason}" for t in res.targets[:5])
            raise UserInputError(f"no target could be positioned ({reasons})", path=str(inputs.path))
        th = o.thickness_mm
        info = {"robot": robot, "model": model.name, "frame": f"base frame of robot {robot}",
                "points": str(len(welds)), "csm": json.dumps(summary, sort_keys=True)}
        return Block(name=o.name or Path(inputs.path).stem, source=str(inputs.path),
                     parts=[Part(name="sheet", thickness_mm=th)],
                     joints=[Joint(id="points", part_a="sheet", part_b="sheet", thickness_a_mm=th, thickness_b_mm=th,
                                   welds=welds)], info=info)

    def report_sections(self, artifact: "Block") -> list["ReportSection"]:
        import json

        from olp_csm.summary import report_sections

        raw = artifact.info.get("csm")
        return report_sections(json.loads(raw)) if raw else []
