"""The two jobs end to end: seed 2's 21 spots (jobs/spot21.yaml) and fr65 with FANUC arms on
the gantry (jobs/fr65_fanuc.yaml), uploaded to the loopback controller."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from olp_core.jobs import load_job
from olp_core.plugins import load_plugins
from olp_core.runner import run_job
from olp_fanuc.checks import check_program
from olp_fanuc.ls_parser import read_ls
from olp_fanuc.ls_writer import ls_text
from olp_core.geometry.rotations import pose_from_xyzwpr
from olp_core.kinematics.solver import RobotSolver
from olp_fanuc.robot_models import fanuc_m6ib, fanuc_m6ib_gantry
from olp_fanuc.writer import controller_limits

REPO = Path(__file__).resolve().parents[3]
pytestmark = pytest.mark.slow  # every test here runs a whole job (spot21, fr65_fanuc)
TABLE_II_L1 = 182.097  # Σ_i Σ_j |Δθ| of Table II's order, hand-summed from the paper's values
TABLE_II_L2 = 99.092  # Σ_i ||ΔΘ|| of the same order


@pytest.fixture(scope="module")
def plugins():
    return load_plugins()


@pytest.fixture(scope="module")
def spot21(plugins, tmp_path_factory):
    out = tmp_path_factory.mktemp("spot21")
    return run_job(load_job(REPO / "jobs" / "spot21.yaml"), plugins, out=out)


def test_spot21_visits_the_21_configurations_once_in_the_certified_order(spot21):
    res = spot21
    seq = res.state.sequence
    assert seq.metric == "l1" and seq.details["optimal"] is True
    order = [v.seam for v in seq.robots[0].visits]
    assert sorted(order) == sorted(f"P{n}" for n in (2, 29, 54, 80, 109, 110, 123, 86, 116, 64, 15, 34, 46, 59, 58,
                                                       57, 31, 21, 8, 5, 23))
    joints = {s.id: s.points[0].joints_deg for s in res.state.seams.seams}
    parsed = read_ls(res.out_dir / res.summary["programs"][0])
    prog = parsed.program
    spots = [ln for ln in prog.lines if any(c.startswith("SPOT[") for c in ln.continuations)]
    assert len(spots) == 21
    visited = []
    for ln in spots:
        n = int(re.search(r"P\[(\d+)\]", ln.text).group(1))
        g = prog.position(n).groups[0]
        assert g.joints is not None  # joint form: the controller reproduces the configuration
        visited.append(g.joints)
    assert np.allclose(visited, [joints[s] for s in order], atol=5e-4)
    # the first spot is entered linearly from its approach, the others by direct joint moves
    assert spots[0].text.startswith("L ") and all(ln.text.startswith("J ") for ln in spots[1:])
    # our cost is the eq. 5 sum of the written configurations, and below Table II's order
    cost = float(np.abs(np.diff(np.asarray(visited), axis=0)).sum())
    assert cost == pytest.approx(seq.cost, abs=0.01)
    assert cost < TABLE_II_L1 - 20
    assert check_program(parsed, fanuc_m6ib()) == []
    assert ls_text(prog) == (res.out_dir / res.summary["programs"][0]).read_bytes().decode("ascii")


def test_spot21_report_sets_our_cost_beside_the_paper(spot21):
    check = spot21.state.check
    e = check.robots[0].extra
    assert e["file_order_l1_deg"] == pytest.approx(TABLE_II_L1, abs=1e-3)
    assert e["file_order_l2_deg"] == pytest.approx(TABLE_II_L2, abs=1e-3)
    assert e["ours_l1_deg"] == pytest.approx(spot21.state.sequence.cost, abs=1e-6)
    assert check.robots[0].joint_travel_deg == pytest.approx(e["ours_l1_deg"])
    # cycle time at the paper's 160 mm/s tool speed: TCP path / 160
    assert e["cycle_tool_speed_s"] == pytest.approx(e["tool_path_mm"] / 160.0)
    assert 4.0 < e["cycle_tool_speed_s"] < 7.0
    assert check.robots[0].cycle_time_s == pytest.approx(e["cycle_joint_speed_s"]) and e["cycle_joint_speed_s"] > 0
    lines = check.extra["comparison"]
    assert any("98.751 deg after the paper's GA" in ln and "112.082 deg as designated" in ln and "matches l2" in ln
               for ln in lines)
    assert "98.751" in (spot21.out_dir / "check" / "point_cycle.txt").read_text()


def test_fr65_fanuc_arc_programs_uploaded_to_the_loopback_controller(plugins, tmp_path, controller_ftp):
    srv = controller_ftp()
    loaded = load_job(REPO / "jobs" / "fr65_fanuc.yaml")
    from olp_core.jobs import StageSpec

    # the job orders the seams with the GA (~20 s); the writer and the link are tested on the file's order
    loaded.job.stages = [StageSpec(stage="sequence", use="as-read") if s.stage == "sequence" else s
                         for s in loaded.job.stages]
    loaded.job.stages.append(StageSpec(stage="link", use="fanuc-ftp",
                                       options={"port": srv.port, "timeout_s": 5.0}))
    res = run_job(loaded, plugins, out=tmp_path / "out")
    files = res.summary["programs"]
    assert files == [f"fanuc/FR65_74SL_R{i}.LS" for i in range(1, 4)]
    # the writer's gantry values and arm configurations put every position within reach ...
    assert not [w for w in res.warnings if w.startswith("FR65_74SL_") and "out of reach" in w]
    # ... while the core's rule (one configuration per seam) cannot weld some seams: the plan says
    # so and the check stage reports each of them (the run is not verified)
    fallback = {w.split()[1] for w in res.warnings if "no configuration welds the whole seam" in w}
    assert fallback <= {i.seam for r in res.state.check.robots for i in r.unreachable}
    robot = fanuc_m6ib_gantry()
    cell = loaded.job.cell
    limits = controller_limits(robot, cell)
    points = {p.robot: p for p in res.state.programs.neutral}
    n_arc = 0
    for f, name in zip(files, ("R1", "R2", "R3")):
        text = (res.out_dir / f).read_bytes().decode("ascii")
        parsed = read_ls(res.out_dir / f)
        assert ls_text(parsed.program) == text  # write -> parse -> write is byte-identical
        assert [q for q in check_program(parsed, robot, limits=limits) if q.severity == "error"] == []
        assert parsed.program.appl == ["  ARC Welding Equipment : 1,*,*,*,*;"]
        assert parsed.program.attr.default_group == "1,1,*,*,*"
        n_arc += sum("Arc Start[1]" in ln.continuations for ln in parsed.program.lines)
        assert sum("Arc End[1]" in ln.continuations for ln in parsed.program.lines) == \
            sum("Arc Start[1]" in ln.continuations for ln in parsed.program.lines)
        assert (srv.file(Path(f).name).read_text().replace("\r\n", "\n") == text.replace("\r\n", "\n"))
        # every Cartesian position: the gantry (GP2, inside the robot's zone) carrying the arm's
        # pose (GP1, in the arm's frame) puts the torch on a point of the neutral program
        solver = RobotSolver(robot, cell.robot(name), cell)
        zone = cell.robot(name).zone
        want = np.array([pose_from_xyzwpr([*pt.position, *pt.rpy_deg]) for pt in points[name].points])
        for p in parsed.program.positions:
            gp1, gp2 = p.groups
            assert (gp1.group, gp2.group) == (1, 2) and gp2.joint_units == ["mm", "mm", "mm", "deg"]
            assert zone.x_min_mm <= gp2.joints[0] <= zone.x_max_mm
            if gp1.xyzwpr is None:
                continue
            a = solver.ik.arm_base_pose(np.concatenate([gp2.joints, np.zeros(6)]))
            t = solver.world_base @ a @ pose_from_xyzwpr(gp1.xyzwpr)
            d = np.linalg.norm(want[:, :3, 3] - t[:3, 3], axis=1)
            rot = np.abs(want[:, :3, :3] - t[:3, :3]).max(axis=(1, 2))
            assert ((d < 5e-3) & (rot < 1e-4)).any(), (f, p.number)
    programmed = {s.seam for p in res.state.programs.neutral for s in p.steps if s.kind == "arc_on"}
    assert n_arc == len(programmed) > 100
    assert all(r.transferred for r in res.state.link.robots)
    summary = json.loads((res.out_dir / "summary.json").read_text())
    assert [r["robot"] for r in summary["robots"]] == ["R1", "R2", "R3"]
    # the job checks its plan (the FANUC cell, the kinematic checker); the status says what it found
    hits = sum(len(r.collisions) + len(r.unreachable) for r in res.state.check.robots)
    assert summary["checked"] is True and summary["ok"] is (hits == 0)
    assert res.exit_code == (0 if hits == 0 else 3)


def test_spot21_rewrite_is_byte_identical(spot21, plugins):
    f = spot21.out_dir / spot21.summary["programs"][0]
    before = f.read_bytes()
    run_job(load_job(REPO / "jobs" / "spot21.yaml"), plugins, out=spot21.out_dir, from_stage="write")
    assert f.read_bytes() == before
