"""End to end with the installed plugins: the deck panel job (jobs/deck.yaml, data/deck), a block of
another type than FR65, with the controller's collision check on."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app

ROOT = Path(__file__).resolve().parents[1]
JOB = ROOT / "jobs" / "deck.yaml"
STAGES = ["read", "arrange", "classify", "sequence", "plan", "check", "write", "link", "scene"]


@pytest.fixture(scope="module")
def deck_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("deck") / "out"
    res = CliRunner().invoke(build_app(), ["run", str(JOB), "--out", str(out), "--json"])
    assert res.exit_code != 2, res.output  # 2 is bad input; the job and its data are not
    summary = json.loads(res.stdout)
    # today a run with collisions exits 0; once the exit status is honest (issue 11) it is
    # non-zero with "ok": false
    assert res.exit_code == 0 or summary.get("ok") is False, res.output
    return out, summary


@pytest.mark.slow  # the whole deck job
def test_deck_runs_every_stage_and_programs_every_robot(deck_run):
    out, summary = deck_run
    assert summary["job"] == "deck"
    assert [s["stage"] for s in summary["stages"]] == STAGES
    for stage in STAGES:
        assert (out / "artifacts" / f"{stage}.json").is_file()
    assert summary["block"]["welds"] == 176 and summary["block"]["plates"] == 29
    # 176 welds; the 20 straight ones crossing a zone border (longitudinals) are split there
    # into one pass per zone: 196 seams
    assert summary["seams"]["count"] == 196
    assert summary["seams"]["by_class"] == {"hole": 2, "horizontal_line": 133, "scallop": 16,
                                            "vertical_line": 45}
    assert summary["seams"]["by_case"] == {"1": 6, "none": 190}
    # every seam goes to a robot or is listed as left out, with a reason
    planned = sum(r["seams"] for r in summary["plan"]["robots"].values())
    assert planned + len(summary["plan"]["skipped"]) == 196
    assert all(x for x in summary["plan"]["skipped"])
    assert len([p for p in summary["programs"] if p.endswith(".pgm")]) == 3


@pytest.mark.slow  # the whole deck job
def test_deck_every_point_is_checked_and_every_program_ran_on_the_controller(deck_run):
    out, summary = deck_run
    check = {r["robot"]: r for r in json.loads((out / "artifacts" / "check.json").read_text())["robots"]}
    assert set(check) == {"R1", "R2", "R3"}
    for r in summary["robots"]:
        c = check[r["robot"]]
        # the unreachable list holds teaching points and whole path pieces ("path:start-via1", a
        # singular circular move); the points that are not reachable are exactly its point entries
        points_out = [u for u in c["unreachable"] if not u["point"].startswith("path:")]
        assert r["points"] > 0 and r["reachable"] + len(points_out) == r["points"]
        assert r["unreachable"] == len(c["unreachable"]) and r["collisions"] == len(c["collisions"])
        assert r["lines_executed"] > 0
        # a program the controller stopped names its file and line
        assert r["executed"] or (r["controller_errors"] and ".pgm:" in r["controller_errors"][0])


@pytest.mark.slow  # the whole deck job
@pytest.mark.xfail(strict=True, reason="issue 11: the verified plan welds 4 of the deck's 196 seams (a wall-end "
                                       "lean slerped along a seam tilts the torch sideways, its nozzle 0.3 mm "
                                       "inside its clearance), touches a web on the way home, and the "
                                       "controller stops every program")
def test_deck_is_collision_free_reachable_and_runs_to_end(deck_run):
    """Issue 11's target for the second block: 0 collisions and 0 unreachable points in the check
    stage and every program run to END with the controller's collision check on."""
    _, summary = deck_run
    for r in summary["robots"]:
        assert (r["robot"], r["collisions"], r["unreachable"]) == (r["robot"], 0, 0)
        assert r["executed"] and not r["controller_errors"], r["robot"]
