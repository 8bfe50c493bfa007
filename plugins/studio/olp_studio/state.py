"""What the studio shows of a finished run, read from its output folder.

:meth:`StudioState.load` reads only what ``olp run`` saved — ``artifacts/<stage>.json``
(strictly, through :func:`olp_core.artifacts.load_artifact`), ``summary.json``, the trace
and trajectory files — and the job file for the cell (robots, mounts, gantry, placement).
The robot models come from the registry. No stage is rerun.

Frames and units: positions in {W}, mm; URDF joint values in deg/mm (the trace's
convention), controller joint values where a jog or a panel shows them.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from olp_core.errors import UserInputError

if TYPE_CHECKING:
    from olp_core.domain import Block, Cell, Plan, SeamSet, Sequence
    from olp_core.kinematics.solver import RobotSolver
    from olp_core.motion.io import SampledTrajectory
    from olp_core.robots import RobotModel
    from olp_core.stages import CheckReport, LinkReport

ROBOT_RGB = ((0.90, 0.30, 0.10), (0.10, 0.45, 0.90), (0.15, 0.65, 0.25), (0.70, 0.20, 0.75),
             (0.85, 0.65, 0.05), (0.05, 0.65, 0.70))
"""Seam colours, one per robot in the cell's order (repeating past six)."""
MANUAL_RGB = (0.45, 0.45, 0.45)
"""Colour of a seam no robot welds (the manual-welding list)."""
MAX_BLOCK_TRIANGLES = 100_000
"""The block is decimated to at most this many triangles for the browser (a software
renderer draws ~100 k triangles in ~140 ms, docs: the studio's README)."""
MESH_FILENAME = re.compile(r"<mesh\b[^>]*\bfilename\s*=\s*\"([^\"]*)\"")


@dataclass
class SeamView:
    """One seam as drawn: its path (mm, {W}), the robot that welds it and its place in that
    robot's order (1-based), whether it is on the manual-welding list and why."""

    id: str
    path_mm: np.ndarray
    geometry_class: str
    torch_case: int | None
    robot: str | None = None
    order: int | None = None
    reversed: bool = False
    manual: bool = False
    manual_reason: str = ""
    rgb: tuple[float, float, float] = MANUAL_RGB

    @property
    def label(self) -> str:
        """``R1·3`` (robot, order), or ``manual`` for a seam no robot welds."""
        if self.manual and self.order is None:
            return f"{self.id} manual"
        return f"{self.robot}·{self.order}" if self.robot else self.id


@dataclass
class RobotView:
    """One robot of the cell: model, solver (IK in {W}), the pose of its URDF root in {W}
    (4×4 mm), its trace (URDF joint values every 16 ms) and where the trace came from."""

    name: str
    model: "RobotModel"
    solver: "RobotSolver"
    root_world_mm: np.ndarray
    trace: "SampledTrajectory | None" = None
    trace_source: str = "home"
    cycle_time_s: float | None = None
    rgb: tuple[float, float, float] = ROBOT_RGB[0]
    _seam_names: list[str] = field(default_factory=list, repr=False)
    _seam_index: np.ndarray | None = field(default=None, repr=False)

    @property
    def samples(self) -> int:
        return 0 if self.trace is None else len(self.trace.positions)

    def urdf_deg_at(self, k: int) -> np.ndarray:
        """URDF joint values (deg/mm) at sample ``k`` (clamped to the trace; home without one)."""
        if self.trace is None or not len(self.trace.positions):
            return self.solver.kin.to_urdf(self.solver.home())
        return np.asarray(self.trace.positions[min(max(k, 0), len(self.trace.positions) - 1)], float)

    def activity_at(self, k: int) -> str:
        """What the robot does at sample ``k``: ``welding W-12``, ``at W-12`` (a seam's
        motion with the arc off), ``travel``; ``welding``/``arc off`` for a trace whose lines
        name no seams (a controller's); ``home`` without a trace."""
        if self.trace is None or not len(self.trace.positions):
            return "home"
        k = min(max(k, 0), len(self.trace.positions) - 1)
        arc = bool(self.trace.arc_on[k])
        if not self.trace.segments:
            return "welding" if arc else "arc off"
        if self._seam_index is None:
            self._seam_names, self._seam_index = self.trace.seam_labels()
        i = int(self._seam_index[k]) if len(self._seam_index) else -1
        if i < 0:
            return "travel"
        return f"{'welding' if arc else 'at'} {self._seam_names[i]}"

    def first_sample_of(self, seam: str) -> int | None:
        """The first sample of the trace on ``seam``'s motion; None when the trace does not
        say (a controller's trace names no seams) or never visits it."""
        if self.trace is None or not self.trace.segments:
            return None
        if self._seam_index is None:
            self._seam_names, self._seam_index = self.trace.seam_labels()
        if seam not in self._seam_names:
            return None
        hits = np.flatnonzero(self._seam_index == self._seam_names.index(seam))
        return int(hits[0]) if len(hits) else None

    def controller_at(self, k: int) -> np.ndarray:
        """Controller joint values (deg/mm) at sample ``k``."""
        return self.solver.kin.to_controller(self.urdf_deg_at(k))


@dataclass
class StudioState:
    """A finished run as the studio shows it (see the module docstring)."""

    outdir: Path
    job: str
    cell: "Cell"
    block: "Block | None"
    seams: "SeamSet | None"
    sequence: "Sequence | None"
    plan: "Plan | None"
    check: "CheckReport | None"
    link: "LinkReport | None"
    robots: list[RobotView]
    seam_views: list[SeamView]
    summary: dict[str, Any]
    warnings: list[str] = field(default_factory=list)
    convergence: dict[str, list[float]] | None = None
    convergence_unit: str = ""
    convergence_png: Path | None = None
    job_file: Path | None = None

    # ------------------------------------------------------------------ derived
    @property
    def world_object_mm(self) -> np.ndarray:
        """The block's {O} in {W} (4×4, mm): the cell's placement."""
        from olp_core.geometry.rotations import pose_from_xyz_rz

        p = self.cell.placement
        return pose_from_xyz_rz(p.x_mm, p.y_mm, p.z_mm, p.rz_deg)

    @property
    def samples(self) -> int:
        """Samples of the longest trace (the playback's length)."""
        return max([r.samples for r in self.robots], default=0)

    @property
    def dt_s(self) -> float:
        from olp_core.motion.trajectory import SAMPLE_S

        return next((r.trace.dt_s for r in self.robots if r.trace is not None), SAMPLE_S)

    def robot(self, name: str) -> RobotView:
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(name)

    def block_mesh_m(self, max_triangles: int = MAX_BLOCK_TRIANGLES):
        """The block's plates as one ``trimesh.Trimesh`` in {W}, metres (None without
        geometry), decimated to at most ``max_triangles`` (:func:`decimated`)."""
        import trimesh

        if self.block is None or not self.block.geometry.meshes:
            return None
        w = self.world_object_mm
        parts = []
        for m in self.block.geometry.meshes:
            v = np.asarray(m.vertices, float).reshape(-1, 3)
            f = np.asarray(m.faces, np.int64).reshape(-1, 3)
            if not len(f):
                continue
            parts.append(trimesh.Trimesh((v @ w[:3, :3].T + w[:3, 3]) / 1000.0, f, process=False))
        if not parts:
            return None
        return decimated(trimesh.util.concatenate(parts), max_triangles)

    # ------------------------------------------------------------------ loading
    @classmethod
    def load(cls, outdir: str | Path, job: str | Path | None = None) -> "StudioState":
        """Read the finished run in ``outdir``; ``job``: its job file (default: the one
        ``summary.json`` names). Raises :class:`UserInputError` (one line) on a folder that
        is not a finished olp run, a job file that cannot be found or a broken robot model."""
        from olp_core.jobs import load_job
        from olp_core.plugins import load_plugins

        outdir = Path(outdir)
        summary = _summary(outdir)
        job_path = _job_path(outdir, summary, job)
        loaded = load_job(job_path)
        cell = loaded.job.cell
        stages = ("arrange", "classify", "sequence", "plan", "check", "link")  # arrange: the block as placed
        arts = {stage: _artifact(outdir, stage) for stage in stages}
        registry = load_plugins().registry
        warnings = [f"run: {w}" for w in summary.get("warnings", [])]
        for reason in (summary.get("problems") or {}).get("reasons", []):
            warnings.append(f"problem: {reason}")
        robots = [_robot_view(outdir, i, mount, cell, registry, arts["plan"], arts["check"], arts["link"], warnings)
                  for i, mount in enumerate(cell.robots)]
        seam_views = _seam_views(arts["classify"], arts["sequence"], arts["plan"], summary,
                                 [r.name for r in robots])
        state = cls(outdir=outdir, job=summary.get("job", loaded.job.name), cell=cell, block=arts["arrange"],
                    seams=arts["classify"], sequence=arts["sequence"], plan=arts["plan"], check=arts["check"],
                    link=arts["link"], robots=robots, seam_views=seam_views, summary=summary, warnings=warnings,
                    job_file=job_path)
        _convergence(state, outdir)
        for s in seam_views:
            if s.manual:
                warnings.append(f"manual welding: {s.id}: {s.manual_reason}")
        return state


# ---------------------------------------------------------------------- helpers
def decimated(mesh, max_triangles: int):
    """``mesh`` with at most ``max_triangles`` triangles, by vertex clustering: vertices
    snapped to a cubic grid (the cell doubled until the mesh fits), merged, and the triangles
    that collapse dropped. A mesh already small enough is returned as it is."""
    import trimesh

    if len(mesh.faces) <= max_triangles:
        return mesh
    v, f = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    extent = float(np.max(v.max(axis=0) - v.min(axis=0))) or 1.0
    cell = extent / 4096.0
    while True:
        keys = np.floor((v - v.min(axis=0)) / cell).astype(np.int64)
        uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
        ff = inverse.reshape(-1)[f]
        ff = ff[(ff[:, 0] != ff[:, 1]) & (ff[:, 1] != ff[:, 2]) & (ff[:, 0] != ff[:, 2])]
        if len(ff):  # a triangle twice (two collapsed onto one) drawn once, its winding kept
            ff = ff[np.sort(np.unique(np.sort(ff, axis=1), axis=0, return_index=True)[1])]
        if len(ff) <= max_triangles:
            break
        cell *= 2.0
    centres = np.zeros((len(uniq), 3))
    np.add.at(centres, inverse.reshape(-1), v)
    centres /= np.bincount(inverse.reshape(-1), minlength=len(uniq))[:, None]
    return trimesh.Trimesh(centres, ff, process=False)


def _summary(outdir: Path) -> dict[str, Any]:
    path = outdir / "summary.json"
    if not (outdir / ".olp-output").is_file() or not path.is_file():
        raise UserInputError(f"{outdir}: not a finished olp run (expected .olp-output and summary.json; "
                             "run `olp run JOB --out FOLDER` first)")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise UserInputError(f"{path}: cannot read the run's summary: {exc}") from None
    if not isinstance(data, dict):
        raise UserInputError(f"{path}: expected a JSON object (the run's summary)")
    return data


def _job_path(outdir: Path, summary: dict, job: str | Path | None) -> Path:
    if job is not None:
        return Path(job)
    named = summary.get("job_file")
    candidates = [Path(named)] if named else []
    if named and not Path(named).is_absolute():
        candidates.append(outdir.parent / named)
    for c in candidates:
        if c.is_file():
            return c
    raise UserInputError(f"{outdir / 'summary.json'}: the job file {named!r} it names is not found from here; "
                         "give it with --job JOB.yaml")


def _artifact(outdir: Path, stage: str):
    from olp_core.artifacts import artifact_model, artifact_path, load_artifact

    path = artifact_path(outdir, stage)
    if not path.is_file():
        return None
    return load_artifact(path, artifact_model(stage))


def _robot_view(outdir: Path, i: int, mount, cell, registry, plan, check, link, warnings: list[str]) -> RobotView:
    from olp_core.geometry.rotations import inverse_pose
    from olp_core.simulate import robot_solver

    try:
        model = registry.get("robot_model", mount.model).impl()
    except KeyError:
        raise UserInputError(f"robot {mount.name}: model {mount.model!r} is not registered (olp robots lists "
                             "them)") from None
    check_urdf_meshes(model)
    solver = robot_solver(model, mount, cell, plan.motion if plan is not None else None)
    kin = solver.kin
    base_in_root = np.asarray(kin.model.frames[kin.base_frame].placement.homogeneous, float).copy()
    base_in_root[:3, 3] *= 1000.0
    root_world = solver.world_base @ inverse_pose(base_in_root)
    view = RobotView(mount.name, model, solver, root_world, rgb=ROBOT_RGB[i % len(ROBOT_RGB)])
    trace_file, source = None, "home"
    run = next((r for r in (link.robots if link is not None else []) if r.robot == mount.name), None)
    if run is not None and run.trace_file:
        trace_file, source = run.trace_file, f"the controller's executed trace ({link.link})"
        view.cycle_time_s = run.cycle_time_s
    rc = next((r for r in (check.robots if check is not None else []) if r.robot == mount.name), None)
    if trace_file is None and rc is not None and rc.extra.get("trajectory"):
        trace_file, source = rc.extra["trajectory"], f"the check's simulation ({check.checker})"
    if view.cycle_time_s is None and rc is not None:
        view.cycle_time_s = rc.cycle_time_s
    if trace_file is not None:
        from olp_core.motion.io import read_trajectory

        traj = read_trajectory(outdir / trace_file)
        if traj.model != model.name:
            warnings.append(f"studio: trace of {mount.name} is for model {traj.model}, the cell has {model.name}")
        if len(traj.joint_names) != model.dof:
            raise UserInputError(f"{outdir / trace_file}: {len(traj.joint_names)} joints, robot {mount.name} "
                                 f"({model.name}) has {model.dof}")
        view.trace, view.trace_source = traj, f"{source}: {trace_file}"
    elif plan is not None and any(r.robot == mount.name for r in plan.robots):
        view.trace = simulated_plan(model, mount, cell, plan, solver)
        view.trace_source = ("the plan simulated by the studio (the run saved no trace or trajectory; "
                             "the kinematic check's simulation)")
        warnings.append(f"studio: {mount.name}: the run saved no trace; playing the plan as the studio simulated it")
    return view


def simulated_plan(model, mount, cell, plan, solver) -> "SampledTrajectory":
    """The robot's program of ``plan`` simulated as the kinematic check simulates it (from
    home, each seam as planned): the samples every 16 ms, URDF convention."""
    from olp_core.motion.planner import TrajectoryRecorder
    from olp_core.simulate import record_program, robot_simulator

    sim = robot_simulator(model, mount, cell, plan.motion, None)
    rp = plan.for_robot(mount.name)
    home = sim.solver.home()
    rec = TrajectoryRecorder(home)
    record_program(sim, rp.program, home, rec, choices={s.seam: s for s in rp.seams} or None)
    return rec.sampled(mount.name, model.name, sim.solver.kin)


def check_urdf_meshes(model: "RobotModel") -> None:
    """Raise :class:`UserInputError` when ``model``'s URDF names a mesh file that does not
    exist (yourdfpy would only warn and draw nothing)."""
    for name in MESH_FILENAME.findall(model.urdf):
        path = name.removeprefix("file://")
        if name.startswith("package://") or not Path(path).is_absolute() or not Path(path).is_file():
            raise UserInputError(f"robot model {model.name!r}: its URDF's mesh {name!r} does not resolve to a file "
                                 "(the studio needs absolute mesh paths that exist)")


def seam_path_mm(seam) -> np.ndarray:
    """The seam's weld path (its teaching points in travel order), mm in {W}, shape (N, 3)."""
    return np.asarray([tp.position for tp in seam.points], float).reshape(-1, 3)


def _seam_views(seams, sequence, plan, summary: dict, robot_names: list[str]) -> list[SeamView]:
    if seams is None:
        return []
    order: dict[str, tuple[str, int, bool]] = {}
    for rs in (sequence.robots if sequence is not None else []):
        for k, v in enumerate(rs.visits, start=1):
            order[v.seam] = (rs.robot, k, v.reversed)
    manual: dict[str, list[str]] = {}
    whole: set[str] = set()
    for m in summary.get("manual_welding") or []:
        reason, part = m.get("reason", ""), m.get("part", "whole")
        if part == "whole":
            whole.add(m.get("seam"))
        else:
            reason = f"its {part} {m.get('length_mm', 0):.0f} mm: {reason}"
        manual.setdefault(m.get("seam"), []).append(reason)
    colours = {n: ROBOT_RGB[i % len(ROBOT_RGB)] for i, n in enumerate(robot_names)}
    out = []
    for s in seams.seams:
        robot, k, rev = order.get(s.id, (None, None, False))
        v = SeamView(s.id, seam_path_mm(s), s.geometry_class.value, s.torch_case, robot, k, rev)
        if s.id in manual:
            v.manual, v.manual_reason = True, "; ".join(manual[s.id])
        if s.id in whole:
            v.order = None
        v.rgb = MANUAL_RGB if (robot is None or s.id in whole) else colours.get(robot, MANUAL_RGB)
        out.append(v)
    return out


def _convergence(state: StudioState, outdir: Path) -> None:
    """The GA's convergence (best and mean cost per generation) from the sequence artifact's
    ``details.convergence``, else its ``convergence.png``."""
    seq = state.sequence
    if seq is None:
        return
    conv = seq.details.get("convergence")
    if isinstance(conv, dict) and isinstance(conv.get("best"), list) and conv["best"]:
        state.convergence = {k: [float(x) for x in v] for k, v in conv.items()
                             if isinstance(v, list) and v and all(isinstance(x, (int, float)) for x in v)}
        state.convergence_unit = str(seq.details.get("unit", seq.metric))
    for f in seq.files:
        if f.endswith("convergence.png") and (outdir / f).is_file():
            state.convergence_png = outdir / f
