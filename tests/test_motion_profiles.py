"""Trapezoidal profiles, synchronised joint moves, Cartesian moves, 5 ms / 16 ms sampling."""

from __future__ import annotations

import math

import numpy as np
import pytest

from olp_core.geometry.rotations import pose_from_xyzwpr
from olp_core.kinematics.solver import RobotSolver
from olp_core.motion.io import SampledTrajectory, read_trajectory, write_trajectory
from olp_core.motion.planner import MotionPlanner, TrajectoryRecorder
from olp_core.motion.profiles import Trapezoid, move_time_s, trapezoid_time_s
from olp_core.motion.trajectory import INTERPOLATION_S
from olp_fanuc.robot_models import MODELS

DT = INTERPOLATION_S


@pytest.fixture(scope="module")
def m6ib():
    return MODELS["fanuc_m6ib"]()


@pytest.fixture(scope="module")
def planner(m6ib):
    return MotionPlanner(RobotSolver(m6ib))


def test_trapezoid_and_triangle_times():
    # 90° at 150°/s, 375°/s²: 0.4 s up, 0.2 s cruise, 0.4 s down
    assert trapezoid_time_s(90.0, 150.0, 375.0) == pytest.approx(1.0)
    # 10° never reaches 150°/s (needs 60°): triangle 2·sqrt(10/375)
    assert trapezoid_time_s(10.0, 150.0, 375.0) == pytest.approx(2 * math.sqrt(10 / 375))
    assert trapezoid_time_s(0.0, 150.0, 375.0) == 0.0
    p = Trapezoid.fastest(150.0 / 90.0, 375.0 / 90.0)
    assert p.duration == pytest.approx(1.0) and p.t_acc == pytest.approx(0.4)
    assert p.s([0.0, 0.4, 0.5, 1.0]) == pytest.approx([0.0, 1 / 3, 0.5, 1.0])


def test_synchronised_move_time_hand_computed(m6ib):
    # J1 90° limits (1.0 s); J2 30° alone would take 30/160 + 0.4 → J1 dictates
    assert move_time_s([0] * 6, [90, 30, 0, 0, 0, 0], m6ib) == pytest.approx(1.0)
    # J6 400° (520°/s, 1300°/s²) limits both bounds: 400/520 + 0.4
    assert move_time_s([0] * 6, [90, 0, 0, 0, 0, 400], m6ib) == pytest.approx(400 / 520 + 0.4)
    # 50 % speed: J1 at 75°/s: 90/75 + 75/375
    assert move_time_s([0] * 6, [90, 0, 0, 0, 0, 0], m6ib, 50.0) == pytest.approx(1.2 + 0.2)
    # vectorised over many pairs, same as one at a time
    rng = np.random.default_rng(1)
    a, b = rng.uniform(-90, 90, (200, 6)), rng.uniform(-90, 90, (200, 6))
    many = move_time_s(a, b, m6ib)
    assert many.shape == (200,)
    assert many == pytest.approx([float(move_time_s(x, y, m6ib)) for x, y in zip(a, b)])
    assert move_time_s(a[0], a[0], m6ib) == 0.0


def test_joint_move_respects_limits_and_finishes_together(planner, m6ib):
    q0 = np.array([0.0, 0.0, 0.0, 0.0, -90.0, 0.0])
    q1 = np.array([90.0, 30.0, -20.0, 100.0, 10.0, 250.0])
    mv = planner.joint(q0, q1)
    sp = mv.setpoints()
    assert len(sp) == math.ceil(mv.duration_s / DT - 1e-9) == mv.n_steps()
    assert sp[-1] == pytest.approx(q1)
    path = np.vstack([q0, sp])
    vel = np.diff(path, axis=0) / DT
    acc = np.diff(vel, axis=0) / DT
    v = np.asarray(m6ib.max_speed_deg_s)
    a = np.asarray(m6ib.max_accel_deg_s2)
    assert np.all(np.abs(vel) <= v * (1 + 1e-9))
    assert np.all(np.abs(acc[:-1]) <= a * (1 + 1e-6))
    # straight line in joint space: every joint at the same fraction of its travel
    frac = (sp - q0) / (q1 - q0)
    assert np.ptp(frac, axis=1).max() < 1e-12
    assert mv.duration_s == pytest.approx(float(move_time_s(q0, q1, m6ib)))


def test_linear_move_stays_on_the_line_at_the_speed(planner):
    s = planner.solver
    q0 = s.solve(pose_from_xyzwpr([900, -300, 0, 180, 0, 0]), [0, 0, 0, 0, -90, 0]).best
    mv = planner.linear(q0, pose_from_xyzwpr([900, 300, 0, 180, 0, 0]), 100.0)
    assert mv.duration_s == pytest.approx(600 / 100 + 100 / 2000)  # trapezoid at 2000 mm/s²
    sp = mv.setpoints()
    tcp = s.kin.fk_tcp_many(sp)
    assert np.abs(tcp[:, 0, 3] - 900).max() < 1e-6 and np.abs(tcp[:, 2, 3]).max() < 1e-6
    assert np.abs(tcp[:, :3, :3] - tcp[0, :3, :3]).max() < 1e-9
    mid = len(sp) // 2
    assert (tcp[mid + 1, 1, 3] - tcp[mid, 1, 3]) / DT == pytest.approx(100.0, abs=1e-6)
    # the grid variant (exact=False) follows the same path within micrometres
    grid = MotionPlanner(s, exact=False).linear(q0, pose_from_xyzwpr([900, 300, 0, 180, 0, 0]), 100.0).setpoints()
    assert np.abs(s.kin.fk_tcp_many(grid[::10])[:, 0, 3] - 900).max() < 1e-3


def test_linear_move_is_slowed_down_where_a_joint_would_be_too_fast(planner, m6ib):
    s = planner.solver
    start = pose_from_xyzwpr([400, -300, 100, 180, 0, 0])
    q0 = s.solve(start, [0, 0, 0, 0, -90, 0]).best
    mv = planner.linear(q0, pose_from_xyzwpr([400, 300, 100, 180, 0, 0]), 2000.0)
    assert mv.slowdown > 1.0  # J1 would need ~2000/400 rad/s
    sp = np.vstack([q0, mv.setpoints()])
    vel = np.abs(np.diff(sp, axis=0)) / DT
    assert np.all(vel <= np.asarray(m6ib.max_speed_deg_s) * 1.01)


def test_circular_move_passes_through_the_via_point(planner):
    s = planner.solver
    q0 = s.solve(pose_from_xyzwpr([900, 0, 0, 180, 0, 0]), [0, 0, 0, 0, -90, 0]).best
    via = pose_from_xyzwpr([1000, 100, 0, 180, 0, 0])
    end = pose_from_xyzwpr([1100, 0, 0, 180, 0, 0])
    mv = planner.circular(q0, via, end, 50.0)
    assert mv.length_mm == pytest.approx(math.pi * 100)
    tcp = s.kin.fk_tcp_many(mv.setpoints())
    r = np.hypot(tcp[:, 0, 3] - 1000, tcp[:, 1, 3])
    assert np.abs(r - 100).max() < 1e-6
    assert tcp[:, 1, 3].max() == pytest.approx(100.0, abs=1e-3)
    assert tcp[-1, :3, 3] == pytest.approx([1100, 0, 0], abs=1e-6)


def test_recorder_samples_every_16_ms_from_the_5_ms_setpoints(planner):
    q0 = np.array([0.0, 0.0, 0.0, 0.0, -90.0, 0.0])
    mv = planner.joint(q0, [90.0, 0, 0, 0, -90.0, 0])  # 1.0 s = 200 setpoints
    rec = TrajectoryRecorder(q0)
    rec.add(mv, line=1)
    p = rec.positions()
    assert rec.time_s == pytest.approx(1.0)
    assert len(p) == 63  # t = 0, 16, ..., 992 ms
    assert p[1] == pytest.approx(mv.positions_at(0.015)[0])  # setpoint 3 = floor(16/5)
    assert p[5] == pytest.approx(mv.positions_at(0.080)[0])  # setpoint 16
    assert p[62] == pytest.approx(mv.positions_at(0.990)[0])  # setpoint 198
    rec.add(planner.joint(mv.q_end, q0), line=2)
    assert rec.segments[1].t0_s == pytest.approx(1.0) and rec.segments[1].t1_s == pytest.approx(2.0)
    assert rec.joint_travel()[0] == pytest.approx(180.0, abs=0.5)


def test_trajectory_files_round_trip_and_are_deterministic(tmp_path, m6ib):
    rng = np.random.default_rng(0)
    tr = SampledTrajectory("R1", "fanuc_m6ib", list(m6ib.joint_names), rng.normal(size=(30, 6)),
                           np.arange(30) % 2 == 0, np.arange(30) // 10)
    pj = write_trajectory(tr, tmp_path / "a", "json")
    pn = write_trajectory(tr, tmp_path / "a", "npz")
    pn2 = write_trajectory(tr, tmp_path / "b", "npz")
    assert pj.name == "a.trajectory.json" and pn.name == "a.trajectory.npz"
    assert pn.read_bytes() == pn2.read_bytes()
    for p in (pj, pn):
        back = read_trajectory(p)
        assert back.positions == pytest.approx(tr.positions, abs=0)
        assert list(back.arc_on) == list(tr.arc_on) and list(back.line) == list(tr.line)
    assert write_trajectory(tr, tmp_path / "c").suffix == ".json"  # auto: short → JSON
    assert np.load(pn)["positions"].shape == (30, 6)
