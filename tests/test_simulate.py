"""olp_core.simulate, the simulation API the checker and the DSME emulator share: settings
equal to the checker's defaults, solvers with their own kinematics, station rules, the
collision probe."""

from __future__ import annotations

import numpy as np
import pytest

from olp_core.domain.block import Block, BlockGeometry, Mesh
from olp_core.domain.cell import Cell, Gantry, Placement, RobotMount, Zone
from olp_core.geometry.rotations import pose_from_xyzwpr
from olp_core.motion.planner import MotionPlanner
from olp_core.plugins import load_plugins
from olp_core.simulate import (
    INTERPOLATION_S,
    SAMPLE_S,
    MotionSettings,
    collision_probe,
    program_simulator,
    robot_solver,
)


@pytest.fixture(scope="module")
def model():
    return load_plugins().registry.get("robot_model", "dsme_gantry_robot").impl()


def _cell() -> Cell:
    return Cell(gantry=Gantry(span_x_mm=(0.0, 9500.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0)),
                robots=[RobotMount(name="G1", model="dsme_gantry_robot", gantry=True,
                                   zone=Zone(x_min_mm=0.0, x_max_mm=9500.0))])


def test_settings_are_the_plan_stages_defaults():
    from olp_core.plan.standard import StandardPlanner

    s = MotionSettings()
    assert StandardPlanner.Options().motion == s
    assert (s.singular_below, s.gantry_standoff_mm, s.gantry_height_mm, s.gantry_zone_margin_mm) == (
        0.01, 1000.0, 1500.0, 450.0)
    assert [tuple(x) for x in s.gantry_stations_mm] == [(500.0, 1900.0), (700.0, 1700.0)]
    assert (INTERPOLATION_S, SAMPLE_S) == (0.005, 0.016)


def test_a_solver_with_its_own_kinematics_solves_like_the_shared_one(model):
    cell = _cell()
    shared = robot_solver(model, cell.robots[0], cell)
    own = robot_solver(model, cell.robots[0], cell, singular_below=0.005, own_kinematics=True)
    assert own.kin is not shared.kin and own.ik.singular_below == 0.005 and shared.ik.singular_below == 0.01
    assert own.gantry == shared.gantry and own.gantry.x_mm == (450.0, 9050.0)  # 450 mm zone margin
    t = pose_from_xyzwpr(np.array([3000.0, 500.0, 200.0, -135.0, 0.0, 0.0]))
    q_own = own.solve(t, own.home()).best
    np.testing.assert_array_equal(q_own, shared.solve(t, shared.home()).best)
    np.testing.assert_allclose(own.tcp_world(q_own), t, atol=1e-6)


def test_station_rules_and_the_rule_a_plan_used(model):
    cell = _cell()
    solver = robot_solver(model, cell.robots[0], cell)
    sim = program_simulator(solver, MotionPlanner(solver))
    rules = sim.station_rules()
    assert [(r.standoff_mm, r.height_mm) for r in rules] == [(500.0, 1900.0), (700.0, 1700.0), (1000.0, 1500.0)]

    class Point:
        position = (3000.0, 500.0, 200.0)
        rpy_deg = (-135.0, 0.0, 0.0)

    t = pose_from_xyzwpr(np.array([*Point.position, *Point.rpy_deg]))
    base = solver.gantry
    solver.gantry = rules[1]
    q = solver.solve(t, solver.home(), heading_deg=0.0).best  # the 700/1700 rule
    solver.gantry = base
    # the torch points along +y: heading 90°, the mount 700 mm behind (−y) and 1700 mm above
    np.testing.assert_allclose(q[:4], (3000.0, 500.0 - 700.0, 200.0 + 1700.0, 90.0), atol=1e-9)
    assert sim.station_rule_of(Point, q) == rules[1]
    assert solver.gantry is base  # unchanged
    q_default = q.copy()
    q_default[:4] = (3000.0, 500.0 - 1000.0, 200.0 + 1500.0, 90.0)
    assert sim.station_rule_of(Point, q_default) == base
    q_other = q.copy()
    q_other[:4] = (1234.0, 0.0, 2000.0, 90.0)  # no rule puts the gantry there: the solver's own rule
    assert sim.station_rule_of(Point, q_other) is base


def test_collision_probe_finds_a_plate_through_the_torch_and_nothing_in_free_space(model):
    pytest.importorskip("fcl")
    cell = _cell()
    mount = cell.robots[0]
    solver = robot_solver(model, mount, cell)
    q = solver.home()
    tcp = solver.tcp_world(q)[:3, 3]
    free = collision_probe("G1", model, mount, None, None, tip_tolerance_mm=10.0)
    assert free.issues_at(solver.kin.to_urdf(q)) == []
    # a 2 m × 2 m plate, 20 mm thick, 300 mm above the TCP: the torch and wrist pass through it
    x, y, z = tcp
    zt = z + 300.0
    v = [(x - 1000, y - 1000, zt - 10), (x + 1000, y - 1000, zt - 10), (x + 1000, y + 1000, zt - 10),
         (x - 1000, y + 1000, zt - 10), (x - 1000, y - 1000, zt + 10), (x + 1000, y - 1000, zt + 10),
         (x + 1000, y + 1000, zt + 10), (x - 1000, y + 1000, zt + 10)]
    f = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7),
         (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    block = Block(name="plate", geometry=BlockGeometry(meshes=[Mesh(name="P1", vertices=v, faces=f)]))
    hit = collision_probe("G1", model, mount, block, Placement(), tip_tolerance_mm=10.0)
    issues = hit.issues_at(solver.kin.to_urdf(q))
    assert issues and "P1" in issues[0].detail


def test_the_example_of_docs_simulation_md_prints_what_the_doc_says(capsys):
    import re
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "simulation.md").read_text(encoding="utf-8")
    (code,) = re.findall(r"```python\n(.*?)```", doc, flags=re.S)
    exec(compile(code, "docs/simulation.md", "exec"), {})
    printed = capsys.readouterr().out.strip()
    assert printed == "hold 50.004 78.265 4892"
    assert f"It prints `{printed}`" in doc


@pytest.mark.parametrize("name", ["dsme_gantry_robot", "fanuc_m6ib"])
def test_tcp_poses_of_many_configurations_are_the_single_ones_bit_for_bit(name):
    robot = load_plugins().registry.get("robot_model", name).impl()
    gantry = name == "dsme_gantry_robot"
    mount = RobotMount(name="R1", model=name, gantry=gantry, zone=Zone(x_min_mm=0.0, x_max_mm=3000.0)) if gantry \
        else RobotMount(name="R1", model=name, base=(400.0, -250.0, 30.0, 35.0))
    solver = robot_solver(robot, mount, _cell() if gantry else None)
    lo, hi = solver.kin.lower, solver.kin.upper
    qs = lo + (hi - lo) * np.random.default_rng(3).random((500, solver.kin.n))
    one = np.stack([solver.tcp_world(q) for q in qs])
    many = solver.tcp_world_many(qs)
    assert many.shape == (500, 4, 4) and np.array_equal(many, one)
    assert np.array_equal(solver.kin.tcp_poses(qs, "urdf"), np.stack([solver.kin.tcp_pose(q, "urdf") for q in qs]))
    assert solver.tcp_world_many(qs[:0]).shape == (0, 4, 4)
