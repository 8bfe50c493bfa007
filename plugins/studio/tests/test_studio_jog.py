"""Joint jog and coordinate jog with the core's kinematics (FANUC M-6iB on the floor, and the
DSME gantry robot): exact displacements, the branch kept, limits, reach and singularity."""

from __future__ import annotations

import numpy as np
import pytest

from olp_studio.jog import Jogger, jog_delta

Q0 = [10.0, 20.0, -10.0, 30.0, -40.0, 50.0]


@pytest.fixture(scope="module")
def floor_solver(plugins):
    from olp_core.domain import RobotMount
    from olp_core.kinematics.solver import RobotSolver

    model = plugins.registry.get("robot_model", "fanuc_m6ib").impl()
    return RobotSolver(model, RobotMount(name="R1", model="fanuc_m6ib", base=(1000.0, 500.0, 450.0, 30.0)))


def _angle_deg(r_a, r_b) -> float:
    c = (np.trace(r_a.T @ r_b) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def test_plus_10_mm_along_tool_z_moves_the_tcp_by_exactly_that(floor_solver):
    j = Jogger(floor_solver, Q0)
    t0 = j.tcp_world()
    r = j.cartesian_jog("tool", (0.0, 0.0, 10.0))
    assert r.ok, r.message
    t1 = j.tcp_world()
    np.testing.assert_allclose(t1[:3, 3] - t0[:3, 3], 10.0 * t0[:3, 2], atol=1e-6)
    assert _angle_deg(t0[:3, :3], t1[:3, :3]) < 1e-6
    assert r.branch == r.current_branch is not None  # a small jog keeps the arm's branch
    assert np.max(np.abs(r.q - np.asarray(Q0))) < 2.0  # and moves the joints a little


def test_world_base_and_object_frames(floor_solver):
    w_o = np.eye(4)
    w_o[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]  # the block turned 90 deg about Z
    j = Jogger(floor_solver, Q0, world_object=w_o)
    t0 = j.tcp_world()
    assert j.cartesian_jog("world", (5.0, 0.0, 0.0)).ok
    np.testing.assert_allclose(j.tcp_world()[:3, 3] - t0[:3, 3], [5.0, 0.0, 0.0], atol=1e-6)
    t0 = j.tcp_world()
    assert j.cartesian_jog("object", (5.0, 0.0, 0.0)).ok  # object x = world y
    np.testing.assert_allclose(j.tcp_world()[:3, 3] - t0[:3, 3], [0.0, 5.0, 0.0], atol=1e-6)
    t0 = j.tcp_world()
    assert j.cartesian_jog("base", (4.0, 0.0, 0.0)).ok  # the base turned 30 deg about Z
    c, s = np.cos(np.radians(30.0)), np.sin(np.radians(30.0))
    np.testing.assert_allclose(j.tcp_world()[:3, 3] - t0[:3, 3], [4.0 * c, 4.0 * s, 0.0], atol=1e-6)
    np.testing.assert_allclose(j.frame_world("base")[:3, 3], [1000.0, 500.0, 450.0], atol=1e-9)


def test_rotation_about_tool_z_turns_in_place(floor_solver):
    j = Jogger(floor_solver, Q0)
    t0 = j.tcp_world()
    r = j.cartesian_jog("tool", drpy_deg=(0.0, 0.0, 10.0))
    assert r.ok, r.message
    t1 = j.tcp_world()
    np.testing.assert_allclose(t1[:3, 3], t0[:3, 3], atol=1e-6)
    assert _angle_deg(t0[:3, :3], t1[:3, :3]) == pytest.approx(10.0, abs=1e-6)
    np.testing.assert_allclose(t1[:3, 2], t0[:3, 2], atol=1e-9)  # about its own z: z stays


def test_jog_delta_about_world_z_keeps_the_point():
    t = np.eye(4)
    t[:3, 3] = [100.0, 0.0, 0.0]
    out = jog_delta(np.eye(3), t, (0, 0, 0), (0, 0, 90.0))
    np.testing.assert_allclose(out[:3, 3], [100.0, 0.0, 0.0])
    np.testing.assert_allclose(out[:3, 0], [0.0, 1.0, 0.0], atol=1e-12)


def test_out_of_reach_says_so_and_the_robot_stays(floor_solver):
    j = Jogger(floor_solver, Q0)
    r = j.cartesian_jog("world", (5000.0, 0.0, 0.0))
    assert not r.ok and r.message.startswith("out_of_reach")
    assert r.branches == 0
    np.testing.assert_array_equal(j.q, Q0)


def test_joint_jog_clamps_at_the_limit(floor_solver):
    j = Jogger(floor_solver, [169.0, 0.0, 0.0, 0.0, -90.0, 0.0])
    r = j.joint_jog(0, 5.0)
    assert r.ok and r.clamped and j.q[0] == 170.0
    assert "J1" in r.message or "joint_1" in r.message
    assert any("from its upper limit 170" in s for s in r.near_limits)
    r = j.joint_jog(1, -2.5)
    assert not r.clamped and j.q[1] == -2.5
    with pytest.raises(IndexError):
        j.set_joint(6, 0.0)


def test_a_jog_into_the_wrist_singularity_is_refused_and_never_flips_the_arm(floor_solver):
    q0 = [0.0, 10.0, -10.0, 0.0, -2.0, 0.0]
    j = Jogger(floor_solver, q0)
    assert 0.01 < j.singularity() < 0.05
    r = j.cartesian_jog("tool", drpy_deg=(0.0, 1.0, 0.0))  # J5 -2 → about -1 deg: the wrist axes nearly line up
    assert not r.ok and r.message.startswith("singular"), r.message
    assert r.singularity == pytest.approx(j.singularity()) and r.branch == r.current_branch
    np.testing.assert_array_equal(j.q, q0)  # not moved (another branch, J2 at 93 deg, is not taken)
    r = j.cartesian_jog("tool", drpy_deg=(0.0, 3.0, 0.0))  # through J5 = 0 to +1.5 deg: the other wrist branch
    assert not r.ok and r.message.startswith("branch_change"), r.message
    assert (r.current_branch, r.branch) == (3, 2) and r.branches == 8


def test_gantry_base_frame_moves_with_the_gantry(plugins):
    from olp_core.domain import Cell, Gantry, RobotMount, Zone
    from olp_core.kinematics.solver import RobotSolver

    model = plugins.registry.get("robot_model", "dsme_gantry_robot").impl()
    mount = RobotMount(name="R1", model="dsme_gantry_robot", gantry=True,
                       zone=Zone(x_min_mm=0.0, x_max_mm=9500.0))
    cell = Cell(gantry=Gantry(span_x_mm=(0.0, 9500.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0)),
                robots=[mount])
    solver = RobotSolver(model, mount, cell)
    q = solver.home()
    q[:4] = [3000.0, 0.0, 2500.0, 0.0]
    j = Jogger(solver, q)
    b0, t0 = j.frame_world("base"), j.tcp_world()
    assert j.joint_jog(0, 100.0).ok
    np.testing.assert_allclose(j.frame_world("base")[:3, 3] - b0[:3, 3], [100.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(j.tcp_world()[:3, 3] - t0[:3, 3], [100.0, 0.0, 0.0], atol=1e-9)
    t1 = j.tcp_world()
    r = j.cartesian_jog("world", (0.0, 0.0, -10.0))  # the arm moves, the gantry holds
    assert r.ok, r.message
    assert j.q[0] == 3100.0 and j.q[2] == 2500.0
    np.testing.assert_allclose(j.tcp_world()[:3, 3] - t1[:3, 3], [0.0, 0.0, -10.0], atol=1e-6)
