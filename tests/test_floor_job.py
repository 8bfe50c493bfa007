"""Jobs of several blocks (issue 14) through the CLI: the read stage reads each block with its
own options, the arrange stage (implied ``as-given`` here) places and merges them, every later
stage sees the floor. Toy plugins: milliseconds each."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app
from olp_core.testing import TOY_CAD

runner = CliRunner()

TWO_BLOCKS = """\
name: floor2
seed: 3
cell:
  robots:
    - name: R1
      model: toy-arm
stages:
  - stage: read
    use: toy
    blocks:
      - {name: A, input: a.toy, placement: {x_mm: 0.0, y_mm: 0.0}}
      - {name: B, input: b.toy, placement: {x_mm: B_X, y_mm: 0.0, z_mm: 20.0, rz_deg: 90.0}OPTIONS}
  - stage: classify
    use: toy
  - stage: sequence
    use: as-read
  - stage: plan
    use: standard
    options: {verify: false}
  - stage: write
    use: toy
"""


def invoke(plugins, *args):
    return runner.invoke(build_app(lambda: plugins), [str(a) for a in args])


def write_floor_job(folder: Path, *, b_x: float = 3000.0, options: str = "", text: str = TWO_BLOCKS) -> Path:
    (folder / "a.toy").write_text(TOY_CAD)
    (folder / "b.toy").write_text(TOY_CAD)
    job = folder / "job.yaml"
    job.write_text(text.replace("B_X", str(b_x)).replace("OPTIONS", options))
    return job


def one_error_line(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert "Traceback" not in res.output
    return lines[0]


def test_two_blocks_are_placed_merged_and_welded_with_prefixed_ids(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path)
    out = tmp_path / "o"
    res = invoke(toy_plugins, "run", job, "--out", out)
    assert res.exit_code == 0, res.output
    assert "as-given (implied)" in res.output
    cad = json.loads((out / "artifacts" / "read.json").read_text())
    assert [b["name"] for b in cad["blocks"]] == ["A", "B"] and cad["single_input"] is False
    assert cad["blocks"][1]["block"]["joints"][0]["welds"][0]["id"] == "W1"  # as read, in its own {O}
    assert cad["blocks"][1]["placement"] == {"x_mm": 3000.0, "y_mm": 0.0, "z_mm": 20.0, "rz_deg": 90.0}
    floor = json.loads((out / "artifacts" / "arrange.json").read_text())
    assert floor["name"] == "floor2"
    assert [j["id"] for j in floor["joints"]] == ["A.J1", "B.J1"]
    welds = [w for j in floor["joints"] for w in j["welds"]]
    assert [w["id"] for w in welds] == ["A.W1", "A.W2", "B.W1", "B.W2"]
    assert [w["joint"] for w in welds] == ["A.J1", "A.J1", "B.J1", "B.J1"]
    # B's W2 runs (0,500,0)->(1000,500,0) in its {O}; turned 90° about z, lifted 20 mm and moved 3000 mm
    # along x: (0,500) -> (-500,0) -> (2500,0,20); (1000,500) -> (-500,1000) -> (2500,1000,20)
    seg = welds[3]["segments"][0]
    assert seg["start"] == pytest.approx([2500.0, 0.0, 20.0], abs=1e-9)
    assert seg["end"] == pytest.approx([2500.0, 1000.0, 20.0], abs=1e-9)
    assert welds[3]["torch"] == pytest.approx([0.0, 0.0, -1.0], abs=1e-12)
    assert welds[0]["segments"][0]["end"] == pytest.approx([1000.0, 0.0, 0.0])  # A where it was read
    seams = json.loads((out / "artifacts" / "classify.json").read_text())
    assert [s["id"] for s in seams["seams"]] == ["A.W1", "A.W2", "B.W1", "B.W2"]
    summary = json.loads((out / "summary.json").read_text())
    members = summary["floor"]["members"]
    assert [(m["name"], m["pose_source"], m["welds"], m["weld_length_mm"]) for m in members] == [
        ("A", "job", 2, 2000.0), ("B", "job", 2, 2000.0)]
    assert sorted(map(tuple, members[1]["footprint_mm"])) == [(2500.0, 0.0), (2500.0, 1000.0), (3000.0, 0.0),
                                                              (3000.0, 1000.0)]
    assert summary["floor"]["left_off"] == []
    rows = summary["sections"]["floor"]["blocks"]
    assert [(r["name"], r["x_mm"], r["rz_deg"], r["weld_length_m"]) for r in rows] == [("A", 0.0, 0.0, 2.0),
                                                                                       ("B", 3000.0, 90.0, 2.0)]
    assert summary["seams"]["count"] == 4
    program = (out / "programs" / "floor2_R1.toy").read_text()
    assert program.count("arc_on") == 4


def test_each_block_has_its_own_reader_options(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path, options=", options: {scale: 2.0}")
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 0, res.output
    floor = json.loads((tmp_path / "o" / "artifacts" / "arrange.json").read_text())
    w = floor["joints"][1]["welds"][1]["segments"][0]  # B's W2, read at twice the size: (0,1000)->(2000,1000)
    assert w["start"] == pytest.approx([2000.0, 0.0, 20.0]) and w["end"] == pytest.approx([2000.0, 2000.0, 20.0])


def test_overlapping_blocks_are_one_line_naming_both_exit_2(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path, b_x=1250.0)  # B turned covers x 750..1250, A x 0..1000: 250 mm deep
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 2, res.output
    line = one_error_line(res)
    assert "blocks 'A' and 'B' overlap (by 250.0 mm)" in line and "arrange" in line
    assert not (tmp_path / "o").exists()


def test_an_unknown_block_option_is_refused_before_anything_runs(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path, options=", options: {scal: 2.0}")
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 2, res.output
    line = one_error_line(res)
    assert f"{job}:12:" in line and "stages[0].blocks[1].options.scal: unknown option (options of CAD reader 'toy')" \
        in line
    assert not (tmp_path / "o").exists()


def test_a_block_without_a_placement_is_named(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path, text=TWO_BLOCKS.replace(", placement: {x_mm: 0.0, y_mm: 0.0}", ""))
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 2, res.output
    assert "block 'A' has no placement" in one_error_line(res)


def test_a_job_of_blocks_keeps_cell_placement_zero(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path, text=TWO_BLOCKS.replace("cell:\n", "cell:\n  placement: {x_mm: 5.0}\n"))
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 2, res.output
    assert "a job of several blocks ('blocks:') places each block itself" in one_error_line(res)


def test_input_and_blocks_together_are_refused(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path, text=TWO_BLOCKS.replace("    blocks:\n", "    input: a.toy\n    blocks:\n"))
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 2, res.output
    assert "takes 'input' (one block) or 'blocks' (several), not both" in one_error_line(res)


def test_a_missing_block_file_is_named_with_its_line(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path)
    (tmp_path / "b.toy").unlink()
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 2, res.output
    line = one_error_line(res)
    assert f"{job}:12:" in line and "stages[0].blocks[1].input: input file not found" in line


def test_rerun_from_classify_on_a_saved_floor_gives_the_same_programs(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path)
    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", job, "--out", out).exit_code == 0
    before = (out / "programs" / "floor2_R1.toy").read_bytes()
    res = invoke(toy_plugins, "run", job, "--out", out, "--from", "classify")
    assert res.exit_code == 0, res.output
    assert (out / "programs" / "floor2_R1.toy").read_bytes() == before
    stages = json.loads((out / "summary.json").read_text())["stages"]
    assert [(s["stage"], s["rerun"]) for s in stages][:3] == [("read", False), ("arrange", False), ("classify", True)]
    # an edited block file makes the saved blocks stale: refused, one line
    (tmp_path / "b.toy").write_text(TOY_CAD + "0,0,0 0,300,0\n")
    res = invoke(toy_plugins, "run", job, "--out", out, "--from", "classify")
    assert res.exit_code == 2, res.output
    assert "made from another input file or other options" in one_error_line(res)


def test_a_single_block_job_runs_as_before_with_the_arranger_implied(toy_plugins, toy_job, tmp_path):
    out = tmp_path / "o"
    res = invoke(toy_plugins, "run", toy_job, "--out", out)
    assert res.exit_code == 0, res.output
    assert "as-given (implied)" in res.output
    cad = json.loads((out / "artifacts" / "read.json").read_text())
    floor = json.loads((out / "artifacts" / "arrange.json").read_text())
    assert cad["single_input"] is True and cad["blocks"][0]["name"] == "block"
    assert cad["blocks"][0]["block"] == floor  # the block exactly as read
    assert "members" not in floor and "left_off" not in floor
    summary = json.loads((out / "summary.json").read_text())
    assert "floor" not in summary and "floor" not in summary["sections"]


def test_an_explicit_arrange_stage_is_not_implied(toy_plugins, tmp_path):
    text = TWO_BLOCKS.replace("  - stage: classify\n", "  - stage: arrange\n    use: as-given\n  - stage: classify\n")
    job = write_floor_job(tmp_path, text=text)
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 0, res.output
    assert "(implied)" not in res.output
    stages = json.loads((tmp_path / "o" / "summary.json").read_text())["stages"]
    assert [(s["stage"], s["implied"]) for s in stages][:2] == [("read", False), ("arrange", False)]


def test_a_floor_and_its_keep_out_areas_are_checked(toy_plugins, tmp_path):
    floor = textwrap.indent("floor:\n  x_mm: [0.0, 2800.0]\n  y_mm: [0.0, 2000.0]\n  keep_out:\n"
                            "    - {label: pillar P3, x_mm: [900.0, 1100.0], y_mm: [400.0, 600.0]}\n", "  ")
    job = write_floor_job(tmp_path, text=TWO_BLOCKS.replace("cell:\n", "cell:\n" + floor))
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 2, res.output
    line = one_error_line(res)
    assert "block 'A' lies on keep-out area 'pillar P3' (by 100.0 mm)" in line and "(and 1 more)" in line
