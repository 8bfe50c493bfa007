"""The emulated vision sensor (olp_dsme_controller.vision) and ``olp dsme vision``:
emulator → marker file → olp_core.floor.markers.calibrate_block (seed 1 §5.1)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from olp_core.domain import Block, BlockGeometry, Placement
from olp_core.domain.block import Mesh
from olp_core.floor.markers import (calibrate_block, design_markers_mm, marker_file_text, outline_centroid_mm,
                                    read_marker_file)
from olp_dsme_controller.vision import (MarkerNotInViewError, VisionSensor, offset_placement, sense_markers,
                                        world_xy)

ROOT = Path(__file__).resolve().parents[3]


def deck_block(name="DECK", w=7200.0, h=3000.0) -> Block:
    """A w x h mm deck plate (two triangles), {O} at its corner."""
    return Block(name=name, geometry=BlockGeometry(meshes=[Mesh(
        name="deck", vertices=[(0, 0, 0), (w, 0, 0), (w, h, 0), (0, h, 0)], faces=[(0, 1, 2), (0, 2, 3)])]))


def _angle_error(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def test_the_sensor_by_hand():
    # design marker (1000, 500) in {O}; nominal block at (2000, 1000), 0°: marker at (3000, 1500) in {W}.
    # The gantry puts the sensor (300 mm ahead of {B}) over it: {B} at (2700, 1500), rz 0.
    # The true block is 4 mm further in x and 3 mm in y: the sensor sees the marker at (4, 3).
    nominal = Placement(x_mm=2000.0, y_mm=1000.0)
    true = Placement(x_mm=2004.0, y_mm=1003.0)
    (r,) = sense_markers([(1000.0, 500.0)], nominal, true, labels=("M1",))
    assert (r.gantry_x_mm, r.gantry_y_mm, r.gantry_rz_deg) == (2700.0, 1500.0, 0.0)
    assert (round(r.x_vision_mm, 9), round(r.y_vision_mm, 9)) == (4.0, 3.0)
    # the gantry turned 90°: {B} at (3000, 1200); the offset (4, 3) in {W} is (3, -4) in the sensor's frame
    (r,) = sense_markers([(1000.0, 500.0)], nominal, true, gantry_rz_deg=90.0, labels=("M1",))
    np.testing.assert_allclose([r.gantry_x_mm, r.gantry_y_mm], [3000.0, 1200.0], atol=1e-9)
    np.testing.assert_allclose([r.x_vision_mm, r.y_vision_mm], [3.0, -4.0], atol=1e-9)


def test_offset_turns_about_the_given_centre():
    nominal = Placement(x_mm=1000.0, y_mm=-1500.0, rz_deg=0.0)
    true = offset_placement(nominal, (3600.0, 1500.0), 5.0, -2.0, 90.0)
    # the centre (4600, 0) in {W} stays, then moves (5, -2); {O}'s origin (1000, -1500) turns to (6100, -3600)
    np.testing.assert_allclose(world_xy(true, [(3600.0, 1500.0)])[0], [4605.0, -2.0], atol=1e-9)
    np.testing.assert_allclose([true.x_mm, true.y_mm, true.rz_deg], [6105.0, -3602.0, 90.0], atol=1e-9)


def test_round_trip_recovers_the_injected_offset(tmp_path):
    """Emulator → file → read_marker_file → calibrate_block, 30 seeded offsets of up to 8 mm
    and 2° with 0.05 mm noise: {O} within 0.5 mm and 0.05° of the true placement."""
    block = deck_block()
    design = design_markers_mm(block)
    centre = outline_centroid_mm(block)
    nominal = Placement(x_mm=1000.0, y_mm=-1500.0, rz_deg=0.0)
    rng = np.random.default_rng(5)
    worst_mm = worst_deg = 0.0
    for trial in range(30):
        dx, dy = rng.uniform(-8.0, 8.0, 2)
        drz = float(rng.uniform(-2.0, 2.0))
        true = offset_placement(nominal, centre, dx, dy, drz)
        readings = sense_markers(design, nominal, true, sensor=VisionSensor(sigma_mm=0.05), rng=rng,
                                 gantry_rz_deg=[0.0, 0.0, 180.0])
        p = tmp_path / f"t{trial}.csv"
        p.write_text(marker_file_text(readings), encoding="utf-8")
        cal = calibrate_block(design, read_marker_file(p))
        assert cal.ok, cal.reason
        worst_mm = max(worst_mm, math.hypot(cal.placement.x_mm - true.x_mm, cal.placement.y_mm - true.y_mm))
        worst_deg = max(worst_deg, _angle_error(cal.placement.rz_deg, true.rz_deg))
    assert worst_mm < 0.5 and worst_deg < 0.05
    assert worst_mm > 0.005  # the noise is there: this is no identity


def test_round_trip_without_noise_is_exact():
    block = deck_block(w=5000.0, h=2000.0)
    design = design_markers_mm(block)
    nominal = Placement(x_mm=-300.0, y_mm=800.0, rz_deg=-90.0)
    true = offset_placement(nominal, outline_centroid_mm(block), 7.5, -6.0, -1.8)
    cal = calibrate_block(design, sense_markers(design, nominal, true))
    assert abs(cal.placement.x_mm - true.x_mm) < 1e-9 and abs(cal.placement.y_mm - true.y_mm) < 1e-9
    assert _angle_error(cal.placement.rz_deg, true.rz_deg) < 1e-9


def test_marker_out_of_view_is_an_error_naming_it():
    block = deck_block()
    design = design_markers_mm(block)
    nominal = Placement()
    # 3° about the centre moves M1 (3508, 1462) mm from it by 0.0524 * 3508 = 184 mm in y: out of the ±150 mm field
    true = offset_placement(nominal, outline_centroid_mm(block), 0.0, 0.0, 3.0)
    with pytest.raises(MarkerNotInViewError, match=r"DECK: marker M1 not in view: .* outside its ±150 mm field"):
        sense_markers(design, nominal, true, block="DECK")
    # a wider field sees it
    assert len(sense_markers(design, nominal, true, sensor=VisionSensor(field_mm=250.0))) == 3
    # a shift alone: 160 mm in x puts every marker outside; the first is named
    with pytest.raises(MarkerNotInViewError, match=r"marker M1 not in view: .* at \(160.0, 0.0\) mm"):
        sense_markers(design, nominal, Placement(x_mm=160.0))
    # the field is square in the sensor's frame: the gantry turned 90° sees a 160 mm shift in x as y
    with pytest.raises(MarkerNotInViewError, match=r"at \(0.0, -160.0\) mm"):
        sense_markers(design, nominal, Placement(x_mm=160.0), gantry_rz_deg=90.0)


def test_the_gantry_must_reach_over_each_marker():
    from olp_core.domain import Gantry
    from olp_dsme_controller.vision import MarkerOutOfReachError

    design = design_markers_mm(deck_block())
    # block at (0, 0): {B} over M1 at x 92.3 - 300 = -207.7 mm, before the gantry's x span [0, 9500]
    with pytest.raises(MarkerOutOfReachError, match=r"marker M1 at \(92.3, 38.5\) mm: the gantry cannot put the "
                                                    r"sensor over it: its x would be -207.7 mm, outside the gantry's "
                                                    r"range \[0, 9500\] mm"):
        sense_markers(design, Placement(), Placement(), block="DECK",
                      gantry=Gantry(span_x_mm=(0.0, 9500.0), span_y_mm=(-2500.0, 2500.0)))
    # turned 180°, the sensor looks back: {B} at 92.3 + 300 mm, in reach
    rs = sense_markers(design, Placement(), Placement(), gantry_rz_deg=180.0,
                       gantry=Gantry(span_x_mm=(0.0, 9500.0), span_y_mm=(-2500.0, 3000.0)))
    assert round(rs[0].gantry_x_mm, 4) == 392.3077
    with pytest.raises(MarkerOutOfReachError, match=r"marker M3 .* its y would be 2961.5 mm"):
        sense_markers(design, Placement(), Placement(), gantry_rz_deg=180.0,
                      gantry=Gantry(span_x_mm=(0.0, 9500.0), span_y_mm=(-2500.0, 2500.0)))


def test_noise_needs_a_generator_and_sensor_values_are_checked():
    with pytest.raises(ValueError, match="seeded numpy Generator"):
        sense_markers([(0, 0)], Placement(), Placement(), sensor=VisionSensor(sigma_mm=0.1), labels=("M1",))
    with pytest.raises(Exception, match="field_mm"):
        VisionSensor(field_mm=0.0)


# --------------------------------------------------------------------------------------
# olp dsme vision
# --------------------------------------------------------------------------------------


def _olp(*args):
    from olp_core.cli import build_app

    return CliRunner().invoke(build_app(), [str(a) for a in args])


def fake_run(tmp_path, block: Block, placement="{x_mm: 1000.0, y_mm: -1500.0, z_mm: 0.0, rz_deg: 0.0}") -> Path:
    """An output folder as ``olp run`` leaves it, as far as the command reads it."""
    job = tmp_path / "deck.yaml"
    job.write_text(f"name: deck\ncell:\n  placement: {placement}\n  robots:\n"
                   "    - {name: R1, model: dsme_gantry_robot}\n"
                   "stages:\n  - {stage: read, use: tribon, input: deck.wld}\n", encoding="utf-8")
    out = tmp_path / "out"
    (out / "artifacts").mkdir(parents=True)
    (out / "artifacts" / "read.json").write_text(block.model_dump_json(), encoding="utf-8")
    (out / "summary.json").write_text(f'{{"job": "deck", "job_file": "{job}"}}\n', encoding="utf-8")
    return out


def test_command_writes_a_marker_file_calibrate_block_reads_back(tmp_path):
    block = deck_block()
    run = fake_run(tmp_path, block)
    f = tmp_path / "DECK.markers.csv"
    r = _olp("dsme", "vision", run, "--block", "DECK", "--offset", "6,-4,2", "--noise-mm", "0.05", "--seed", "3",
             "-o", f)
    assert r.exit_code == 0, r.output
    assert "markers of block DECK" in r.output
    lines = f.read_text(encoding="utf-8").splitlines()
    assert lines[0].startswith("# olp dsme vision: block DECK, nominal placement x 1000 mm, y -1500 mm, rz 0 deg")
    assert lines[2] == "marker,x_vision_mm,y_vision_mm,gantry_x_mm,gantry_y_mm,gantry_rz_deg"
    assert [ln.split(",")[0] for ln in lines[3:]] == ["M1", "M2", "M3"]
    cal = calibrate_block(design_markers_mm(block), read_marker_file(f))
    true = offset_placement(Placement(x_mm=1000.0, y_mm=-1500.0), outline_centroid_mm(block), 6.0, -4.0, 2.0)
    assert cal.ok
    assert math.hypot(cal.placement.x_mm - true.x_mm, cal.placement.y_mm - true.y_mm) < 0.5
    assert _angle_error(cal.placement.rz_deg, 2.0) < 0.05
    # the same seed: the same bytes; another seed: other readings
    g = tmp_path / "again.csv"
    assert _olp("dsme", "vision", run, "--offset", "6,-4,2", "--noise-mm", "0.05", "--seed", "3",
                "-o", g).exit_code == 0
    assert g.read_bytes() == f.read_bytes()
    h = tmp_path / "other.csv"
    assert _olp("dsme", "vision", run, "--offset", "6,-4,2", "--noise-mm", "0.05", "--seed", "4",
                "-o", h).exit_code == 0
    assert h.read_bytes() != f.read_bytes()


def test_command_refuses_with_one_line_and_writes_nothing(tmp_path):
    run = fake_run(tmp_path, deck_block())
    f = tmp_path / "m.csv"
    r = _olp("dsme", "vision", run, "--offset", "0,0,3", "-o", f)
    assert r.exit_code == 2
    assert "marker M1 not in view" in r.output and len(r.output.strip().splitlines()) == 1
    assert not f.exists() and list(tmp_path.glob(".m.csv.*")) == []
    # an old file stays as it was
    f.write_text("old\n", encoding="utf-8")
    assert _olp("dsme", "vision", run, "--offset", "0,0,3", "-o", f).exit_code == 2
    assert f.read_text(encoding="utf-8") == "old\n"
    for args, expected in [
        (("--block", "FR65", "-o", f), "--block FR65: no such block"),
        (("--offset", "1,2", "-o", f), "--offset '1,2': expected DX_MM,DY_MM,DRZ_DEG"),
        (("-o", tmp_path / "nope" / "m.csv"), "cannot write: its folder does not exist"),
    ]:
        r = _olp("dsme", "vision", run, *args)
        assert r.exit_code == 2 and expected in r.output, r.output
    r = _olp("dsme", "vision", tmp_path / "missing", "-o", f)
    assert r.exit_code == 2 and "no such job file or output folder" in r.output
    r = _olp("dsme", "vision", tmp_path, "-o", f)
    assert r.exit_code == 2 and "not the output folder of a run" in r.output


def test_command_on_the_fr65_job(tmp_path):
    """The block read by fr65's own reader, at the job's cell.placement (1000, -1500) mm."""
    pytest.importorskip("olp_tribon")
    f = tmp_path / "fr65.csv"
    r = _olp("dsme", "vision", ROOT / "jobs" / "fr65.yaml", "--block", "FR65-74sl", "--offset", "5,-3,1.5",
             "--noise-mm", "0.1", "--seed", "65", "-o", f)
    assert r.exit_code == 0, r.output
    rs = read_marker_file(f)
    # the sensor stood over the nominal markers: 100 mm inside the 7200 x 3000 mm deck's corners, -300 mm in x
    np.testing.assert_allclose([(x.gantry_x_mm, x.gantry_y_mm) for x in rs],
                               [(792.3077, -1461.5385), (7807.6923, -1461.5385), (7807.6923, 1461.5385)], atol=1e-4)
    # the core's calibration finds the 1.5° and the block's centre moved by (5, -3) mm
    design = np.array([[92.3077, 38.4615], [7107.6923, 38.4615], [7107.6923, 2961.5385]])
    cal = calibrate_block(design, rs)
    assert cal.ok and _angle_error(cal.placement.rz_deg, 1.5) < 0.05
    centre = world_xy(cal.placement, [(3600.0, 1500.0)])[0]
    assert math.hypot(centre[0] - (1000.0 + 3600.0 + 5.0), centre[1] - (-1500.0 + 1500.0 - 3.0)) < 0.5
