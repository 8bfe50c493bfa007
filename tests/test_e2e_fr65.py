"""End to end with the installed plugins: the FR65 job, inspect on unseen files, bad input."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app

ROOT = Path(__file__).resolve().parents[1]
JOB = ROOT / "jobs" / "fr65.yaml"
runner = CliRunner()


def olp(*args):
    return runner.invoke(build_app(), [str(a) for a in args])


@pytest.fixture(scope="module")
def fr65_run(tmp_path_factory):
    """The whole job as ``olp run`` runs it (no --allow-issues): it exits 0 when the check and
    the controller found nothing wrong, 3 when they found problems (the output is in place
    either way; :func:`test_fr65_exit_status_is_honest` holds it to that)."""
    out = tmp_path_factory.mktemp("fr65") / "out"
    res = olp("run", JOB, "--out", out, "--json")
    assert res.exit_code in (0, 3), res.output
    return out, json.loads(res.stdout), res


@pytest.mark.slow  # the whole fr65 job (about 4 minutes)
def test_fr65_exit_status_is_honest(fr65_run):
    out, summary, res = fr65_run
    check = json.loads((out / "artifacts" / "check.json").read_text())
    link = json.loads((out / "artifacts" / "link.json").read_text())
    hits = sum(len(r["collisions"]) for r in check["robots"])
    unreachable = sum(len(r["unreachable"]) for r in check["robots"])
    stopped = [r["robot"] for r in link["robots"] if not r["executed"] or r["errors"] or r["collisions"]]
    clean = hits == 0 and unreachable == 0 and not stopped
    assert summary["ok"] is clean and summary["checked"] is True and summary["controller_ran"] is True
    assert res.exit_code == summary["exit_code"] == (0 if clean else 3)
    last = res.stderr.strip().splitlines()[-1]
    if clean:
        assert last.startswith("ok: verified")
    else:
        assert last.startswith("NOT VERIFIED: ") and last.endswith("for exploration only (exit 3)")
        if hits:
            assert f"check (kinematic): {hits:,} collision(s)" in last
        assert summary["problems"]["count"] >= hits + unreachable + len(stopped)
    # the manual-welding list: the seams no program welds (and the seam ends a program leaves
    # to the welders), and the share of the weld length robots weld; the 138 welds of the CAD
    # file, with the 7 that cross a zone border split in two passes, are 145 seams
    assert summary["seams_total"] == summary["seams"]["count"] == 145
    whole = [m for m in summary["manual_welding"] if m["part"] == "whole"]
    assert summary["seams_achieved"] == 145 - len(whole)
    assert 0.0 <= summary["robot_welded_share"] <= 1.0
    assert (out / "manual_welding.csv").read_text().count("\n") == 1 + len(summary["manual_welding"])


@pytest.mark.slow  # the whole fr65 job (about 4 minutes)
def test_fr65_writes_programs_artifacts_and_summary(fr65_run):
    out, summary, _ = fr65_run
    assert summary["job"] == "fr65"
    assert summary["seams"]["count"] == 145  # 138 welds, 7 split at a zone border
    assert sum(summary["seams"]["by_class"].values()) == 145
    assert set(summary["seams"]["by_class"]) == {"horizontal_line", "horizontal_curve", "vertical_line",
                                                 "scallop", "hole"}
    assert [s["stage"] for s in summary["stages"]] == ["read", "arrange", "classify", "sequence", "plan", "check",
                                                        "write", "link", "scene"]
    assert (out / "summary.json").is_file()
    for stage in ("read", "arrange", "classify", "sequence", "plan", "check", "write", "link", "scene"):
        assert (out / "artifacts" / f"{stage}.json").is_file()
    pgms = [p for p in summary["programs"] if p.endswith(".pgm")]
    assert len(pgms) == 3  # one program triple per robot
    for p in summary["programs"]:
        assert (out / p).is_file()
    whole = [m for m in summary["manual_welding"] if m["part"] == "whole"]
    assert sum(r["seams"] for r in summary["robots"]) == 145  # the sequence gives every seam to a robot
    planned = sum(r["seams"] for r in summary["plan"]["robots"].values())
    assert planned + len(whole) == 145  # each is programmed or on the manual-welding list


@pytest.mark.slow  # the whole fr65 job (about 4 minutes)
def test_fr65_every_teaching_point_is_checked_and_every_program_ran_over_sockets(fr65_run):
    out, summary, _ = fr65_run
    for r in summary["robots"]:
        assert r["points"] > 0 and r["reachable"] + r["unreachable"] == r["points"]
        # every program went over a socket and ran on the emulated controller; a program the
        # controller stopped is reported with its line (and then its cycle time is the checker's)
        assert r["executed_cycle_time_s"] > 0 and r["lines_executed"] > 0
        assert r["executed"] or (r["controller_errors"] and ".pgm:" in r["controller_errors"][0])
        assert r["cycle_time_s"] > 60.0
    link = json.loads((out / "artifacts" / "link.json").read_text())
    assert link["extra"]["embedded_emulator"] is True and link["endpoint"].startswith("127.0.0.1:")
    touches = [t for r in link["robots"] for t in r["extra"]["touches"] if t["cad_deviation_mm"] is not None]
    assert len(touches) > 20, "the programs touch-sense the plates"
    for t in touches:  # the injected 3 mm / -2 mm block deviation is found within 0.5 mm
        assert abs(t["cad_deviation_mm"] - t["injected_mm"]) < 0.5


@pytest.mark.slow  # the whole fr65 job (about 4 minutes)
def test_fr65_scene_is_animated_by_the_executed_trace(fr65_run):
    from pxr import Usd

    out, summary, _ = fr65_run
    assert {"scene/scene.usdc", "scene/scene.glb", "scene/preview.png"} <= set(summary["files"])
    stage = Usd.Stage.Open(str(out / "scene" / "scene.usdc"))
    assert stage.GetTimeCodesPerSecond() == 62.5
    link = json.loads((out / "artifacts" / "link.json").read_text())
    samples = max(r["extra"]["samples"] for r in link["robots"])
    assert stage.GetEndTimeCode() >= samples - 1 - 1e-9
    # the traces read through the API; the scene keeps the samples the motion needs, within 0.5 mm / 0.1 deg
    from olp_core.motion.io import read_trajectory

    scene = json.loads((out / "artifacts" / "scene.json").read_text())["extra"]["robots"]
    for r in link["robots"]:
        trace = read_trajectory(out / r["trace_file"])
        assert r["trace_file"] == f"link/{r['robot']}.trace.npz" and len(trace.positions) == r["extra"]["samples"]
        assert trace.duration_s == pytest.approx(r["cycle_time_s"])
        kept = scene[r["robot"]]
        assert kept["source"] == "link" and kept["samples"] < len(trace.positions) / 5
        assert kept["tcp_error_bound_mm"] <= 0.5 and kept["tcp_error_bound_deg"] <= 0.1


@pytest.mark.slow  # the whole fr65 job (about 4 minutes)
def test_fr65_run_fits_in_50_mb(fr65_run):
    out, *_ = fr65_run
    sizes = {str(p.relative_to(out)): p.stat().st_size for p in out.rglob("*") if p.is_file()}
    assert sum(sizes.values()) <= 50e6, sorted(sizes.items(), key=lambda kv: -kv[1])[:5]


@pytest.mark.slow  # the whole fr65 job (about 4 minutes)
def test_fr65_second_run_is_byte_identical(fr65_run, tmp_path):
    out, summary, _ = fr65_run
    # the programs do not depend on the check, link or scene stages: a shorter job writes the same bytes
    text = JOB.read_text()
    short = tmp_path / "fr65.yaml"
    text = text[: text.index("  - stage: check")] + text[text.index("  - stage: write"): text.index("  - stage: link")]
    short.write_text(text.replace("../data/fr65/", str(ROOT / "data" / "fr65") + "/"))
    res = olp("run", short, "--out", tmp_path / "again", "--json")
    assert res.exit_code == 0, res.output
    for p in summary["programs"]:
        assert (tmp_path / "again" / p).read_bytes() == (out / p).read_bytes(), p


FIG10 = ("BEGIN_INFO\n'S6G9';\nBEGIN_JOINT\nJ-1; 527-FR86A-1;527-FR86A-S1;15.5;18.0;\nBEGIN_WELD\n"
         "W-1;H;0.707,-0.036,-0.706;525;\n  BEGIN_SEGMENT\n  1836,-25,314; 0,0,0 1836,500,314;\n"
         "  END_SEGMENT\nEND_WELD\nEND_JOINT\nEND_INFO\n")

UNSEEN = """BEGIN_INFO
'B-7';
BEGIN_JOINT
J-1;\tPL-1;\tPL-2;\t12;\t10;
BEGIN_WELD
W-1;V;0.707,0.707,0;350;
\tBEGIN_SEGMENT
\t100,0,0; 0,0,0 100,0,350;
\tEND_SEGMENT
END_WELD
BEGIN_WELD
W-2;H;0,0,-1;314.2;
  BEGIN_SEGMENT
  0,0,0; 70.711,29.289,0 100,100,0;
  100,100,0; 129.289,170.711,0 200,200,0;
  END_SEGMENT
END_WELD
END_JOINT
END_INFO
"""


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_inspect_unseen_files_reports_geometric_lengths(tmp_path, newline):
    f = tmp_path / "unseen.txt"
    f.write_bytes(UNSEEN.replace("\n", newline).encode())
    res = olp("inspect", f, "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    lengths = {w["id"]: w["length_mm"] for w in data["welds"]}
    assert lengths["W-1"] == pytest.approx(350.0, abs=1e-6)  # vertical line
    # two quarter circles of radius 100 mm
    assert lengths["W-2"] == pytest.approx(2 * (3.141592653589793 * 100 / 2), abs=1e-3)
    assert [s["kind"] for s in data["welds"][1]["segments"]] == ["arc", "arc"]
    assert data["block"]["name"] == "B-7"


def test_inspect_fig10(tmp_path):
    f = tmp_path / "fig10.wld"
    f.write_text(FIG10)
    data = json.loads(olp("inspect", f, "--json").stdout)
    assert data["welds"][0]["length_mm"] == 525.0 and data["welds"][0]["declared_length_mm"] == 525.0


@pytest.mark.parametrize("text, where", [
    (FIG10.replace("END_WELD\n", ""), ":10:"),           # missing END_WELD (END_JOINT found instead)
    (FIG10.replace("1836,500,314", "1836,5x0,314"), ":8:"),
    (FIG10[: FIG10.index("END_SEGMENT")], ":"),          # truncated
    ("", ":"),
])
def test_broken_tribon_files_exit_2_without_traceback_or_output(tmp_path, text, where):
    d = tmp_path / "job"
    shutil.copytree(ROOT / "data" / "fr65", d / "data")
    (d / "data" / "FR65-74sl.wld").write_text(text)
    job = d / "job.yaml"
    job.write_text(JOB.read_text().replace("../data/fr65/", "data/"))
    out = tmp_path / "out"
    res = olp("run", job, "--out", out)
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    err = [ln for ln in res.stderr.splitlines() if ln.strip() and not ln.startswith("warning:")]
    assert len(err) == 1 and "FR65-74sl.wld" + where in err[0], err
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]


def test_broken_job_exits_2_naming_the_key(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB.read_text().replace("use: simple-geometry", "use: simple-geometri")
                   .replace("../data/fr65/", str(ROOT / "data" / "fr65") + "/"))
    res = olp("run", job, "--out", tmp_path / "out")
    assert res.exit_code == 2
    assert "stages[1].use: no geometry classifier named 'simple-geometri'; registered: " in res.stderr
    assert "simple-geometry" in res.stderr.split("registered: ")[1]
    assert not (tmp_path / "out").exists()


def test_a_hostile_block_name_cannot_escape_the_output_folder(tmp_path):
    d = tmp_path / "work"
    d.mkdir()
    (d / "evil.wld").write_text(FIG10.replace("'S6G9'", "'../../x'"))
    job = d / "job.yaml"
    job.write_text(
        "name: evil\ncell:\n  robots: [{name: R1, model: dsme_gantry_robot}]\nstages:\n"
        "  - {stage: read, use: tribon, input: evil.wld}\n  - {stage: classify, use: simple-geometry}\n"
        "  - {stage: sequence, use: as-read}\n  - {stage: plan, use: standard}\n  - {stage: write, use: dsme}\n")
    out = d / "out" / "evil"
    res = olp("run", job, "--out", out, "--json")
    assert res.exit_code == 0, res.output
    files = json.loads(res.stdout)["programs"]
    assert files and all((out / f).resolve().is_relative_to(out.resolve()) for f in files)
    assert not list(tmp_path.rglob("x.pgm")) or all(p.resolve().is_relative_to(out.resolve())
                                                    for p in tmp_path.rglob("*.pgm"))
