"""StudioState.load on a finished run (spot21 with the kinematic check), its teaching points
and the panels' texts."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from olp_core.errors import UserInputError


def test_loads_the_run_robot_trace_seams_and_convergence(spot21_run, spot21_state):
    s = spot21_state
    assert s.job == "spot21" and [r.name for r in s.robots] == ["R1"]
    r = s.robots[0]
    assert r.model.name == "fanuc_m6ib"
    assert r.trace_source == "the check's simulation (kinematic): check/R1.trajectory.json"
    meta = json.loads((spot21_run / "check" / "R1.trajectory.json").read_text())
    assert r.samples == len(meta["positions"]) == s.samples
    check = json.loads((spot21_run / "artifacts" / "check.json").read_text())
    assert r.cycle_time_s == check["robots"][0]["cycle_time_s"]
    np.testing.assert_allclose(r.root_world_mm[:3, 3], [0.0, 0.0, 450.0])  # the mount's base: J2 height
    seq = json.loads((spot21_run / "artifacts" / "sequence.json").read_text())
    order = [v["seam"] for v in seq["robots"][0]["visits"]]
    views = {v.id: v for v in s.seam_views}
    assert len(views) == 21 and [views[sid].order for sid in order] == list(range(1, 22))
    assert views[order[2]].label == "R1·3" and not any(v.manual for v in s.seam_views)
    assert s.convergence["best"] == seq["details"]["convergence"]["best"] and s.convergence_unit == "deg"
    assert s.convergence_png == spot21_run / "sequence" / "convergence.png"
    assert s.block_mesh_m() is None  # a point task has no plates


def test_trace_sample_is_the_file_row_and_controller_values_convert(spot21_state):
    r = spot21_state.robots[0]
    k = r.samples // 2
    np.testing.assert_array_equal(r.urdf_deg_at(k), r.trace.positions[k])
    np.testing.assert_array_equal(r.urdf_deg_at(10 ** 9), r.trace.positions[-1])
    q = r.controller_at(k)  # FANUC J3 against the horizontal: J3 = J3_urdf - J2_urdf
    assert q[2] == pytest.approx(r.trace.positions[k][2] - r.trace.positions[k][1], abs=1e-12)


def test_teaching_points_have_joints_that_reach_their_pose(spot21_state):
    from olp_core.geometry.rotations import matrix_from_rpy_deg

    from olp_studio.points import teaching_points

    pts = teaching_points(spot21_state)
    assert len(pts) == 63  # 21 spots × approach, start, retreat
    assert [p.name for p in pts[:3]] == ["approach", "start", "retreat"]
    solver = spot21_state.robots[0].solver
    for p in pts:
        assert p.reachable is True and p.collisions == [] and p.joints is not None
        t = solver.tcp_world(p.joints)
        np.testing.assert_allclose(t[:3, 3], p.position_mm, atol=1e-6)
        np.testing.assert_allclose(t[:3, :3], matrix_from_rpy_deg(*p.rpy_deg), atol=1e-9)
    assert len({p.key for p in pts}) == 63


def test_the_point_panel(spot21_state):
    from olp_studio.panel import point_lines, point_markdown
    from olp_studio.points import teaching_points

    p = next(p for p in teaching_points(spot21_state) if p.name == "start")
    rows = dict(point_lines(p))
    x, y, z = p.position_mm
    assert rows["seam"] == p.seam and rows["point"] == "start (start)" and rows["robot"] == "R1"
    assert rows["class"] == "spot" and rows["torch case"] == "none"
    assert rows["position"] == f"x {x:.1f} mm, y {y:.1f} mm, z {z:.1f} mm"
    assert rows["joints"].startswith(f"joint_1 {p.joints[0]:.2f} deg, joint_2 {p.joints[1]:.2f} deg")
    assert rows["joints from"] == "IK from the plan's configuration (floor)"
    assert rows["reachable"] == "yes — reachable (check: kinematic)"
    assert rows["collision"] == "none found by the check"
    assert point_markdown(p).count("**") == 2 * len(rows)


def test_the_panel_lists_at_most_six_contacts(spot21_state):
    from dataclasses import replace

    from olp_studio.panel import point_lines
    from olp_studio.points import teaching_points

    p = replace(teaching_points(spot21_state)[0], collisions=[f"weld: clearance: c{i}" for i in range(9)])
    text = dict(point_lines(p))["collision"]
    assert text.startswith("weld: clearance: c0; ") and "c5" in text and "c6" not in text
    assert text.endswith("… and 3 more on this seam (artifacts/check.json)")


def test_messages_window_numbers_and_limits():
    from olp_studio.panel import messages_markdown

    assert messages_markdown([]) == "No warnings."
    assert messages_markdown(["a", "b"]) == "1. a\n2. b"
    text = messages_markdown([f"w{i}" for i in range(5)], limit=3)
    assert text.splitlines() == ["1. w0", "2. w1", "3. w2", "… and 2 more (summary.json)"]


def test_check_issues_reach_the_points(spot21_run, tmp_path):
    """An unreachable point and a collision recorded in the check artifact show on that point."""
    from olp_studio.points import teaching_points
    from olp_studio.state import StudioState

    out = tmp_path / "run"
    shutil.copytree(spot21_run, out)
    path = out / "artifacts" / "check.json"
    check = json.loads(path.read_text())
    seam = json.loads((out / "artifacts" / "classify.json").read_text())["seams"][0]["id"]
    check["robots"][0]["unreachable"] = [{"seam": seam, "point": "start", "reason": "out_of_reach",
                                          "detail": "no IK"}]
    check["robots"][0]["collisions"] = [{"seam": seam, "point": "retreat", "reason": "collision",
                                         "detail": "R1/torch touches plate X"}]
    path.write_text(json.dumps(check))
    pts = [p for p in teaching_points(StudioState.load(out, spot21_run.parent / "spot21k.yaml")) if p.seam == seam]
    by = {p.name: p for p in pts}
    assert by["start"].reachable is False and by["start"].reach_text == "unreachable: out_of_reach: no IK"
    assert by["approach"].reachable is True
    assert by["retreat"].collisions == ["retreat: collision: R1/torch touches plate X"]
    assert by["start"].collisions == []


def test_not_a_run_and_a_missing_job_are_one_line_errors(spot21_run, tmp_path):
    from olp_studio.state import StudioState

    with pytest.raises(UserInputError, match="not a finished olp run"):
        StudioState.load(tmp_path)
    out = tmp_path / "run"
    shutil.copytree(spot21_run, out)
    summary = json.loads((out / "summary.json").read_text())
    summary["job_file"] = str(tmp_path / "gone.yaml")
    (out / "summary.json").write_text(json.dumps(summary))
    with pytest.raises(UserInputError, match="give it with --job"):
        StudioState.load(out)


def test_a_urdf_mesh_that_does_not_resolve_fails_loudly(plugins):
    from olp_studio.state import check_urdf_meshes

    model = plugins.registry.get("robot_model", "fanuc_m6ib").impl()
    check_urdf_meshes(model)  # primitives only: fine
    broken = model.model_copy(update={"urdf": model.urdf.replace(
        "<visual>", '<visual><geometry><mesh filename="package://robot/meshes/link1.stl"/></geometry></visual><visual>',
        1)})
    with pytest.raises(UserInputError, match="link1.stl"):
        check_urdf_meshes(broken)


def test_decimation_keeps_the_shape_within_the_budget():
    import trimesh

    from olp_studio.state import decimated

    sphere = trimesh.creation.icosphere(subdivisions=6, radius=2.0)  # 81,920 triangles
    assert decimated(sphere, 100_000) is sphere
    small = decimated(sphere, 5_000)
    assert 1_000 < len(small.faces) <= 5_000
    r = np.linalg.norm(small.vertices, axis=1)
    assert r.max() <= 2.0 + 1e-9 and r.min() > 1.9  # the cluster centres stay on the sphere (within 5 %)
    np.testing.assert_allclose(small.bounds, sphere.bounds, atol=0.1)
    assert small.area == pytest.approx(sphere.area, rel=0.05)


def test_a_run_without_a_trace_plays_the_plan_as_the_check_simulates_it(spot21_run, tmp_path):
    """The studio's own simulation of the plan equals the kinematic check's saved trajectory, sample for sample."""
    from olp_studio.state import StudioState

    out = tmp_path / "run"
    shutil.copytree(spot21_run, out)
    path = out / "artifacts" / "check.json"
    check = json.loads(path.read_text())
    check["robots"][0]["extra"].pop("trajectory")
    check["files"] = [f for f in check["files"] if not f.endswith("trajectory.json")]
    path.write_text(json.dumps(check))
    saved = json.loads((out / "check" / "R1.trajectory.json").read_text())["positions"]
    (out / "check" / "R1.trajectory.json").unlink()
    s = StudioState.load(out, spot21_run.parent / "spot21k.yaml")
    r = s.robots[0]
    assert r.trace_source.startswith("the plan simulated by the studio")
    np.testing.assert_array_equal(r.trace.positions, np.asarray(saved, float))
    assert any("playing the plan as the studio simulated it" in w for w in s.warnings)


def test_manual_seams_are_grey_labelled_and_listed(spot21_run, tmp_path):
    from olp_studio.state import MANUAL_RGB, StudioState

    out = tmp_path / "run"
    shutil.copytree(spot21_run, out)
    summary = json.loads((out / "summary.json").read_text())
    seams = json.loads((out / "artifacts" / "classify.json").read_text())["seams"]
    a, b = seams[0]["id"], seams[1]["id"]
    summary["manual_welding"] = [
        {"seam": a, "joint": "J", "length_mm": 0.0, "x_mm": 0, "y_mm": 0, "z_mm": 0, "welding_position": "H",
         "geometry_class": "spot", "robot": "R1", "reason": "no torch attitude reaches it", "part": "whole"},
        {"seam": b, "joint": "J", "length_mm": 10.0, "x_mm": 0, "y_mm": 0, "z_mm": 0, "welding_position": "H",
         "geometry_class": "spot", "robot": "R1", "reason": "the corner", "part": "end"}]
    (out / "summary.json").write_text(json.dumps(summary))
    s = StudioState.load(out, spot21_run.parent / "spot21k.yaml")
    v = {x.id: x for x in s.seam_views}
    assert v[a].manual and v[a].rgb == MANUAL_RGB and v[a].label == f"{a} manual" and v[a].order is None
    assert v[b].manual and v[b].rgb != MANUAL_RGB and v[b].label.startswith("R1·")  # the robot welds the rest
    assert v[b].manual_reason == "its end 10 mm: the corner"
    assert f"manual welding: {a}: no torch attitude reaches it" in s.warnings


def test_activity_names_the_seam_of_each_sample(spot21_state, web_run):
    from olp_studio.state import StudioState

    r = spot21_state.robots[0]
    seams = {v.id for v in spot21_state.seam_views}
    acts = {r.activity_at(k) for k in range(r.samples)}
    assert "travel" in acts and acts - {"travel"} == {f"at {s}" for s in seams}  # spots: no arc, every seam visited
    w = StudioState.load(web_run, web_run.parent / "web.yaml").robots[0]
    on = [k for k in range(w.samples) if w.trace.arc_on[k]]
    assert on and {w.activity_at(k) for k in on} == {"welding W-1", "welding W-2"}
