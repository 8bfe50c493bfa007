"""The kinematic checker on small hand-made cells: reachability, issues, timing, files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from olp_core.check.kinematic import KinematicChecker
from olp_core.context import StageContext
from olp_core.domain import (Block, Cell, Gantry, GeometryClass, RobotMount, RobotSequence, Seam, SeamSet,
                             SeamVisit, Sequence, TeachingPoint, WeldingConditions, Zone)
from olp_core.motion.io import read_trajectory
from olp_core.motion.profiles import move_time_s
from olp_core.plan.standard import StandardPlanner
from olp_core.plugins import load_plugins
from olp_core.stages import CheckInputs, PlanInputs


def _seam(sid, start, end, rpy=(180.0, 0.0, 0.0), speed=None) -> Seam:
    up = (0.0, 0.0, 100.0)
    a = tuple(s + u for s, u in zip(start, up))
    r = tuple(e + u for e, u in zip(end, up))
    return Seam(id=sid, joint="J-1", position="H", geometry_class=GeometryClass.HORIZONTAL_LINE,
                length_mm=float(np.linalg.norm(np.subtract(end, start))), thickness_mm=12.0, torch=(0.0, 0.0, -1.0),
                points=[TeachingPoint(role="start", position=start, rpy_deg=rpy),
                        TeachingPoint(role="end", position=end, rpy_deg=rpy)],
                approach=TeachingPoint(role="approach", position=a, rpy_deg=rpy),
                retreat=TeachingPoint(role="retreat", position=r, rpy_deg=rpy),
                conditions=None if speed is None else WeldingConditions(current_a=200, voltage_v=24, speed_mm_s=speed))


def _ctx(tmp_path: Path, cell: Cell, seams: list[Seam], visits: dict[str, list[SeamVisit]]) -> tuple:
    """A context and the check's inputs: the seams planned (standard planner) in the given order."""
    ctx = StageContext(cell=cell, out_dir=tmp_path, plugins=load_plugins())
    return ctx, (seams, visits)


def _check(ctx_inputs, check_options=None, **plan_options):
    ctx, (seams, visits) = ctx_inputs
    block = Block(name="b")
    seam_set = SeamSet(block="b", classifier="test", seams=seams)
    seq = Sequence(sequencer="test", robots=[RobotSequence(robot=r, visits=v) for r, v in visits.items()])
    plan = StandardPlanner(StandardPlanner.Options(**plan_options)).run(PlanInputs(block, seam_set, seq), ctx)
    checker = KinematicChecker(check_options or KinematicChecker.Options(collision=False))
    return checker.run(CheckInputs(block, seam_set, seq, plan), ctx)


def _fanuc_cell() -> Cell:
    # FANUC base frame at J2 height: the robot stands on the floor, 450 mm below it
    return Cell(robots=[RobotMount(name="R1", model="fanuc_m6ib", base=(0.0, 0.0, 450.0, 0.0))])


def test_reachable_and_unreachable_seams_on_a_floor_robot(tmp_path):
    seams = [_seam("W-1", (900.0, -200.0, 300.0), (900.0, 200.0, 300.0), speed=10.0),
             _seam("W-2", (4000.0, 0.0, 300.0), (4100.0, 0.0, 300.0))]
    ctx = _ctx(tmp_path, _fanuc_cell(), seams, {"R1": [SeamVisit(seam="W-1"), SeamVisit(seam="W-2")]})
    rep = _check(ctx, KinematicChecker.Options(collision=False))
    rc = rep.robots[0]
    assert rc.points == 8 and rc.reachable == 4
    assert {(i.seam, i.point, i.reason) for i in rc.unreachable} == {
        ("W-2", p, "out_of_reach") for p in ("approach", "start", "end", "retreat")}
    assert rc.extra["seams_simulated"] == 1 and rc.extra["seams_skipped"] == 1
    # the weld: 400 mm at 10 mm/s with 2000 mm/s² ramps
    assert rc.extra["weld_time_s"] == pytest.approx(400 / 10 + 10 / 2000, abs=0.005)
    tr = read_trajectory(tmp_path / rep.files[0])
    assert rep.files == ["check/R1.trajectory.json"]
    assert tr.dt_s == 0.016 and tr.joint_names == [f"joint_{i}" for i in range(1, 7)]
    assert rc.cycle_time_s == pytest.approx(tr.segments[-1].t1_s)
    assert len(tr.positions) == int(rc.cycle_time_s / 0.016 + 1e-9) + 1
    assert tr.arc_on.any() and not tr.arc_on[0]
    # the planned program (olp_core.plan): home, via above the approach, approach, touch
    # start, touch web, shift, touch plate, start, weld, retreat, via, home (W-2 left out)
    assert [s.kind for s in tr.segments] == ["joint"] * 3 + ["linear"] * 7 + ["joint"] * 2
    assert [s.seam for s in tr.segments] == [None, None] + ["W-1"] * 8 + [None, None]
    from olp_core.kinematics.chain import kinematics_for
    from olp_core.geometry.rotations import pose_from_xyzwpr
    from olp_core.kinematics.solver import RobotSolver

    kin = kinematics_for(ctx[0].robot_model("fanuc_m6ib"))
    solver = RobotSolver(ctx[0].robot_model("fanuc_m6ib"), ctx[0].cell.robots[0], ctx[0].cell)

    def tcp_at(t_s):
        q = kin.to_controller(tr.positions[int(round(t_s / 0.016))])
        return solver.tcp_world(q)[:3, 3]

    # the via point is 100 mm (clearance) above the highest point of the seam: the approach at z = 400
    np.testing.assert_allclose(tcp_at(tr.segments[1].t1_s), (900.0, -200.0, 500.0), atol=0.5)
    # the first travel move takes the synchronised time to the via point at 30 % speed, rounded up to 5 ms
    q_via = solver.solve(pose_from_xyzwpr([900.0, -200.0, 500.0, 180.0, 0.0, 0.0]), solver.home()).best
    t_travel = float(move_time_s(solver.home(), q_via, ctx[0].robot_model("fanuc_m6ib"), 30.0))
    assert tr.segments[1].t1_s == pytest.approx(np.ceil(t_travel / 0.005 - 1e-9) * 0.005)
    # touches are simulated to the nominal contact: 30 mm (the standoff) at 35 mm/s, the
    # shift 10 mm at 30 mm/s, each with 2000 mm/s² ramps, rounded up to 5 ms
    dur = [s.t1_s - s.t0_s for s in tr.segments]
    for i, (d_mm, v) in zip((4, 5, 6), ((30.0, 35.0), (10.0, 30.0), (30.0, 35.0))):
        assert dur[i] == pytest.approx(np.ceil((d_mm / v + v / 2000.0) / 0.005 - 1e-9) * 0.005, abs=1e-6)
    # the web touch ends 30 mm along (-0.707, 0, -0.707) from the touch start 42.4 mm above the start
    np.testing.assert_allclose(tcp_at(tr.segments[4].t1_s),
                               (900.0 - 21.213, -200.0, 300.0 + 42.426 - 21.213), atol=0.5)
    assert all(abs(s.t1_s / 0.005 - round(s.t1_s / 0.005)) < 1e-6 for s in tr.segments)
    assert rc.joint_travel_deg > 0 and rc.extra["min_singularity_measure"] > 0.01


def test_reversed_visit_welds_from_the_end_and_names_points_as_the_seam(tmp_path):
    seams = [_seam("W-1", (900.0, -200.0, 300.0), (900.0, 200.0, 300.0))]
    ctx = _ctx(tmp_path, _fanuc_cell(), seams, {"R1": [SeamVisit(seam="W-1", reversed=True)]})
    rep = _check(ctx, motion={"home_at_end": False})
    tr = read_trajectory(tmp_path / rep.files[0])
    from olp_core.kinematics.chain import kinematics_for

    kin = kinematics_for(ctx[0].robot_model("fanuc_m6ib"))
    last = kin.to_controller(tr.positions[-1])
    tcp_y = kin.fk(last)[1][1, 3]
    assert tcp_y == pytest.approx(-200.0, abs=1.0)  # ends near the seam's start (its retreat = approach point)


def test_same_inputs_give_byte_identical_files(tmp_path):
    seams = [_seam("W-1", (900.0, -200.0, 300.0), (900.0, 200.0, 300.0))]
    out = []
    for k in range(2):
        d = tmp_path / str(k)
        d.mkdir()
        ctx = _ctx(d, _fanuc_cell(), seams, {"R1": [SeamVisit(seam="W-1")]})
        rep = _check(ctx, KinematicChecker.Options(collision=False))
        out.append(((d / rep.files[0]).read_bytes(), rep.model_dump_json()))
    assert out[0] == out[1]


def test_gantry_robot_welds_a_long_seam_by_moving_the_gantry(tmp_path):
    cell = Cell(gantry=Gantry(span_x_mm=(0.0, 9500.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0)),
                robots=[RobotMount(name="G1", model="dsme_gantry_robot", gantry=True,
                                   zone=Zone(x_min_mm=0.0, x_max_mm=9500.0))])
    rpy = (-135.0, 0.0, 0.0)  # torch 45° down towards +y: a fillet
    seams = [_seam("W-1", (500.0, 300.0, 0.0), (3500.0, 300.0, 0.0), rpy=rpy, speed=50.0)]
    ctx = _ctx(tmp_path, cell, seams, {"G1": [SeamVisit(seam="W-1")]})
    rep = _check(ctx, KinematicChecker.Options(collision=False, trajectory="npz"))
    rc = rep.robots[0]
    assert rc.reachable == rc.points == 4 and rc.unreachable == []
    assert rep.files == ["check/G1.trajectory.npz"]
    tr = read_trajectory(tmp_path / rep.files[0])
    weld = tr.positions[tr.arc_on]
    assert weld[:, 0].max() - weld[:, 0].min() == pytest.approx(3000.0, abs=10.0)  # gantry X travels along
    assert np.ptp(weld[:, 4:], axis=0).max() < 1e-6  # the arm keeps still: constant torch, straight seam
    assert rc.extra["gantry_travel_mm"] > 6000.0
