"""Building the scene files of the ``usd`` exporter (run time only: heavy imports).

Files, all in the run's ``scene/`` folder:

- ``<usd_name>`` (default ``scene.usdc``): the animated scene (layout in
  :mod:`olp_core.scene.usd_stage`);
- ``scene.glb``: the static scene (plates, seams as tubes, each robot at its first
  weld: the first kept sample with the arc on, else its first sample, else home), Y-up;
- ``preview.png``: top and isometric views of the same.

Which motion each robot shows follows :mod:`olp_core.scene.inputs` (the controller
link's trace, else the checker's trajectory, else standing at home).
"""

from __future__ import annotations

import math

import numpy as np

import olp_core
from olp_core.collision.robot_instance import robot_instance_from_model, world_from_mount, world_from_object
from olp_core.motion.trajectory import SAMPLE_S
from olp_core.scene import glb as glb_writer
from olp_core.scene import preview, usd_stage
from olp_core.scene.inputs import trajectories_for_scene
from olp_core.scene.meshes import SEAM_RGB, Part, link_parts, plate_parts, robot_parts_at, seam_polyline_m, tube_along
from olp_core.stages import SceneReport


def sample_indices(n: int, max_samples: int | None) -> list[int]:
    """Indices of the samples kept: all, or every k-th (k = ceil(n / max_samples)) plus the last."""
    if n <= 0:
        return []
    if max_samples is None or n <= max_samples:
        return list(range(n))
    step = math.ceil(n / max_samples)
    ks = list(range(0, n, step))
    if ks[-1] != n - 1:
        ks.append(n - 1)
    return ks


def static_pose(motion) -> np.ndarray:
    """The robot's configuration for the static GLB/PNG: the first kept sample with the arc
    on, else the first sample (home when the robot has no motion). On a shared gantry every
    robot's home is the same, so drawing them at home would stack them on top of one another.

    ``motion`` is ``(qs, codes, values, names, extra, n)`` as built by :func:`export_scene`.
    """
    qs, extra = motion[0], motion[4]
    arc = extra.get("arcOn")
    if arc:
        on = [i for i, a in enumerate(arc) if a]
        if on:
            return qs[on[0]]
    return qs[0]


def _visits(sequence) -> dict[str, tuple[str, int, bool]]:
    out: dict[str, tuple[str, int, bool]] = {}
    for rs in (sequence.robots if sequence is not None else []):
        for order, v in enumerate(rs.visits, start=1):
            out[v.seam] = (rs.robot, order, v.reversed)
    return out


def export_scene(inputs, ctx, options) -> SceneReport:
    """Write the USD scene, the GLB and the PNG of a run.

    Parameters
    ----------
    inputs : SceneInputs
        ``block`` (plates, mm in {O}), ``seams`` (teaching points, mm in {W}),
        ``sequence`` (robot and order per seam), ``link``/``check`` (the trajectories, see
        :mod:`olp_core.scene.inputs`).
    ctx : StageContext
        ``ctx.cell`` (robots, placement), the output folder.
    options : UsdSceneExporter.Options

    Returns
    -------
    SceneReport
        Files relative to the output folder; ``extra`` holds per-robot sample counts,
        trajectory sources, the end time code and the duration (s).
    """
    block, seams = inputs.block, inputs.seams
    w_from_o = world_from_object(ctx.cell.placement)
    instances = [robot_instance_from_model(m.name, ctx.robot_model(m.model), world_from_mount(m),
                                           torch_radius_mm=options.torch_radius_mm,
                                           tip_radius_mm=options.tip_radius_mm,
                                           tip_length_mm=options.tip_length_mm) for m in ctx.cell.robots]
    trajs = trajectories_for_scene(ctx, inputs.link, inputs.check)
    motion = {}
    end_code = 0.0
    for inst in instances:
        if inst.name in trajs:
            traj, source = trajs[inst.name]
            if traj.model != inst.model.name:
                ctx.warn(f"scene: trajectory of {inst.name} is for model {traj.model}, the cell has {inst.model.name}")
            ks = sample_indices(len(traj.positions), options.max_samples)
            if not ks:
                ks, source = [], "home"
        else:
            traj, source, ks = None, "home", []
        if ks:
            qs = np.array([inst.q_from_values(traj.positions[k], traj.joint_names) for k in ks])
            codes = [round(k * traj.dt_s / SAMPLE_S, 9) for k in ks]
            values = np.array([traj.positions[k] for k in ks], float)
            extra = {"trajectorySource": source,
                     "arcOn": [traj.arc_on[k] for k in ks] if len(traj.arc_on) == len(traj.positions) else None,
                     "line": [traj.line[k] for k in ks] if len(traj.line) == len(traj.positions) else None}
            names = traj.joint_names
        else:
            qs, codes, values, names = inst.home_q[None, :], [0.0], None, inst.joint_names
            extra = {"trajectorySource": "home"}
        extra = {k: v for k, v in extra.items() if v is not None}
        motion[inst.name] = (qs, codes, values, names, extra, len(ks))
        end_code = max(end_code, codes[-1])

    layer_data = {
        "olp:exporter": "olp usd",
        "olp:version": olp_core.__version__,
        "olp:job": ctx.job_name,
        "olp:block": block.name if block is not None else "",
        "olp:samplePeriod_s": SAMPLE_S,
    }
    stage = usd_stage.new_stage(end_code, layer_data,
                                "olp off-line programming scene: block, seams, teaching points and robot motion; "
                                "one time code per 16 ms sample")
    usd_stage.add_block(stage, block, w_from_o, usd_stage.Names())
    seam_prims = usd_stage.add_seams(stage, seams, _visits(inputs.sequence), options.seam_width_mm,
                                     seam_polyline_m, usd_stage.Names())
    n_tp = usd_stage.add_teach_points(stage, seams, seam_prims, options.axis_mm)
    usd_stage.UsdGeom.Scope.Define(stage, "/World/Cell")
    cell_names = usd_stage.Names()
    robot_parts = {}
    for inst in instances:
        parts, skipped = link_parts(inst)
        robot_parts[inst.name] = parts
        for name in skipped:
            ctx.warn(f"scene: robot {inst.name}: visual geometry {name} is not a box, cylinder or sphere; not drawn")
        qs, codes, values, names, extra, _ = motion[inst.name]
        usd_stage.add_robot(stage, inst, "/World/Cell", cell_names, qs, codes, values, names, parts, extra)
    usd_path = ctx.output_path("scene", options.usd_name)
    stage.GetRootLayer().Export(str(usd_path))
    files = [ctx.relative(usd_path)]

    if options.glb or options.png:
        plates = plate_parts(block, w_from_o)
        tubes, lines = [], []
        for seam in (seams.seams if seams is not None else []):
            pl = seam_polyline_m(seam)
            rgb = SEAM_RGB.get(seam.geometry_class.value, (1.0, 0.0, 0.0))
            lines.append((pl, rgb))
            tube = tube_along(pl, options.seam_width_mm / 2000.0)
            if tube is not None:
                tubes.append(Part(f"seam_{seam_prims[seam.id]}", tube, rgb))
        robots_posed = [p for inst in instances
                        for p in robot_parts_at(inst, static_pose(motion[inst.name]), robot_parts[inst.name])]
        if options.glb:
            glb_path = ctx.output_path("scene", "scene.glb")
            glb_writer.write_glb(glb_path, plates + tubes + robots_posed)
            files.append(ctx.relative(glb_path))
        if options.png:
            png_path = ctx.output_path("scene", "preview.png")
            pts = np.array([tp.position for s in (seams.seams if seams is not None else []) for tp in s.points],
                           float).reshape(-1, 3) / 1000.0
            preview.write_preview_png(png_path, plates + robots_posed, lines, pts,
                                      f"{ctx.job_name}: {block.name if block is not None else 'no block'}")
            files.append(ctx.relative(png_path))

    return SceneReport(exporter="usd", files=files, extra={
        "end_time_code": end_code,
        "duration_s": end_code * SAMPLE_S,
        "time_codes_per_second": usd_stage.TIME_CODES_PER_SECOND,
        "seams": len(seam_prims),
        "teaching_points": n_tp,
        "robots": {name: {"samples": m[5], "source": m[4]["trajectorySource"]} for name, m in motion.items()},
    })
