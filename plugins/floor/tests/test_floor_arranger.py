"""The ``packer`` arranger in a job: toy blocks on a floor of three robot zones."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from olp_core.testing import toy_plugins


def rect_welds(w, h, inner_mm):
    """A toy block w × h mm: its four edges welded, plus ``inner_mm`` of weld along x at
    y = h/2 starting 500 mm from its left edge (all at z 0)."""
    lines = [f"0,0,0 {w},0,0", f"{w},0,0 {w},{h},0", f"{w},{h},0 0,{h},0", f"0,{h},0 0,0,0"]
    if inner_mm:
        lines.append(f"500,{h / 2},0 {500 + inner_mm},{h / 2},0")
    return "TOY\n" + "\n".join(lines) + "\n"


JOB = """\
name: day1
seed: 5
cell:
  gantry:
    span_x_mm: [0, 12000]
  floor:
    x_mm: [0, 12000]
    y_mm: [0, 4000]
    keep_out:
      - {{label: pillar, x_mm: [5500, 6500], y_mm: [3000, 4000]}}
  robots:
    - {{name: R1, model: toy-arm, gantry: true, zone: {{x_min_mm: 0, x_max_mm: 4000}}}}
    - {{name: R2, model: toy-arm, gantry: true, zone: {{x_min_mm: 4000, x_max_mm: 8000}}}}
    - {{name: R3, model: toy-arm, gantry: true, zone: {{x_min_mm: 8000, x_max_mm: 12000}}}}
stages:
  - stage: read
    use: toy
    blocks:
{blocks}
  - stage: arrange
    use: packer
    options: {options}
"""


def write_job(folder: Path, blocks: dict[str, str], options: str = "{grid_mm: 100, margin_mm: 200, edge_mm: 0}",
              placements: dict[str, str] | None = None) -> Path:
    rows = []
    for name, cad in blocks.items():
        (folder / f"{name}.toy").write_text(cad)
        rows.append(f"      - name: {name}\n        input: {name}.toy")
        if placements and name in placements:
            rows.append(f"        placement: {placements[name]}")
    path = folder / "job.yaml"
    path.write_text(JOB.format(blocks="\n".join(rows), options=options))
    return path


def floor_plugins():
    import olp_floor.plugin

    return toy_plugins(("floor", olp_floor.plugin))


def run(job: Path, out: Path):
    from olp_core.jobs import load_job
    from olp_core.runner import run_job

    return run_job(load_job(job), floor_plugins(), out=out)


def test_packer_arranges_four_blocks_balanced_and_writes_the_work_order(tmp_path):
    # four 3,000 × 2,000 blocks; their weld: edges 10,000 mm each plus 0 / 1,000 / 1,000 / 2,000
    blocks = {"A": rect_welds(3000, 2000, 0), "B": rect_welds(3000, 2000, 1000),
              "C": rect_welds(3000, 2000, 1000), "D": rect_welds(3000, 2000, 2000)}
    options = "{grid_mm: 100, margin_mm: 200, edge_mm: 0, exact_limit_s: 2}"
    res = run(write_job(tmp_path, blocks, options=options), tmp_path / "out")
    floor = res.state.block
    assert sorted(m.name for m in floor.members) == ["A", "B", "C", "D"] and floor.left_off == []
    assert {m.pose_source for m in floor.members} == {"arranged"}
    assert len(floor.welds()) == 4 * 4 + 3
    fig = json.loads(floor.info["packer"])
    assert fig["weld_mm_by_robot"].keys() == {"R1", "R2", "R3"}
    total = sum(fig["weld_mm_by_robot"].values())
    assert total == pytest.approx(44000.0)
    # balanced within one 250 mm weld piece of an even split (measured: 14,750 / 14,750 / 14,500 mm);
    assert max(fig["weld_mm_by_robot"].values()) <= total / 3 + 250.0
    assert fig["cycle_lower_bound_s"] == pytest.approx(total / 3 / 5.0)
    assert fig["cycle_s"] == pytest.approx(max(fig["weld_mm_by_robot"].values()) / 5.0)
    # 4 × 6 m² on 48 - 1 m²
    assert fig["utilisation_pct"] == pytest.approx(100 * 24 / 47, abs=1e-3)
    assert fig["exact"] is not None and fig["gap"]["cycle_pct"] >= 0
    assert fig["files"] == ["arrange/work_order.pdf", "arrange/work_order.png", "arrange/work_order.csv"]
    out = tmp_path / "out"
    for f in fig["files"]:
        assert (out / f).stat().st_size > 0
    rows = (out / "arrange" / "work_order.csv").read_text().splitlines()
    assert len(rows) == 5 and all(r.endswith(",placed") for r in rows[1:])
    sections = {s["key"] if isinstance(s, dict) else s for s in res.summary.get("sections", {})}
    assert "packer" in sections and "floor" in sections
    # the same job again: the same floor, the same work order bytes
    res2 = run(write_job(tmp_path, blocks, options=options), tmp_path / "out2")
    assert res2.state.block.model_dump_json() == floor.model_dump_json()
    for f in fig["files"]:
        assert (tmp_path / "out2" / f).read_bytes() == (out / f).read_bytes()


def test_edge_gap_keeps_every_block_inside_the_floor_by_edge_mm(tmp_path):
    # two 3,000 x 1,500 blocks on the 12 x 4 m floor, 300 mm kept to its edges
    blocks = {"A": rect_welds(3000, 1500, 0), "B": rect_welds(3000, 1500, 1000)}
    res = run(write_job(tmp_path, blocks, options="{grid_mm: 100, margin_mm: 200, edge_mm: 300}"), tmp_path / "out")
    floor = res.state.block
    assert floor.left_off == []
    for m in floor.members:
        xs = [p[0] for p in m.footprint_mm]
        ys = [p[1] for p in m.footprint_mm]
        assert min(xs) >= 300 - 1e-6 and max(xs) <= 12000 - 300 + 1e-6
        assert min(ys) >= 300 - 1e-6 and max(ys) <= 4000 - 300 + 1e-6


def test_a_placed_block_keeps_its_pose_and_a_too_big_one_is_left_off_with_the_reason(tmp_path):
    blocks = {"A": rect_welds(3000, 2000, 0), "F": rect_welds(2000, 2000, 0), "BIG": rect_welds(13000, 3000, 0)}
    res = run(write_job(tmp_path, blocks, placements={"F": "{x_mm: 5000, y_mm: 0, rz_deg: 0}"}), tmp_path / "out")
    floor = res.state.block
    f = next(m for m in floor.members if m.name == "F")
    assert (f.placement.x_mm, f.placement.y_mm, f.placement.rz_deg) == (5000.0, 0.0, 0.0) and f.pose_source == "job"
    assert [m.name for m in floor.left_off] == ["BIG"]
    assert floor.left_off[0].reason == ("does not fit: its footprint (13000 × 3000 mm at its best rotation) is larger "
                                        "than the floor (12000 × 4000 mm)")
    fig = json.loads(floor.info["packer"])
    assert list(fig["not_fit"]) == ["BIG"]
    csv_rows = (tmp_path / "out" / "arrange" / "work_order.csv").read_text().splitlines()
    assert any(r.startswith("F,5000.0,0.0,0.000") and r.endswith(",fixed") for r in csv_rows)


@pytest.mark.parametrize("options, expected", [
    ("{grid_mm: 100, margin_mm: 150}", "margin_mm (150) must be a multiple of grid_mm (100)"),
    ("{rotation: sideways}", "rotation"),
    ("{exact: maybe}", "exact"),
    ("{speed_mm_s: 0}", "speed_mm_s"),
])
def test_bad_options_exit_2_with_one_line(tmp_path, options, expected):
    from olp_core.jobs import load_job
    from olp_core.validate import validate_job

    job = write_job(tmp_path, {"A": rect_welds(3000, 2000, 0)}, options=options)
    with pytest.raises(Exception) as err:
        validate_job(load_job(job), floor_plugins())
    assert getattr(err.value, "exit_code", None) == 2
    text = str(err.value)
    assert "\n" not in text and expected in text and "arrange" in text, text


def test_bad_options_on_the_command_line_exit_2_with_one_line(tmp_path):
    from typer.testing import CliRunner

    from olp_core.cli import build_app

    wld = Path(__file__).resolve().parents[3] / "data" / "fr65" / "FR65-74sl.wld"
    job = tmp_path / "job.yaml"
    job.write_text(JOB.replace("use: toy", "use: tribon").format(
        blocks=f"      - {{name: A, input: {wld}}}\n      - {{name: B, input: {wld}}}",
        options="{grid_mm: 100, margin_mm: 150}").replace("toy-arm", "dsme_gantry_robot"))
    res = CliRunner().invoke(build_app(), ["run", str(job), "--out", str(tmp_path / "out")])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "margin_mm (150) must be a multiple of grid_mm (100)" in lines[0], res.output
    assert "Traceback" not in res.output and not (tmp_path / "out").exists()


def test_weld_pieces_follow_lines_and_arcs_and_keep_their_length():
    from olp_core.domain import Block, Joint, Segment, Weld

    from olp_floor.arranger import weld_pieces

    arc = Segment(start=(1000.0, 0.0, 0.0), mid=(0.0, 1000.0, 0.0), end=(-1000.0, 0.0, 0.0))  # half circle r 1 m
    line = Segment(start=(0.0, 0.0, 0.0), end=(1000.0, 0.0, 0.0))
    welds = [Weld(id="W1", joint="J1", position="H", torch=(0, 0, -1), segments=[line]),
             Weld(id="W2", joint="J1", position="H", torch=(0, 0, -1), segments=[arc])]
    block = Block(name="b", joints=[Joint(id="J1", part_a="A", part_b="B", thickness_a_mm=10, thickness_b_mm=10,
                                          welds=welds)])
    pieces = weld_pieces(block, 250.0)
    line_pieces = pieces[:4]
    assert [(p.x_mm, p.length_mm) for p in line_pieces] == [(125.0, 250.0), (375.0, 250.0), (625.0, 250.0),
                                                            (875.0, 250.0)]
    # the arc: two chords of 1,414 mm, 6 pieces each, lengths scaled to the arc's π × 1,000 mm
    arc_pieces = pieces[4:]
    assert len(arc_pieces) == 12
    assert sum(p.length_mm for p in arc_pieces) == pytest.approx(3141.5927, abs=1e-3)
    assert arc_pieces[0].x_mm == pytest.approx(1000.0 - 1000.0 / 12) and arc_pieces[0].y_mm == pytest.approx(1000 / 12)
