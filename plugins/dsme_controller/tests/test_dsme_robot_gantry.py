"""The DSME hanging robot on its four-axis gantry: model, station rule, reach over a plate."""

from __future__ import annotations

import numpy as np
import pytest

from olp_core.domain import Cell, Gantry, RobotMount, Zone
from olp_core.kinematics.chain import Kinematics
from olp_core.geometry.rotations import rotation_angle_deg
from olp_core.kinematics.solver import RobotSolver
from olp_dsme_controller.robot_models import MODELS


def _cell(zone=(0.0, 9500.0)) -> Cell:
    return Cell(gantry=Gantry(span_x_mm=(0.0, 9500.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0)),
                robots=[RobotMount(name="R1", model="dsme_gantry_robot", gantry=True,
                                   zone=Zone(x_min_mm=zone[0], x_max_mm=zone[1]))])


def _torch_pose(p, u, travel) -> np.ndarray:
    z = np.asarray(u, float) / np.linalg.norm(u)
    x = np.asarray(travel, float) - z * np.dot(travel, z)
    x /= np.linalg.norm(x)
    t = np.eye(4)
    t[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    t[:3, 3] = p
    return t


def test_model_structure_and_gantry_placement():
    m = MODELS["dsme_gantry_robot"]()
    kin = Kinematics(m)
    assert m.joint_names[:4] == ["gantry_x", "gantry_y", "gantry_z", "gantry_r"]
    assert list(kin.prismatic) == [True, True, True] + [False] * 7
    assert m.mount == "hanging" and m.convention == "urdf"
    links = kin.link_poses(np.zeros(10))
    for name in ("gantry_bridge", "gantry_carriage", "gantry_column", "gantry_head", "arm_base",
                 "link_1", "link_6", "flange", "torch", "tcp"):
        assert name in links
    # mount point at (x, y, z); the arm hangs (its z axis points down)
    a = kin.frame_pose([1000, 500, 2000, 30, 0, 0, 0, 0, 0, 0], "arm_base")
    assert a[:3, 3] == pytest.approx([1000, 500, 2000], abs=1e-9)
    assert a[:3, 2] == pytest.approx([0, 0, -1], abs=1e-12)
    assert a[:3, 0] == pytest.approx([np.cos(np.radians(30)), np.sin(np.radians(30)), 0], abs=1e-12)
    # arm at zero: wrist centre 150 + 750 out, 450 + 700 + 120 down, flange 100 further out
    f = kin.frame_pose([0, 0, 3000, 0, 0, 0, 0, 0, 0, 0], "flange")
    assert f[:3, 3] == pytest.approx([1000, 0, 3000 - 1270], abs=1e-9)


def test_station_rule_clamps_to_zone_and_spans():
    cell = _cell((3400.0, 5800.0))
    s = RobotSolver(MODELS["dsme_gantry_robot"](), cell.robots[0], cell)
    g = s.gantry
    assert g.x_mm == (3400.0, 5800.0) and g.y_mm == (-2500.0, 2500.0) and g.z_mm == (1500.0, 3500.0)
    st = g.station([[4000.0, 0.0, 100.0], [100.0, 3000.0, 2500.0]], 90.0)
    assert st[0] == pytest.approx([4000.0, -1000.0, 1600.0, 90.0])
    assert st[1] == pytest.approx([3400.0, 2000.0, 3500.0, 90.0])
    # torch pointing +y (down 45°) → heading 90°; nearly vertical torch keeps the previous
    t_y = _torch_pose([0, 0, 0], [0, 0.707, -0.707], [1, 0, 0])
    t_v = _torch_pose([0, 0, 0], [0.01, 0.0, -1.0], [1, 0, 0])
    t_mx = _torch_pose([0, 0, 0], [-0.707, 0.0, -0.707], [0, 1, 0])
    h = g.headings_for_poses(np.stack([t_y, t_v, t_mx]), 0.0)
    assert h == pytest.approx([90.0, 90.0, 180.0])
    assert g.headings_for_poses(t_mx[None], -170.0) == pytest.approx([-180.0])


def test_gantry_robot_reaches_a_7200_by_3000_plate():
    """Fillet-like torch poses (45° down, four directions, and down-hand) on a 9 × 5 grid
    over a 7200 × 3000 mm plate at z = 0 are all reached inside the cell's ranges."""
    cell = _cell()
    s = RobotSolver(MODELS["dsme_gantry_robot"](), cell.robots[0], cell)
    q = s.home()
    n_ok = 0
    dirs = [([0, 0.707, -0.707], [1, 0, 0]), ([0, -0.707, -0.707], [1, 0, 0]), ([0.707, 0, -0.707], [0, 1, 0]),
            ([-0.707, 0, -0.707], [0, 1, 0]), ([0, 0, -1], [1, 0, 0])]
    for x in np.linspace(500.0, 7700.0, 9):
        for y in np.linspace(-1500.0, 1500.0, 5):
            for u, travel in dirs:
                t = _torch_pose([x, y, 0.0], u, travel)
                sol = s.solve(t, q)
                qb = sol.best
                assert s.within_limits(qb)
                got = s.tcp_world(qb)
                assert np.linalg.norm(got[:3, 3] - t[:3, 3]) < 1e-6
                assert rotation_angle_deg(got[:3, :3], t[:3, :3]) < 1e-6
                assert sol.sigma[0] >= 0.01
                n_ok += 1
    assert n_ok == 9 * 5 * 5


def test_gantry_robot_chain_of_points_stays_on_one_branch():
    cell = _cell()
    s = RobotSolver(MODELS["dsme_gantry_robot"](), cell.robots[0], cell)
    poses = np.stack([_torch_pose([x, 200.0, 0.0], [0, 0.707, -0.707], [1, 0, 0]) for x in (1000, 1500, 2000)])
    q, errs = s.solve_chain(poses, s.home())
    assert errs == [None, None, None]
    # straight seam, constant torch: the gantry slides, the arm keeps its joints
    assert q[1, 4:] == pytest.approx(q[0, 4:], abs=1e-9) and q[2, 4:] == pytest.approx(q[0, 4:], abs=1e-9)
    assert q[1, 0] - q[0, 0] == pytest.approx(500.0) and q[2, 0] - q[1, 0] == pytest.approx(500.0)
