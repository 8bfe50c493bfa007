"""The FANUC writer writes the configurations the plan chose and the check verified.

A small gantry cell (one M-6iB on the four-axis gantry, three fillets: two the gantry
holds its station for, a 3.5 m one it tracks) planned by the ``standard`` planner,
checked by the ``kinematic`` checker and written by ``fanuc``: every position of the
.LS, parsed back, carries the gantry values (GP2) and the arm's CONFIG of the check's
simulation at that point, and a controller solving the written pose with that CONFIG
arrives at the check's arm configuration.
"""

from __future__ import annotations

import numpy as np
import pytest

from olp_core.check.kinematic import KinematicChecker
from olp_core.context import StageContext
from olp_core.domain import (Block, Cell, Gantry, GeometryClass, RobotMount, RobotSequence, Seam, SeamSet,
                             SeamVisit, Sequence, TeachingPoint, Zone)
from olp_core.geometry.rotations import pose_from_xyzwpr
from olp_core.motion.planner import TrajectoryRecorder
from olp_core.plan.standard import StandardPlanner
from olp_core.plugins import load_plugins
from olp_core.simulate import record_program, robot_simulator
from olp_core.stages import CheckInputs, PlanInputs, WriteInputs
from olp_core.testing import write_inputs
from olp_fanuc.checks import check_program
from olp_fanuc.config import config_from_joints
from olp_fanuc.ls_parser import read_ls
from olp_fanuc.ls_writer import ls_text
from olp_fanuc.robot_models import fanuc_m6ib_gantry
from olp_fanuc.writer import FanucLsWriter, controller_limits


def _fillet(sid: str, start, end, yaw_deg: float) -> Seam:
    """A fillet from ``start`` to ``end`` (mm), the torch 45° down, turned ``yaw_deg`` about z."""
    rpy = (-135.0, 0.0, yaw_deg)
    up = (0.0, 0.0, 100.0)
    tp = lambda role, p: TeachingPoint(role=role, position=p, rpy_deg=rpy)  # noqa: E731
    return Seam(id=sid, joint="J-1", position="H", geometry_class=GeometryClass.HORIZONTAL_LINE,
                length_mm=float(np.linalg.norm(np.subtract(end, start))), thickness_mm=12.0,
                torch=(0.0, 0.7071, -0.7071), points=[tp("start", start), tp("end", end)],
                approach=tp("approach", tuple(s + u for s, u in zip(start, up))),
                retreat=tp("retreat", tuple(e + u for e, u in zip(end, up))))


def _cell() -> Cell:
    return Cell(gantry=Gantry(span_x_mm=(0.0, 5000.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1000.0, 3500.0)),
                robots=[RobotMount(name="R1", model="fanuc_m6ib_gantry", gantry=True,
                                   zone=Zone(x_min_mm=0.0, x_max_mm=5000.0))])


SEAMS = [_fillet("W-1", (1000.0, 0.0, 0.0), (2000.0, 0.0, 0.0), 0.0),
         _fillet("W-2", (2500.0, 500.0, 0.0), (2500.0, 1300.0, 0.0), 90.0),
         _fillet("W-3", (500.0, -800.0, 0.0), (4000.0, -800.0, 0.0), 180.0)]


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    """The plan, the check's report and the written .LS of the small cell."""
    out = tmp_path_factory.mktemp("fanuc_plan")
    ctx = StageContext(cell=_cell(), out_dir=out, plugins=load_plugins())
    block = Block(name="G2")
    seams = SeamSet(block="G2", classifier="test", seams=SEAMS)
    seq = Sequence(sequencer="test", robots=[RobotSequence(robot="R1", visits=[SeamVisit(seam=s.id) for s in SEAMS])])
    plan = StandardPlanner(StandardPlanner.Options(verify=False)).run(PlanInputs(block, seams, seq), ctx)
    check = KinematicChecker(KinematicChecker.Options(collision=False)).run(CheckInputs(block, seams, seq, plan), ctx)
    written = FanucLsWriter().run(WriteInputs(plan=plan, seams=seams), ctx)
    path = out / written.written[0].files[0]
    return ctx, plan, check, path, read_ls(path)


def _checks_configurations(ctx, plan) -> dict[str, np.ndarray]:
    """Point name → configuration at its first arrival in the check stage's simulation
    (the call :class:`KinematicChecker` makes: the plan's motion settings and seam choices)."""
    rp = plan.robots[0]
    mount = ctx.cell.robot(rp.robot)
    sim = robot_simulator(ctx.robot_model(mount.model), mount, ctx.cell, plan.motion,
                          {s.id: s for s in SEAMS})
    home = sim.solver.home()
    out = record_program(sim, rp.program, home, TrajectoryRecorder(home), choices={s.seam: s for s in rp.seams})
    first: dict[str, np.ndarray] = {}
    for i in sorted(out["step_q"]):
        st = rp.program.steps[i]
        if st.point is not None:
            first.setdefault(st.point, out["step_q"][i])
    return first


def _point_of_position(solver, prog, gp1, gp2) -> str:
    """The program point the written (GP2, GP1) puts the torch on."""
    a = solver.ik.arm_base_pose(np.concatenate([gp2.joints, np.zeros(6)]))
    t = solver.world_base @ a @ pose_from_xyzwpr(gp1.xyzwpr)
    near = [pt.name for pt in prog.points
            if np.allclose(pose_from_xyzwpr([*pt.position, *pt.rpy_deg]), t, atol=2e-3)]
    assert len(near) == 1, near
    return near[0]


def test_the_check_verified_the_plan(job):
    _, plan, check, _, _ = job
    rc = check.robots[0]
    assert rc.points == rc.reachable == 12 and rc.unreachable == []
    assert [(s.seam, s.mode) for s in plan.robots[0].seams] == [("W-1", "hold"), ("W-2", "hold"), ("W-3", "track")]


def test_every_position_carries_the_checks_gantry_values_and_config(job):
    ctx, plan, _, path, parsed = job
    model = fanuc_m6ib_gantry()
    mount = ctx.cell.robots[0]
    solver = robot_simulator(model, mount, ctx.cell, plan.motion).solver
    kin = solver.kin
    ref = _checks_configurations(ctx, plan)
    prog = plan.robots[0].program
    seen = set()
    for p in parsed.program.positions:
        gp1, gp2 = p.groups
        if gp1.xyzwpr is None:  # home, joint form in both groups: the check's start, x 450 mm inside the zone
            assert gp1.joints == [0.0, 0.0, 0.0, 0.0, 90.0, 0.0] and gp2.joints == [450.0, 0.0, 2500.0, 0.0]
            continue
        name = _point_of_position(solver, prog, gp1, gp2)
        seen.add(name)
        q = ref[name]
        assert gp2.joints == [round(float(v), 3) + 0.0 for v in q[:4]], name
        assert gp1.config == config_from_joints(kin, q), name
        # the controller: the written pose at the written gantry values, on the branch and turns
        # the CONFIG names, is the check's arm configuration
        t_w = solver.world_base @ solver.ik.arm_base_pose(np.concatenate([gp2.joints, np.zeros(6)])) @ \
            pose_from_xyzwpr(gp1.xyzwpr)
        cand, status = solver.ik.candidates_batch(t_w[None], np.asarray(gp2.joints)[None])
        same = [c for c, s in zip(cand[0], status[0]) if s == 0 and config_from_joints(kin, c) == gp1.config]
        assert len(same) >= 1, name
        assert min(np.abs(c[4:] - q[4:]).max() for c in same) < 0.01, name
    assert seen == {pt.name for pt in prog.points}  # every point of the program is written
    assert check_program(parsed, model, limits=controller_limits(model, ctx.cell)) == []
    assert ls_text(parsed.program) == path.read_bytes().decode("ascii")  # parse -> write round trip


def test_positions_follow_the_plans_seam_choices(job):
    """Independent of any simulation: the approach configuration, station and heading the
    plan recorded (plan.json) are the written ones."""
    ctx, plan, _, _, parsed = job
    model = fanuc_m6ib_gantry()
    solver = robot_simulator(model, ctx.cell.robots[0], ctx.cell, plan.motion).solver
    prog = plan.robots[0].program
    by_point = {}
    for p in parsed.program.positions:
        gp1, gp2 = p.groups
        if gp1.xyzwpr is not None:
            by_point[_point_of_position(solver, prog, gp1, gp2)] = (gp1, gp2)
    for sp in plan.robots[0].seams:
        names = [pt.name for pt in prog.points if pt.seam == sp.seam]
        approach = next(n for n in names if prog.point(n).role == "approach")
        gp1, gp2 = by_point[approach]
        assert gp2.joints == [round(v, 3) + 0.0 for v in sp.approach_joints[:4]]
        assert gp1.config == config_from_joints(solver.kin, sp.approach_joints)
        g = np.array([by_point[n][1].joints for n in names])
        if sp.mode == "hold":  # every point of the seam at the plan's station
            st = sp.station
            assert (g == np.round([st.x_mm, st.y_mm, st.z_mm, st.heading_deg], 3)).all()
        else:  # tracking at the plan's heading: the gantry travels the 3.5 m along X
            assert np.allclose(g[:, 3], sp.heading_deg, atol=1e-3) and np.ptp(g[:, 0]) > 3000.0
    # W-1: the plan's first station rule, 500 mm behind and 1900 mm above the seam's middle (1500, 0, 0)
    w1_start = next(pt.name for pt in prog.points if pt.seam == "W-1" and pt.role == "start")
    assert by_point[w1_start][1].joints == [1500.0, -500.0, 1900.0, 90.0]


def test_without_seam_choices_the_writer_places_the_points_itself(job, tmp_path):
    """A plan without seam choices (a test's): the writer's own rule (the model's 900 / 1300 mm
    station), not the plan's — the values the plan-driven writer replaced."""
    ctx, plan, _, _, _ = job
    own = StageContext(cell=_cell(), out_dir=tmp_path, plugins=ctx.plugins)
    res = FanucLsWriter().run(write_inputs([plan.robots[0].program]), own)
    parsed = read_ls(tmp_path / res.written[0].files[0])
    prog = plan.robots[0].program
    solver = robot_simulator(fanuc_m6ib_gantry(), own.cell.robots[0], own.cell).solver
    w1_start = next(pt.name for pt in prog.points if pt.seam == "W-1" and pt.role == "start")
    gp2s = {_point_of_position(solver, prog, p.groups[0], p.groups[1]): p.groups[1].joints
            for p in parsed.program.positions if p.groups[0].xyzwpr is not None}
    assert gp2s[w1_start] == [1500.0, -900.0, 1300.0, 90.0]


def test_same_plan_same_bytes(job, tmp_path):
    ctx, plan, _, path, _ = job
    again = StageContext(cell=_cell(), out_dir=tmp_path, plugins=ctx.plugins)
    res = FanucLsWriter().run(WriteInputs(plan=plan, seams=SeamSet(block="G2", classifier="test", seams=SEAMS)), again)
    assert (tmp_path / res.written[0].files[0]).read_bytes() == path.read_bytes()
    assert not again.warnings
