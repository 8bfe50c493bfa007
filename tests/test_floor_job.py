"""Jobs of several blocks (issue 14) through the CLI: the read stage reads each block with its
own options, the arrange stage (implied ``as-given`` here) places and merges them, every later
stage sees the floor. Toy plugins: milliseconds each."""

from __future__ import annotations

import json
import math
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


# ---------------------------------------------------------------------------------------
# a block placed by its markers (olp_core.floor.markers, eqs. 11-13)
# ---------------------------------------------------------------------------------------

TRUE_B = (3003.0, -2.0, 91.5)
"""Where block B really lies: 3 mm, -2 mm and 1.5° off its job placement (3000, 0, 90°)."""


def write_markers(folder: Path, true_pose=TRUE_B, *, offset_mm: float = 300.0, bump_m2_mm: float = 0.0) -> None:
    """``b.csv``: what the vision sensor reads of block B lying at ``true_pose`` (the sensor
    parked 5 mm short of each marker and 2 mm beside it, the gantry turned 30°); marker M2
    read ``bump_m2_mm`` off along the sensor's x."""
    from olp_core.domain import Block, Joint, Segment, Weld
    from olp_core.floor.markers import MarkerReading, design_markers_mm, marker_file_text

    welds = []
    for n, line in enumerate(TOY_CAD.splitlines()[1:], start=1):
        a, b = (tuple(float(v) for v in p.split(",")) for p in line.split())
        welds.append(Weld(id=f"W{n}", joint="J1", position="H", torch=(0, 0, -1), segments=[Segment(start=a, end=b)]))
    design = design_markers_mm(Block(name="b", joints=[Joint(id="J1", part_a="A", part_b="B", thickness_a_mm=12,
                                                                 thickness_b_mm=10, welds=welds)]))
    x, y, rz = true_pose
    c, s = math.cos(math.radians(rz)), math.sin(math.radians(rz))
    g = math.radians(30.0)
    readings = []
    for label, (dx, dy) in zip(("M1", "M2", "M3"), design):
        mx, my = c * dx - s * dy + x, s * dx + c * dy + y  # the marker in {W}
        xb, yb = offset_mm + 5.0, 2.0  # where {B} sees it
        gx = mx - (math.cos(g) * xb - math.sin(g) * yb)  # {B} so that T_wb · (xb, yb) = the marker
        gy = my - (math.sin(g) * xb + math.cos(g) * yb)
        bump = bump_m2_mm if label == "M2" else 0.0
        readings.append(MarkerReading(marker=label, x_vision_mm=xb - offset_mm + bump, y_vision_mm=yb, gantry_x_mm=gx,
                                      gantry_y_mm=gy, gantry_rz_deg=30.0))
    (folder / "b.csv").write_text(marker_file_text(readings))


def test_a_block_with_markers_lies_where_its_markers_say(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path, options=", markers: b.csv")
    write_markers(tmp_path)
    out = tmp_path / "o"
    res = invoke(toy_plugins, "run", job, "--out", out)
    assert res.exit_code == 0, res.output
    floor = json.loads((out / "artifacts" / "arrange.json").read_text())
    a, b = floor["members"]
    assert a["pose_source"] == "job" and a["calibration_ok"] is None
    assert b["pose_source"] == "markers" and b["calibration_ok"] is True
    p = b["placement"]
    # the file holds 4 decimals (0.1 µm), so the pose comes back to within a few 0.1 µm and 1e-5 degrees
    assert (p["x_mm"], p["y_mm"], p["z_mm"]) == pytest.approx((3003.0, -2.0, 20.0), abs=1e-3)
    assert p["rz_deg"] == pytest.approx(91.5, abs=1e-4)
    assert max(b["residuals_mm"]) < 1e-3 and len(b["residuals_mm"]) == 3
    # B's W1 starts at its {O}'s origin: at the measured pose, (3003, -2, 20)
    w = floor["joints"][1]["welds"][0]["segments"][0]
    assert w["start"] == pytest.approx([3003.0, -2.0, 20.0], abs=1e-3)
    rows = json.loads((out / "summary.json").read_text())["sections"]["floor"]["blocks"]
    assert rows[1]["pose_source"] == "markers" and rows[1]["max_residual_mm"] < 1e-3


def test_the_cell_s_vision_offset_is_the_one_used(toy_plugins, tmp_path):
    text = TWO_BLOCKS.replace("cell:\n", "cell:\n  vision: {offset_mm: 250.0}\n")
    job = write_floor_job(tmp_path, options=", markers: b.csv", text=text)
    write_markers(tmp_path, offset_mm=250.0)
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 0, res.output
    p = json.loads((tmp_path / "o" / "artifacts" / "arrange.json").read_text())["members"][1]["placement"]
    assert (p["x_mm"], p["y_mm"], p["rz_deg"]) == pytest.approx((3003.0, -2.0, 91.5), abs=1e-3)
    write_markers(tmp_path, offset_mm=300.0)  # read as if the sensor sat 300 mm ahead: 50 mm off along its x
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o2")
    assert res.exit_code == 0, res.output
    p = json.loads((tmp_path / "o2" / "artifacts" / "arrange.json").read_text())["members"][1]["placement"]
    assert math.hypot(p["x_mm"] - 3003.0, p["y_mm"] + 2.0) == pytest.approx(50.0, abs=1e-3)


def test_a_block_whose_markers_disagree_is_left_off_the_floor(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path, options=", markers: b.csv")
    write_markers(tmp_path, bump_m2_mm=6.0)
    out = tmp_path / "o"
    res = invoke(toy_plugins, "run", job, "--out", out)
    assert res.exit_code == 0, res.output
    summary = json.loads((out / "summary.json").read_text())
    assert [m["name"] for m in summary["floor"]["members"]] == ["A"]
    (left,) = summary["floor"]["left_off"]
    assert left["name"] == "B" and left["calibration_ok"] is False and max(left["residuals_mm"]) > 1.0
    assert left["reason"].startswith("marker calibration failed: marker M2")
    assert summary["seams"]["count"] == 2  # A's only
    assert any("block 'B' is left off the floor" in w for w in summary["warnings"])
    assert "left off" in res.output


def test_a_marker_file_missing_a_marker_is_one_line_naming_the_file(toy_plugins, tmp_path):
    job = write_floor_job(tmp_path, options=", markers: b.csv")
    write_markers(tmp_path)
    lines = (tmp_path / "b.csv").read_text().splitlines()
    (tmp_path / "b.csv").write_text("\n".join(ln for ln in lines if not ln.startswith("M3")) + "\n")
    res = invoke(toy_plugins, "run", job, "--out", tmp_path / "o")
    assert res.exit_code == 2, res.output
    line = one_error_line(res)
    assert f"{tmp_path / 'b.csv'}:3: 2 marker(s); expected 3 (M1, M2, M3): M3 missing" in line
    assert not (tmp_path / "o").exists()


def test_a_job_without_a_read_stage_is_told_to_add_one(toy_plugins, tmp_path):
    from olp_core.jobs import JobValidationError, load_job
    from olp_core.testing import TOY_JOB, write_toy_job

    job = write_toy_job(tmp_path, TOY_JOB.replace("  - stage: read\n    use: toy\n    input: block.toy\n", ""))
    with pytest.raises(JobValidationError, match="stage 'classify' needs a 'read' stage before it"):
        load_job(job)
