"""The manual-welding work list: the seams no robot program welds, as CSV, Markdown, in
summary.json and the report, with the robot-welded share of the weld length."""

from __future__ import annotations

import csv
import io
import json

import pytest
from typer.testing import CliRunner

from olp_core import hookimpl
from olp_core.cli import build_app
from olp_core.domain import (GeometryClass, NeutralProgram, Placement, Plan, RobotPlan, Seam, SeamPlan, SeamSet,
                             SkippedSeam, Step, TeachingPoint)
from olp_core.manual_list import NOT_PROGRAMMED, manual_csv, manual_markdown, manual_welding_list
from olp_core.testing import ToyClassifier, toy_plugins, write_toy_job

runner = CliRunner()
CAD = "TOY\n0,0,0 1000,0,0\n0,500,0 500,500,0\n0,900,0 0,900,300\n"
"""Three welds: W1 1000 mm along x, W2 500 mm along x at y = 500, W3 300 mm up at y = 900."""


class Case3Classifier(ToyClassifier):
    """The toy classifier, with W2 a seed 1 case 3 seam (concave and unavailable)."""

    def run(self, inputs, ctx):
        out = super().run(inputs, ctx)
        return out.model_copy(update={"seams": [s.model_copy(update={"torch_case": 3}) if s.id == "W2" else s
                                                for s in out.seams]})


class Case3Plugin:
    @hookimpl
    def olp_register_geometry_classifiers(self, register):
        register("toy-case3", Case3Classifier)


def run_case3(tmp_path, *args):
    job = write_toy_job(tmp_path, cad=CAD)
    job.write_text(job.read_text().replace("  - stage: classify\n    use: toy\n",
                                           "  - stage: classify\n    use: toy-case3\n"))
    app = build_app(lambda: toy_plugins(("toy-case3", Case3Plugin())))
    return runner.invoke(app, ["run", str(job), "--out", str(tmp_path / "o"), *args])


def test_a_seam_the_plan_leaves_out_is_on_the_printable_list_with_its_reason(tmp_path):
    res = run_case3(tmp_path)
    assert res.exit_code == 0, res.output
    out = tmp_path / "o"
    rows = list(csv.reader(io.StringIO((out / "manual_welding.csv").read_text())))
    assert rows == [
        ["seam", "joint", "plates", "length_mm", "x_mm", "y_mm", "z_mm", "welding_position", "geometry_class",
         "robot", "reason", "part"],
        ["W2", "J1", "A;B", "500.0", "250.0", "500.0", "0.0", "H", "horizontal_line", "R1",
         "case 3: concave and unavailable part (seed 1 Fig. 11c)", "whole"]]
    md = (out / "manual_welding.md").read_text()
    assert md.splitlines()[0] == "# Manual welding: toyjob (block block)"
    assert "robot-welded: 2 of 3 seams, 72.2 % of the weld length (1,300.0 of 1,800.0 mm)." in md
    assert ("| W2 | J1 | A, B | 500.0 | 250.0 | 500.0 | 0.0 | H | horizontal_line | R1 | "
            "case 3: concave and unavailable part (seed 1 Fig. 11c) |") in md
    # by hand: W1 1000 mm and W3 300 mm robot-welded of 1000 + 500 + 300 mm
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robot_welded_share"] == round(1300 / 1800, 4) == 0.7222
    assert summary["seams_achieved"] == 2 and summary["seams_total"] == 3
    assert summary["weld_mm_robot"] == 1300.0 and summary["weld_mm_manual"] == 500.0
    assert [m["seam"] for m in summary["manual_welding"]] == ["W2"]
    assert summary["manual_welding"][0]["plates"] == ["A", "B"]
    assert {"manual_welding.csv", "manual_welding.md"} <= set(summary["files"])
    assert summary["ok"] is True  # a seam left for the welders is not a failure of the programs
    assert "Manual welding: 1 seam(s)" in res.stdout and "robots weld 2 of 3 seams, 72.2 %" in res.stdout
    assert "1 on the manual-welding list" in [ln for ln in res.stdout.splitlines() if ln.strip()][-1]
    # the program welds W1 and W3, never W2
    assert "W2" not in {st["seam"] for p in json.loads((out / "artifacts" / "plan.json").read_text())["robots"]
                        for st in p["program"]["steps"]}


def _seam(sid: str, start, end, length) -> Seam:
    tp = lambda role, p: TeachingPoint(role=role, position=p, rpy_deg=(180.0, 0.0, 0.0))  # noqa: E731
    return Seam(id=sid, joint="J9", position="V", geometry_class=GeometryClass.VERTICAL_LINE, torch_case=2,
                length_mm=length, thickness_mm=10, torch=(0, 0, -1), points=[tp("start", start), tp("end", end)],
                approach=tp("approach", start), retreat=tp("retreat", end))


def test_places_are_in_the_block_frame_and_unprogrammed_seams_without_a_plan_reason_are_listed():
    # block {O} placed at x 1000, y -1500 mm, turned 90° about z: a weld from (0,0,0) to (1000,0,0) mm in {O}
    # runs in {W} from (1000,-1500,0) to (1000,-500,0); its middle is (500,0,0) in {O}
    placement = Placement(x_mm=1000.0, y_mm=-1500.0, rz_deg=90.0)
    seams = SeamSet(block="b", classifier="t", seams=[
        _seam("S1", (1000.0, -1500.0, 0.0), (1000.0, -500.0, 0.0), 1000.0),
        _seam("S2", (0.0, 0.0, 0.0), (0.0, 0.0, 400.0), 400.0),
        _seam("S3", (0.0, 0.0, 0.0), (300.0, 0.0, 0.0), 300.0)])
    prog = NeutralProgram(name="b_R1", robot="R1", block="b", points=[],
                          steps=[Step(kind="home"), Step(kind="arc_on", seam="S2"), Step(kind="arc_off", seam="S2")])
    plan = Plan(planner="t", block="b", robots=[RobotPlan(robot="R1", program=prog)],
                skipped=[SkippedSeam(seam="S1", robot="R2", reason="collides in every attitude")])
    ml = manual_welding_list(plan, seams, placement=placement)
    assert [(s.seam, s.x_mm, s.y_mm, s.z_mm, s.robot, s.reason) for s in ml.seams] == [
        ("S1", 500.0, 0.0, 0.0, "R2", "collides in every attitude"),
        ("S3", 1500.0, 850.0, 0.0, "", NOT_PROGRAMMED)]  # (150, 0, 0) in {W}: Rz(-90°)·(-850, 1500, 0) in {O}
    assert ml.frame == "block" and ml.seams[0].plates == []  # no block given: plates unknown
    assert ml.seams_achieved == 1 and ml.seams_total == 3
    assert ml.robot_welded_share == pytest.approx(400 / 1700, abs=5e-5)
    assert manual_csv(ml).splitlines()[2] == "S3,J9,,300.0,1500.0,850.0,0.0,V,vertical_line,,in no robot program,whole"
    assert "in the block's frame {O}" in manual_markdown(ml, "j")
    # without the placement the places are {W}'s
    assert manual_welding_list(plan, seams).seams[0].model_dump()["y_mm"] == -1000.0


def test_point_tasks_have_no_weld_length_share():
    seams = SeamSet(block="b", classifier="t", seams=[_seam("P1", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)])
    prog = NeutralProgram(name="b_R1", robot="R1", block="b", points=[], steps=[Step(kind="home", seam="P1")])
    ml = manual_welding_list(Plan(planner="t", block="b", robots=[RobotPlan(robot="R1", program=prog)]), seams)
    assert ml.robot_welded_share is None and ml.seams == [] and ml.seams_achieved == 1
    assert "No seam to weld by hand" in manual_markdown(ml, "j")


def test_the_ends_a_plan_leaves_to_the_welders_are_listed_and_counted_out_of_the_share():
    # S2 (400 mm) is welded but for its first 20 mm and its last 10 mm (a wall at each end)
    seams = SeamSet(block="b", classifier="t", seams=[
        _seam("S1", (0.0, 0.0, 0.0), (600.0, 0.0, 0.0), 600.0),
        _seam("S2", (0.0, 100.0, 0.0), (0.0, 100.0, 400.0), 400.0)])
    prog = NeutralProgram(name="b_R1", robot="R1", block="b", points=[],
                          steps=[Step(kind="home"), Step(kind="arc_on", seam="S1"), Step(kind="arc_off", seam="S1"),
                                 Step(kind="arc_on", seam="S2"), Step(kind="arc_off", seam="S2")])
    plan = Plan(planner="t", block="b", robots=[RobotPlan(robot="R1", program=prog, seams=[
        SeamPlan(seam="S1", mode="floor"),
        SeamPlan(seam="S2", mode="floor", trim_mm=(20.0, 10.0), trim_reason="R1/torch 0.3 mm inside its clearance")])])
    ml = manual_welding_list(plan, seams)
    assert [(s.label, s.length_mm, s.z_mm, s.part, s.robot) for s in ml.seams] == [
        ("S2 (start)", 20.0, 0.0, "start", "R1"), ("S2 (end)", 10.0, 400.0, "end", "R1")]
    assert ml.seams[0].reason == ("the start's 20 mm: no torch attitude reaches it with the tool's clearances "
                                  "(R1/torch 0.3 mm inside its clearance)")
    assert ml.seams_achieved == 2 and ml.weld_mm_robot == 600.0 + 370.0
    assert ml.robot_welded_share == round(970 / 1000, 4)
    assert manual_csv(ml).splitlines()[2].endswith(",end")
    assert "| S2 (end) | J9 |" in manual_markdown(ml, "j")
