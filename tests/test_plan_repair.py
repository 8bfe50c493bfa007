"""Plan → verify → repair (olp_core.plan.repair): a floor robot beside walls and slots.

A FANUC M-6iB with the 22° gooseneck torch stands at the origin (base 450 mm up) over a
floor plate; a seam runs along Y at x = 800 mm with the torch straight down. Walls and
slots are plates placed beside it. Every kept visit is then verified by the check stage
(the same simulation and sweep): zero collisions by construction.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from olp_core.check.kinematic import KinematicChecker
from olp_core.context import StageContext
from olp_core.domain import (Block, BlockGeometry, Cell, GeometryClass, Mesh, RobotMount, RobotSequence, Seam,
                             SeamSet, SeamVisit, Sequence, TeachingPoint)
from olp_core.geometry.rotations import matrix_from_rpy_deg
from olp_core.plan.standard import StandardPlanner
from olp_core.plugins import load_plugins
from olp_core.stages import CheckInputs, PlanInputs

pytest.importorskip("fcl")

FLOOR = (450.0, -2000.0, -20.0), (2000.0, 2000.0, 0.0)  # beside the robot (its foot is the cell's layout)


def _box(name: str, lo, hi) -> Mesh:
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1),
         (x0, y1, z1)]
    f = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7),
         (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    return Mesh(name=name, vertices=v, faces=f)


def _seam(sid: str, start, end, rpy=(180.0, 0.0, 0.0)) -> Seam:
    z = matrix_from_rpy_deg(*rpy)[:, 2]
    tp = lambda role, p: TeachingPoint(role=role, position=tuple(float(c) for c in p), rpy_deg=rpy)  # noqa: E731
    return Seam(id=sid, joint="J-1", position="H", geometry_class=GeometryClass.HORIZONTAL_LINE,
                length_mm=float(np.linalg.norm(np.subtract(end, start))), thickness_mm=12.0, torch=tuple(z),
                points=[tp("start", start), tp("end", end)], approach=tp("approach", np.subtract(start, 100 * z)),
                retreat=tp("retreat", np.subtract(end, 100 * z)))


SEAM = _seam("W-1", (800.0, -150.0, 0.0), (800.0, 150.0, 0.0))


def _run(tmp_path: Path, seams: list[Seam], plates: list[Mesh], **plan_options):
    cell = Cell(robots=[RobotMount(name="R1", model="fanuc_m6ib", base=(0.0, 0.0, 450.0, 0.0))])
    ctx = StageContext(cell=cell, out_dir=tmp_path, plugins=load_plugins())
    block = Block(name="b", geometry=BlockGeometry(meshes=[_box("FLOOR", *FLOOR), *plates]))
    ss = SeamSet(block="b", classifier="test", seams=seams)
    seq = Sequence(sequencer="test", robots=[RobotSequence(robot="R1", visits=[SeamVisit(seam=s.id) for s in seams])])
    opts = StandardPlanner.Options(**{"touch": False, "verify": True, **plan_options})
    plan = StandardPlanner(opts).run(PlanInputs(block, ss, seq), ctx)
    check = KinematicChecker(KinematicChecker.Options(trajectory="none")).run(CheckInputs(block, ss, seq, plan), ctx)
    return plan, check, ctx


def _kept(plan) -> dict[str, str]:
    return {s.seam: s.attitude for r in plan.robots for s in r.seams}


def test_a_free_seam_keeps_its_nominal_attitude(tmp_path):
    plan, check, _ = _run(tmp_path, [SEAM], [])
    assert _kept(plan) == {"W-1": "nominal"} and plan.skipped == []
    assert plan.robots[0].seams[0].attempts == 1
    assert check.robots[0].collisions == [] and check.robots[0].unreachable == []


def test_a_wall_beside_the_seam_is_cleared_by_rolling_the_torch(tmp_path):
    # a 400 mm wall 130 mm from the seam on the robot's side: the nominal wrist hits it
    wall = _box("WALL", (650.0, -400.0, 0.0), (670.0, 400.0, 400.0))
    nominal, nominal_check, _ = _run(tmp_path / "a", [SEAM], [wall], verify=False)
    assert any("WALL" in c.detail for c in nominal_check.robots[0].collisions)
    plan, check, _ = _run(tmp_path / "b", [SEAM], [wall])
    sp = plan.robots[0].seams[0]
    assert sp.attitude.startswith("roll ") and "work" not in sp.attitude and sp.attempts >= 2
    assert check.robots[0].collisions == [] and check.robots[0].unreachable == []
    # the weld points stay where they are; only their orientation turned about the torch axis
    pts = {p.role: p for p in plan.robots[0].program.points if p.seam == "W-1"}
    assert pts["start"].position == SEAM.points[0].position
    z_new = matrix_from_rpy_deg(*pts["start"].rpy_deg)[:, 2]
    np.testing.assert_allclose(z_new, [0.0, 0.0, -1.0], atol=2e-3)


def test_a_seam_in_a_slot_goes_on_the_manual_list(tmp_path):
    # walls 30 mm either side of the seam, 500 mm high: no attitude gets the torch in
    walls = [_box("SLOT-A", (750.0, -400.0, 0.0), (770.0, 400.0, 500.0)),
             _box("SLOT-B", (830.0, -400.0, 0.0), (850.0, 400.0, 500.0))]
    other = _seam("W-2", (600.0, 500.0, 0.0), (600.0, 700.0, 0.0))
    plan, check, _ = _run(tmp_path, [SEAM, other], walls, torch_window={"max_variants": 12, "alternatives": 2})
    assert _kept(plan) == {"W-2": "nominal"}
    [skip] = plan.skipped
    assert skip.seam == "W-1" and skip.robot == "R1"
    # the torch itself cannot enter the slot: every attitude is refused before any simulation
    assert "refused by the tool's clearance alone" in skip.reason and "touches plate SLOT-" in skip.reason
    tried, refused = re.search(r"among (\d+) tried \((\d+) refused", skip.reason).groups()
    assert tried == refused
    # never programmed: no step of the program names it, and the check finds nothing
    assert all(st.seam != "W-1" for st in plan.robots[0].program.steps)
    assert check.robots[0].collisions == [] and check.robots[0].unreachable == []


def test_a_seam_out_of_reach_goes_on_the_manual_list(tmp_path):
    far = _seam("W-9", (4000.0, 0.0, 0.0), (4100.0, 0.0, 0.0))
    plan, check, _ = _run(tmp_path, [SEAM, far], [], torch_window={"max_variants": 4})
    assert _kept(plan) == {"W-1": "nominal"}
    [skip] = plan.skipped
    assert skip.seam == "W-9" and "out of reach" in skip.reason
    assert check.robots[0].unreachable == [] and check.robots[0].collisions == []


def test_the_verified_plan_is_deterministic(tmp_path):
    wall = _box("WALL", (650.0, -400.0, 0.0), (670.0, 400.0, 400.0))
    a, _, _ = _run(tmp_path / "a", [SEAM], [wall])
    b, _, _ = _run(tmp_path / "b", [SEAM], [wall])
    assert a.model_dump_json() == b.model_dump_json()


def test_robots_planned_in_worker_processes_give_the_same_plan(tmp_path):
    cell = Cell(robots=[RobotMount(name="R1", model="fanuc_m6ib", base=(0.0, 0.0, 450.0, 0.0)),
                        RobotMount(name="R2", model="fanuc_m6ib", base=(3000.0, 0.0, 450.0, 0.0))])
    wall = _box("WALL", (650.0, -400.0, 0.0), (670.0, 400.0, 400.0))
    block = Block(name="b", geometry=BlockGeometry(meshes=[_box("FLOOR", *FLOOR), wall]))
    s2 = _seam("W-2", (3800.0, -150.0, 0.0), (3800.0, 150.0, 0.0))
    ss = SeamSet(block="b", classifier="test", seams=[SEAM, s2])
    seq = Sequence(sequencer="test", robots=[RobotSequence(robot="R1", visits=[SeamVisit(seam="W-1")]),
                                             RobotSequence(robot="R2", visits=[SeamVisit(seam="W-2")])])
    plans = []
    for workers in (1, 2):
        ctx = StageContext(cell=cell, out_dir=tmp_path, plugins=load_plugins())
        opts = StandardPlanner.Options(touch=False, verify=True, workers=workers)
        plans.append(StandardPlanner(opts).run(PlanInputs(block, ss, seq), ctx))
    assert plans[0].model_dump_json() == plans[1].model_dump_json()
    assert _kept(plans[0]) == {"W-1": plans[0].robots[0].seams[0].attitude, "W-2": "nominal"}
    assert plans[0].robots[0].seams[0].attitude.startswith("roll ")


def _fillet_rpy() -> tuple[float, float, float]:
    """The torch 45° down into the corner between the floor and a web at x = 800 (facing
    the robot), tool x along the seam (+Y)."""
    from olp_core.geometry.rotations import rpy_deg_from_matrix

    z = np.array([np.sqrt(0.5), 0.0, -np.sqrt(0.5)])
    x = np.array([0.0, 1.0, 0.0])
    return tuple(float(a) for a in rpy_deg_from_matrix(np.column_stack([x, np.cross(z, x), z])))


def test_a_fillet_running_into_a_wall_leaves_its_corner_to_the_welders(tmp_path):
    # floor, web (face x = 800) and an end wall (face y = 150) meet in a corner at the
    # seam's end: no attitude keeps the Ø18 nozzle 3 mm from all three plates there
    # (15·c − 9·√(1 − c²) ≥ 3 needs c ≥ 0.65 on each of three perpendicular normals,
    # and 3 · 0.65² > 1), so the planner leaves the end to the welders
    web = _box("WEB", (800.0, -400.0, 0.0), (820.0, 400.0, 300.0))
    wall = _box("END-WALL", (500.0, 150.0, 0.0), (800.0, 170.0, 300.0))
    seam = _seam("W-1", (800.0, -150.0, 0.0), (800.0, 150.0, 0.0), rpy=_fillet_rpy())
    plan, check, _ = _run(tmp_path, [seam], [web, wall])
    [sp] = plan.robots[0].seams
    assert sp.trim_mm[0] == 0.0 and sp.trim_mm[1] in (10.0, 20.0, 40.0)
    assert "end" in sp.attitude and sp.trim_reason.startswith("tool: R1/")
    assert check.robots[0].collisions == [] and check.robots[0].unreachable == []
    # the program's last weld point stops short of the wall by the trim
    end = [p for p in plan.robots[0].program.points if p.seam == "W-1" and p.role == "end"][0]
    assert end.position[1] == pytest.approx(150.0 - sp.trim_mm[1], abs=1e-3)
    from olp_core.manual_list import manual_welding_list

    ml = manual_welding_list(plan, SeamSet(block="b", classifier="test", seams=[seam]))
    [part] = ml.seams
    assert (part.part, part.length_mm, part.y_mm) == ("end", sp.trim_mm[1], 150.0)
    assert ml.robot_welded_share == round((300.0 - sp.trim_mm[1]) / 300.0, 4)


def test_two_robots_that_would_meet_leave_one_seam_to_the_welders(tmp_path):
    # two arms side by side, 1.2 m apart, weld two seams that end 40 mm from each other at
    # the same time: their wrists would meet; the verified plan leaves one seam out
    # (robot–robot clearance 25 mm) and the check finds the robots apart
    cell = Cell(robots=[RobotMount(name="R1", model="fanuc_m6ib", base=(0.0, 0.0, 450.0, 0.0)),
                        RobotMount(name="R2", model="fanuc_m6ib", base=(0.0, 1200.0, 450.0, 0.0))])
    block = Block(name="b", geometry=BlockGeometry(meshes=[_box("FLOOR", (450.0, -2000.0, -20.0),
                                                                (1550.0, 3000.0, 0.0))]))
    s1 = _seam("W-1", (900.0, 480.0, 0.0), (900.0, 580.0, 0.0))
    s2 = _seam("W-2", (900.0, 720.0, 0.0), (900.0, 620.0, 0.0))
    ss = SeamSet(block="b", classifier="test", seams=[s1, s2])
    seq = Sequence(sequencer="test", robots=[RobotSequence(robot="R1", visits=[SeamVisit(seam="W-1")]),
                                             RobotSequence(robot="R2", visits=[SeamVisit(seam="W-2")])])
    ctx = StageContext(cell=cell, out_dir=tmp_path, plugins=load_plugins())
    nominal = StandardPlanner(StandardPlanner.Options(touch=False)).run(PlanInputs(block, ss, seq), ctx)
    nominal_check = KinematicChecker(KinematicChecker.Options(trajectory="none")).run(
        CheckInputs(block, ss, seq, nominal), ctx)
    assert any(c.reason == "robot_collision" for r in nominal_check.robots for c in r.collisions)
    plan = StandardPlanner(StandardPlanner.Options(touch=False, verify=True)).run(PlanInputs(block, ss, seq), ctx)
    [skip] = plan.skipped
    assert skip.seam in ("W-1", "W-2") and "than the robot–robot clearance" in skip.reason
    assert set(_kept(plan)) == {"W-1", "W-2"} - {skip.seam}
    check = KinematicChecker(KinematicChecker.Options(trajectory="none")).run(CheckInputs(block, ss, seq, plan), ctx)
    assert [c for r in check.robots for c in r.collisions] == []
