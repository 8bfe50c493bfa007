"""Two TRIBON blocks on one floor through the DSME writer (issue 14): the first joint of
FR65-74 read twice from a cut-down copy, one of them turned 180°; the gantry's three robots
weld across both blocks, each in one program, with the ids ``NAME.ID`` (and the zone split's
``NAME.ID/k``) in the programs. About 10 s."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app
from olp_core.plugins import load_plugins

ROOT = Path(__file__).resolve().parents[1]

JOB = """\
name: two
seed: 1
cell:
  gantry:
    span_x_mm: [0.0, 9500.0]
    span_y_mm: [-2500.0, 2500.0]
    span_z_mm: [1500.0, 3500.0]
    rotation_deg: [-180.0, 180.0]
  robots:
    - {name: R1, model: dsme_gantry_robot, gantry: true, zone: {x_min_mm: 0.0, x_max_mm: 3400.0}}
    - {name: R2, model: dsme_gantry_robot, gantry: true, zone: {x_min_mm: 3400.0, x_max_mm: 5800.0}}
    - {name: R3, model: dsme_gantry_robot, gantry: true, zone: {x_min_mm: 5800.0, x_max_mm: 9500.0}}
stages:
  - stage: read
    use: tribon
    blocks:
      - {name: A, input: j1.wld, placement: {x_mm: 1000.0, y_mm: -1800.0}}
      - {name: B, input: j1.wld, placement: {x_mm: 8200.0, y_mm: 1800.0, rz_deg: 180.0}}
  - stage: classify
    use: simple-geometry
  - stage: sequence
    use: as-read
  - stage: plan
    use: standard
    options: {verify: false}
  - stage: write
    use: dsme
"""


@pytest.fixture(scope="module")
def floor_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("two")
    lines = (ROOT / "data" / "fr65" / "FR65-74sl.wld").read_text().splitlines()
    end = lines.index("END_JOINT") + 1  # the first joint: 10 welds of the bottom plate to L1
    (folder / "j1.wld").write_text("\n".join(lines[:end] + ["END_INFO"]) + "\n")
    (folder / "job.yaml").write_text(JOB)
    res = CliRunner().invoke(build_app(lambda: load_plugins()), ["run", str(folder / "job.yaml"), "--out",
                                                                 str(folder / "o")])
    assert res.exit_code == 0, res.output
    return folder / "o"


def test_two_tribon_blocks_are_one_floor_with_prefixed_ids(floor_run):
    floor = json.loads((floor_run / "artifacts" / "arrange.json").read_text())
    welds = [w for j in floor["joints"] for w in j["welds"]]
    assert len(welds) == 20 and welds[0]["id"] == "A.W-1" and welds[10]["id"] == "B.W-1"
    assert [j["part_a"] for j in floor["joints"]] == ["A.FR65-74-BP", "B.FR65-74-BP"]
    # W-1 runs (0,744,0) -> (793,744,0) in {O}. B turned 180° about z and moved to (8200,1800):
    # (0,744) -> (0,-744) -> (8200,1056); (793,744) -> (-793,-744) -> (7407,1056)
    seg = welds[10]["segments"][0]
    assert seg["start"] == pytest.approx([8200.0, 1056.0, 0.0], abs=1e-9)
    assert seg["end"] == pytest.approx([7407.0, 1056.0, 0.0], abs=1e-9)
    assert welds[10]["torch"] == pytest.approx([0.0, -0.707 / (2 * 0.707**2) ** 0.5, -0.707 / (2 * 0.707**2) ** 0.5],
                                               abs=1e-3)  # (0, .707, -.707) turned: y flips
    assert welds[0]["segments"][0]["start"] == pytest.approx([1000.0, -1056.0, 0.0])  # A: (0,744) + (1000,-1800)


def test_the_robots_weld_across_both_blocks_and_the_programs_carry_the_ids(floor_run):
    seams = json.loads((floor_run / "artifacts" / "classify.json").read_text())["seams"]
    ids = [s["id"] for s in seams]
    assert "A.W-4/1" in ids and "B.W-4/2" in ids  # the zone split's pieces keep the block's prefix
    seq = json.loads((floor_run / "artifacts" / "sequence.json").read_text())
    blocks_per_robot = {r["robot"]: sorted({v["seam"].split(".")[0] for v in r["visits"]}) for r in seq["robots"]}
    assert blocks_per_robot == {"R1": ["A", "B"], "R2": ["A", "B"], "R3": ["A", "B"]}
    job_r2 = (floor_run / "dsme" / "two_R2.job").read_text()
    assert "BLOCK two" in job_r2
    seam_lines = [ln.split()[1] for ln in job_r2.splitlines() if ln.startswith("SEAM ")]
    assert {s.split(".")[0] for s in seam_lines} == {"A", "B"}
    assert seam_lines == [v["seam"] for r in seq["robots"] if r["robot"] == "R2" for v in r["visits"]]
    summary = json.loads((floor_run / "summary.json").read_text())
    assert summary["seams_achieved"] == summary["seams_total"] == len(seams)
    assert [m["name"] for m in summary["floor"]["members"]] == ["A", "B"]
