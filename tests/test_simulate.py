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


def _two_seam_program():
    """A semicircle welded down-hand (linear, circular and linear moves) and a seam 10 m
    beyond the gantry's Y travel."""
    from olp_core.domain import NeutralProgram, ProgramPoint, Step

    down = (180.0, 0.0, 0.0)
    p = [("via1", (3000.0, 0.0, 600.0), "via", None), ("app", (3000.0, 0.0, 100.0), "approach", "S1"),
         ("s", (3000.0, 0.0, 0.0), "start", "S1"), ("m", (3200.0, 200.0, 0.0), "mid", "S1"),
         ("e", (3400.0, 0.0, 0.0), "end", "S1"), ("ret", (3400.0, 0.0, 100.0), "retreat", "S1"),
         ("via2", (3400.0, 0.0, 600.0), "via", None), ("far_app", (3000.0, 10000.0, 100.0), "approach", "S2"),
         ("far_s", (3000.0, 10000.0, 0.0), "start", "S2"), ("far_e", (3400.0, 10000.0, 0.0), "end", "S2")]
    pts = [ProgramPoint(name=n, position=x, rpy_deg=down, role=r, seam=s) for n, x, r, s in p]
    steps = [Step(kind="home", speed_pct=50.0), Step(kind="move_joint", point="via1", speed_pct=50.0),
             Step(kind="move_joint", point="app", speed_pct=30.0, seam="S1"),
             Step(kind="move_linear", point="s", speed_mm_s=50.0, seam="S1"), Step(kind="arc_on", seam="S1"),
             Step(kind="move_circular", via="m", point="e", speed_mm_s=8.0, seam="S1"),
             Step(kind="arc_off", seam="S1"), Step(kind="move_linear", point="ret", speed_mm_s=50.0, seam="S1"),
             Step(kind="move_joint", point="via2", speed_pct=50.0),
             Step(kind="move_joint", point="far_app", speed_pct=30.0, seam="S2"),
             Step(kind="move_linear", point="far_s", speed_mm_s=50.0, seam="S2"),
             Step(kind="move_linear", point="far_e", speed_mm_s=8.0, seam="S2"), Step(kind="home", speed_pct=50.0)]
    return NeutralProgram(name="demo", robot="G1", block="b", points=pts, steps=steps)


def test_point_configurations_are_the_simulations_at_every_point(model):
    from olp_core.domain import GantryStation, SeamPlan, StationRule
    from olp_core.motion.planner import TrajectoryRecorder
    from olp_core.simulate import point_configurations, pose_of_point, record_program, robot_simulator

    cell = _cell()
    sim = robot_simulator(model, cell.robots[0], cell)
    prog = _two_seam_program()
    found = point_configurations(sim, prog)
    # the seam beyond the gantry's travel is not reached: neither its points nor a via before it
    assert sorted(found) == ["app", "e", "m", "ret", "s", "via1", "via2"]
    home = sim.solver.home()
    out = record_program(sim, prog, home, TrajectoryRecorder(home))
    s1, s2 = out["seams"]
    assert (s1.mode, s2.mode) == ("hold", "unreachable")
    np.testing.assert_array_equal(found["app"], s1.q_approach)
    np.testing.assert_array_equal(found["ret"], s1.motions[-1].move.q_end)
    station = s1.gantry["station"]
    for name in ("app", "s", "m", "e", "ret"):  # the gantry holds the seam's station, the arm welds
        np.testing.assert_allclose(found[name][:4], station, atol=1e-9)
        tcp = sim.solver.tcp_world(found[name])
        tol = 0.05 if name == "m" else 1e-3  # the arc's via: from the move's 2 mm IK grid
        np.testing.assert_allclose(tcp[:3, 3], pose_of_point(prog.point(name))[:3, 3], atol=tol)
    # the vias: the gantry 500 mm higher above the approach and the retreat, the arm's pose kept
    for via, below in (("via1", "app"), ("via2", "ret")):
        d = found[via] - found[below]
        assert d[2] == pytest.approx(500.0, abs=1e-9) and np.abs(np.delete(d, 2)).max() < 1e-9
    # the plan's choice replayed gives the same configurations
    st = s1.gantry["station"]
    choice = SeamPlan(seam="S1", mode="hold", rule=StationRule(standoff_mm=s1.rule[0], height_mm=s1.rule[1]),
                      station=GantryStation(x_mm=st[0], y_mm=st[1], z_mm=st[2], heading_deg=st[3]),
                      approach_joints=[float(x) for x in s1.q_approach])
    replayed = point_configurations(sim, prog, choices={"S1": choice})
    assert sorted(replayed) == sorted(found)
    for name in found:
        np.testing.assert_allclose(replayed[name], found[name], atol=1e-9)


def test_touch_aligned_heading_turns_the_gantry_to_the_search(model):
    """A fillet whose torch points along +y (the station rule's heading 90°) and whose web
    search runs at 60° azimuth: with ``gantry_touch_aligned`` the gantry tracks the seam at
    60° (the search along the arm's X axis), at the approach 500 mm behind it (the 500/1900
    rule) and 1900 mm above it; without, at 90°."""
    from olp_core.domain import NeutralProgram, ProgramPoint, Step
    from olp_core.simulate import robot_simulator

    rpy = (-135.0, 0.0, 0.0)
    pts = [ProgramPoint(name="app", position=(3000.0, -50.0, 50.0), rpy_deg=rpy, role="approach", seam="S1"),
           ProgramPoint(name="s", position=(3000.0, 0.0, 0.0), rpy_deg=rpy, role="start", seam="S1"),
           ProgramPoint(name="e", position=(3400.0, 0.0, 0.0), rpy_deg=rpy, role="end", seam="S1"),
           ProgramPoint(name="ret", position=(3400.0, -50.0, 50.0), rpy_deg=rpy, role="retreat", seam="S1")]
    c, s = np.cos(np.radians(60.0)), np.sin(np.radians(60.0))
    steps = [Step(kind="move_joint", point="app", speed_pct=30.0, seam="S1"),
             Step(kind="touch", direction=(c, s, 0.0), distance_mm=40.0, speed_mm_s=10.0, seam="S1"),
             Step(kind="move_linear", point="s", speed_mm_s=50.0, seam="S1"), Step(kind="arc_on", seam="S1"),
             Step(kind="move_linear", point="e", speed_mm_s=8.0, seam="S1"), Step(kind="arc_off", seam="S1"),
             Step(kind="move_linear", point="ret", speed_mm_s=50.0, seam="S1")]
    prog = NeutralProgram(name="t", robot="G1", block="b", points=pts, steps=steps)
    cell = _cell()
    got = {}
    for aligned in (False, True):
        sim = robot_simulator(model, cell.robots[0], cell, MotionSettings(gantry_touch_aligned=aligned))
        res = sim.plan_seam("S1", steps, prog, sim.solver.home())
        assert res.mode == "track" and res.rule == (500.0, 1900.0) and res.issues == []
        got[aligned] = (res.gantry["heading_deg"], res.q_approach[:4])
    assert got[False][0] == pytest.approx(90.0, abs=1e-9) and got[True][0] == pytest.approx(60.0, abs=1e-9)
    np.testing.assert_allclose(got[False][1], (3000.0, -550.0, 1950.0, 90.0), atol=1e-6)
    np.testing.assert_allclose(got[True][1], (3000.0 - 500.0 * c, -50.0 - 500.0 * s, 1950.0, 60.0), atol=1e-6)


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
