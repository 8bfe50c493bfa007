"""One-seam re-check (olp_core/recheck.py, ``olp recheck``) on a run of
``tests/fixtures/web_fillet``: W-1 is the fillet at the foot of a 12 mm web (x = 800 … 812 mm)
on a base plate (top z = 0), welded along +Y by a FANUC M-6iB with the torch at 45° from −x;
its verified plan keeps the nominal attitude, the nozzle 0.9 mm beyond its 3 mm clearance."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app
from olp_core.overrides import SeamEdit, load_overrides
from olp_core.recheck import load_run, recheck_seam

pytest.importorskip("fcl")

FIXTURE = Path(__file__).parent / "fixtures" / "web_fillet"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("web")
    for f in FIXTURE.iterdir():
        shutil.copy(f, folder / f.name)
    job = folder / "web.yaml"
    job.write_text(job.read_text().replace("seed: 1\n", "seed: 1\noverrides: web.overrides.yaml\n"))
    (folder / "web.overrides.yaml").write_text("edits: []\n")
    res = CliRunner().invoke(build_app(), ["run", str(job), "--out", str(folder / "out"), "--json"])
    assert res.exit_code == 0, res.output
    return folder / "out"


@pytest.fixture(scope="module")
def run(run_dir):
    return load_run(run_dir)


def test_the_seam_as_planned_rechecks_clean(run_dir, run):
    r = recheck_seam(run_dir, "W-1", run=run)
    assert r.ok and r.reachable and r.collisions == [] and r.reason is None
    assert r.robot == "R1" and r.attitude == "nominal"
    assert r.configuration["alternative"] == 1 and r.configuration["mode"] == "floor"
    assert len(r.configuration["approach_joints_deg"]) == 6
    assert r.tool_body == "R1/torch" and r.tool_plate == "plate BP" and 0.5 < r.min_tool_slack_mm < 1.5
    # the approach configuration is the plan's own for this seam
    plan = json.loads((run_dir / "artifacts/plan.json").read_text())
    planned = next(s for rp in plan["robots"] for s in rp["seams"] if s["seam"] == "W-1")
    assert r.configuration["approach_joints_deg"] == pytest.approx(planned["approach_joints"], abs=0.05)
    print(f"recheck W-1 clean: {r.seconds:.2f} s")


def test_a_start_pushed_into_the_web_reports_the_collision_with_the_bodies_and_where(run_dir, run):
    r = recheck_seam(run_dir, "W-1", [SeamEdit(seam="W-1", point=0, dx_mm=5.0, note="into the web")], run=run)
    assert not r.ok and r.reachable
    pairs = {(c.body, c.other) for c in r.collisions}
    assert ("R1/torch", "plate WEB") in pairs and ("R1/torch_nozzle", "plate WEB") in pairs
    assert all(c.kind == "block" and c.required_mm == 3.0 for c in r.collisions)
    first = r.collisions[0]
    assert first.motion == "weld"
    assert first.tcp_mm == pytest.approx((805.0, -150.0, 0.0), abs=0.5)  # the moved start, 5 mm inside the web
    assert r.tool_touches and r.tool_plate == "plate WEB"
    assert r.reason.startswith(f"{len(r.collisions)} contact(s) on the controller's first way")
    assert r.edits == [{"seam": "W-1", "point": 0, "dx_mm": 5.0, "note": "into the web", "describe": "dx +5 mm"}]


def test_a_seam_pushed_into_the_base_plate_names_the_plate(run_dir, run):
    r = recheck_seam(run_dir, "W-1", {"dz_mm": -6.0}, run=run)
    assert not r.ok
    assert {c.other for c in r.collisions} == {"plate BP"}
    assert {c.body for c in r.collisions} >= {"R1/torch"}
    assert all(c.tcp_mm is None or c.tcp_mm[2] == pytest.approx(-6.0, abs=0.05) for c in r.collisions)


def test_olp_recheck_exit_codes_and_save_only_when_ok(run_dir):
    app = build_app()
    ov = run_dir.parent / "web.overrides.yaml"
    res = CliRunner().invoke(app, ["recheck", str(run_dir), "W-1", "--point", "0", "--dx-mm", "5", "--save"])
    assert res.exit_code == 3, res.output
    assert "collision: R1/torch" in res.stdout and "plate WEB" in res.stdout
    assert res.stderr.strip() == "not saved: the re-check is not ok (--force saves anyway)"
    assert load_overrides(ov).edits == []
    res = CliRunner().invoke(app, ["recheck", str(run_dir), "W-2", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["ok"] is True and data["collisions"] == [] and data["saved"] is None


@pytest.mark.parametrize("args, message", [
    (["W-9"], "error: {out}: the run has no seam 'W-9'; seams: W-1, W-2"),
    (["W-1", "--point", "4", "--dz-mm", "1"], "error: seam W-1 has 2 weld points (0 … 1): no point 4"),
    (["W-1", "--work-deg", "120"], "error: edit work_deg: Input should be less than or equal to 90"),
    (["W-1", "--save"], "error: --point/--save need an edit: one of --dx-mm, --dy-mm, --dz-mm, --work-deg, "
                        "--travel-deg, --roll-deg"),
])
def test_olp_recheck_bad_input_is_one_line_exit_2(run_dir, args, message):
    res = CliRunner().invoke(build_app(), ["recheck", str(run_dir), *args])
    assert res.exit_code == 2, res.output
    assert res.stderr.splitlines() == [message.format(out=run_dir)] and res.stdout == ""


def test_olp_recheck_of_a_folder_that_is_no_run(tmp_path):
    res = CliRunner().invoke(build_app(), ["recheck", str(tmp_path), "W-1"])
    assert res.exit_code == 2
    assert res.stderr.splitlines() == [f"error: {tmp_path / 'summary.json'}: no summary.json: expected the output "
                                       "folder of an 'olp run'"]
