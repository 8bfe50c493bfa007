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
from dataclasses import dataclass, field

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


def change_points(values) -> np.ndarray:
    """Indices where a step signal (``arc_on``, ``line``) takes a new value: 0 and every k
    with ``values[k] != values[k - 1]``."""
    v = np.asarray(values)
    if not len(v):
        return np.zeros(0, np.int64)
    return np.concatenate([[0], np.flatnonzero(v[1:] != v[:-1]) + 1]).astype(np.int64)


@dataclass
class RobotMotion:
    """What the scene shows of one robot: the kept samples (indices into the trajectory,
    their time codes, Pinocchio configurations and joint values, deg/mm), the step signals
    at their change points, and the static pose of the GLB/PNG."""

    qs: np.ndarray
    codes: list[float]
    values: np.ndarray | None
    names: list[str]
    source: str
    held: dict[str, tuple[list[float], list]] = field(default_factory=dict)
    samples: int = 0
    static_q: np.ndarray | None = None
    """The configuration drawn in the GLB/PNG (:func:`static_pose`)."""
    tcp_error_bound: tuple[float, float] | None = None
    """The largest TCP error bound met at a dropped sample (mm, deg); None when thinned uniformly."""


def static_pose(qs: np.ndarray, arc_on) -> int:
    """Index of the robot's configuration for the static GLB/PNG: the first sample with the
    arc on, else the first sample (home when the robot has no motion). On a shared gantry
    every robot's home is the same, so drawing them at home would stack them on top of one
    another."""
    on = np.flatnonzero(np.asarray(arc_on, bool)) if arc_on is not None and len(arc_on) == len(qs) else []
    return int(on[0]) if len(on) else 0


def robot_motion(inst, traj, source: str, options) -> RobotMotion:
    """The :class:`RobotMotion` of ``inst`` along ``traj`` (a trajectory of
    :mod:`olp_core.scene.inputs`; ``None`` or empty: standing at home): with
    ``options.max_samples`` None (error-bounded thinning, :mod:`olp_core.scene.decimate`,
    within ``tcp_tolerance_mm``/``tcp_tolerance_deg``; the samples where the arc or the line
    changes are kept), else every k-th sample."""
    from olp_core.scene.decimate import interpolation_error, kept_samples, tcp_error_weights

    if traj is None or not len(traj.positions):
        return RobotMotion(inst.home_q[None, :], [0.0], None, inst.joint_names, "home", static_q=inst.home_q)
    values = np.asarray(traj.positions, float).reshape(len(traj.positions), len(traj.joint_names))
    n = len(values)
    arc = np.asarray(traj.arc_on, bool) if len(traj.arc_on) == n else None
    line = np.asarray(traj.line, np.int64) if len(traj.line) == n else None
    bound = None
    if options.max_samples is not None:
        ks = np.asarray(sample_indices(n, options.max_samples), np.int64)
    else:
        must = [change_points(x) for x in (arc, line) if x is not None]
        pos_w, rot_w = tcp_error_weights(inst, traj.joint_names)
        ks = kept_samples(values, pos_w, rot_w, options.tcp_tolerance_mm, options.tcp_tolerance_deg,
                          np.concatenate(must) if must else ())
        e_mm, e_deg = interpolation_error(values, ks, pos_w, rot_w)
        bound = (float(e_mm.max()), float(e_deg.max()))
    qs = inst.qs_from_values(values[ks], traj.joint_names)
    scale = traj.dt_s / SAMPLE_S
    codes = [round(float(k) * scale, 9) for k in ks]
    held = {}
    for key, sig in (("arcOn", arc), ("line", line)):
        if sig is not None:
            at = change_points(sig)
            held[key] = ([round(float(k) * scale, 9) for k in at], sig[at].tolist())
    first = static_pose(values, arc)
    static_q = inst.q_from_values(values[first], traj.joint_names)
    return RobotMotion(qs, codes, values[ks], list(traj.joint_names), source, held, len(ks), static_q, bound)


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
    motion: dict[str, RobotMotion] = {}
    for inst in instances:
        traj, source = trajs.get(inst.name, (None, "home"))
        if traj is not None and traj.model != inst.model.name:
            ctx.warn(f"scene: trajectory of {inst.name} is for model {traj.model}, the cell has {inst.model.name}")
        motion[inst.name] = robot_motion(inst, traj, source, options)
    end_code = max([m.codes[-1] for m in motion.values()], default=0.0)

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
        m = motion[inst.name]
        usd_stage.add_robot(stage, inst, "/World/Cell", cell_names, m.qs, m.codes, m.values, m.names, parts,
                            {"trajectorySource": m.source}, m.held)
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
                        for p in robot_parts_at(inst, motion[inst.name].static_q, robot_parts[inst.name])]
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
        "robots": {name: _robot_extra(m) for name, m in motion.items()},
    })


def _robot_extra(m: RobotMotion) -> dict:
    out: dict = {"samples": m.samples, "source": m.source}
    if m.tcp_error_bound is not None:
        out["tcp_error_bound_mm"] = round(m.tcp_error_bound[0], 6)
        out["tcp_error_bound_deg"] = round(m.tcp_error_bound[1], 6)
    return out
