"""Block calibration from vision markers (olp_core.floor.markers; seed 1 §5.1, eqs. 11–13)."""

import itertools
import math

import numpy as np
import pytest

from olp_core.domain import Placement
from olp_core.domain.block import Block, BlockGeometry, Joint, Mesh, Segment, Weld
from olp_core.errors import UserInputError
from olp_core.floor.markers import (
    MarkerFileError,
    MarkerReading,
    calibrate_block,
    convex_hull_xy,
    design_markers_mm,
    marker_file_text,
    marker_in_world,
    read_marker_file,
)

HEADER = "marker,x_vision_mm,y_vision_mm,gantry_x_mm,gantry_y_mm,gantry_rz_deg\n"


def plate_block(outline, name="B1", z=0.0) -> Block:
    """A block whose one plate is the polygon ``outline`` (mm), fanned into triangles."""
    verts = [(float(x), float(y), z) for x, y in outline]
    faces = [(0, i, i + 1) for i in range(1, len(verts) - 1)]
    return Block(name=name, geometry=BlockGeometry(meshes=[Mesh(name="plate", vertices=verts, faces=faces)]))


def fr65_like_block() -> Block:
    """A 7200 x 3000 mm deck plate with a few interior vertices (fr65's outline)."""
    b = plate_block([(0, 0), (7200, 0), (7200, 3000), (0, 3000)], name="FR65")
    b.geometry.meshes.append(Mesh(name="web", vertices=[(1000, 1500, 0), (1000, 1500, 800), (6000, 1500, 800)],
                                  faces=[(0, 1, 2)]))
    return b


# --------------------------------------------------------------------------------------
# design markers
# --------------------------------------------------------------------------------------


def test_design_markers_of_a_rectangle_hand_computed():
    # hull CCW from (0,0): (0,0) (7200,0) (7200,3000) (0,3000); all four triangles have area
    # 10.8e6 mm²: the first in order (0, 1, 2) wins. Centroid (3600, 1500); each corner moves
    # 100 mm along its diagonal: 100 * (3600, 1500) / 3900 = (92.3077, 38.4615).
    m = design_markers_mm(fr65_like_block())
    dx, dy = 100 * 3600 / 3900, 100 * 1500 / 3900
    np.testing.assert_allclose(m, [[dx, dy], [7200 - dx, dy], [7200 - dx, 3000 - dy]], atol=1e-9)


def test_design_markers_pick_the_largest_triangle_and_ignore_inner_points():
    # an L-shaped plate (two meshes): hull (0,0) (4000,0) (4000,1000) (1000,4000) (0,4000); the
    # inner corner (1000,1000) is no hull vertex. Areas: (0,1,3) = (0,1,4) = (0,2,4) = 8e6 mm²,
    # (0,2,3) = 7.5e6, the rest 2e6 or less: (0,1,3) comes first of the equal maxima.
    outline = [(0, 0), (4000, 0), (4000, 1000), (1000, 1000), (1000, 4000), (0, 4000)]
    b = plate_block([(0, 0), (4000, 0), (4000, 1000), (1000, 1000)])
    b.geometry.meshes.append(plate_block([(0, 0), (1000, 1000), (1000, 4000), (0, 4000)]).geometry.meshes[0])
    hull = convex_hull_xy([p for p in outline])
    np.testing.assert_allclose(hull, [(0, 0), (4000, 0), (4000, 1000), (1000, 4000), (0, 4000)])
    areas = {}
    for i, j, k in itertools.combinations(range(5), 3):
        a, bb, c = hull[i], hull[j], hull[k]
        areas[(i, j, k)] = abs((bb[0] - a[0]) * (c[1] - a[1]) - (bb[1] - a[1]) * (c[0] - a[0])) / 2
    assert max(areas.values()) == 8e6 and areas[(0, 1, 3)] == 8e6
    m = design_markers_mm(b)
    # hull centroid by the shoelace formula
    x, y = hull[:, 0], hull[:, 1]
    c = x * np.roll(y, -1) - np.roll(x, -1) * y
    A = c.sum() / 2
    cen = np.array([((x + np.roll(x, -1)) * c).sum(), ((y + np.roll(y, -1)) * c).sum()]) / (6 * A)
    for got, corner in zip(m, hull[[0, 1, 3]]):
        d = cen - corner
        np.testing.assert_allclose(got, corner + 100 * d / np.hypot(*d), atol=1e-9)
        assert math.isclose(np.hypot(*(got - corner)), 100.0, abs_tol=1e-9)


def test_design_markers_from_weld_points_without_geometry():
    welds = [Weld(id="W1", joint="J-1", position="H", torch=(0, 0, -1),
                  segments=[Segment(start=(0, 0, 10), end=(2000, 0, 10))]),
             Weld(id="W2", joint="J-1", position="H", torch=(0, 0, -1),
                  segments=[Segment(start=(2000, 0, 10), end=(2000, 1000, 10))])]
    b = Block(name="W", joints=[Joint(id="J-1", part_a="a", part_b="b", thickness_a_mm=10, thickness_b_mm=10,
                                      welds=welds)])
    m = design_markers_mm(b)
    # hull = the triangle (0,0) (2000,0) (2000,1000); centroid (4000/3, 1000/3)
    cen = np.array([4000 / 3, 1000 / 3])
    for got, corner in zip(m, [(0, 0), (2000, 0), (2000, 1000)]):
        d = cen - np.array(corner)
        np.testing.assert_allclose(got, np.array(corner) + 100 * d / np.hypot(*d), atol=1e-9)


def test_design_markers_refuse_a_block_without_area():
    with pytest.raises(UserInputError, match="no plate geometry and no weld points"):
        design_markers_mm(Block(name="empty"))
    with pytest.raises(UserInputError, match="line or a point"):
        design_markers_mm(plate_block([(0, 0), (1000, 0), (2000, 0)]))
    with pytest.raises(UserInputError, match="markers 100 mm inside need more"):
        design_markers_mm(plate_block([(0, 0), (120, 0), (120, 120), (0, 120)]))


# --------------------------------------------------------------------------------------
# eqs. 11-13 by hand
# --------------------------------------------------------------------------------------


def test_one_marker_through_eqs_11_to_13_by_hand():
    # gantry at (1920, 1850) mm, rotated 90°; the sensor reads (-50, 20) mm.
    # eq. 11: x_B = -50 + 300 = 250, y_B = 20.
    # eq. 12: M_W = (1920, 1850) + Rz(90) (250, 20) = (1920 - 20, 1850 + 250) = (1900, 2100).
    r = MarkerReading(marker="M2", x_vision_mm=-50.0, y_vision_mm=20.0, gantry_x_mm=1920.0, gantry_y_mm=1850.0,
                      gantry_rz_deg=90.0)
    np.testing.assert_allclose(marker_in_world(r), [1900.0, 2100.0], atol=1e-9)
    # the block: design markers (100,100) (1100,100) (100,600) in {O}; placed at (2000, 1000), 90°:
    # M1_W = (2000 - 100, 1000 + 100) = (1900, 1100); M2_W = (2000 - 100, 1000 + 1100) = (1900, 2100);
    # M3_W = (2000 - 600, 1000 + 100) = (1400, 1100).
    design = [(100.0, 100.0), (1100.0, 100.0), (100.0, 600.0)]
    readings = [
        # M1: gantry (1587.5, 1107), rz 0: x_B = 12.5 + 300 = 312.5, y_B = -7 -> (1900, 1100)
        MarkerReading(marker="M1", x_vision_mm=12.5, y_vision_mm=-7.0, gantry_x_mm=1587.5, gantry_y_mm=1107.0,
                      gantry_rz_deg=0.0),
        r,
        # M3: the sensor right over it: gantry (1100, 1100), reading (0, 0) -> (1400, 1100)
        MarkerReading(marker="M3", x_vision_mm=0.0, y_vision_mm=0.0, gantry_x_mm=1100.0, gantry_y_mm=1100.0,
                      gantry_rz_deg=0.0),
    ]
    cal = calibrate_block(design, readings, z_mm=35.0)
    assert cal.ok and cal.reason == ""
    np.testing.assert_allclose(cal.measured_w_mm, [(1900, 1100), (1900, 2100), (1400, 1100)], atol=1e-9)
    # eq. 13: ^W T_O = [[cos90, -sin90, 0, 2000], [sin90, cos90, 0, 1000], [0, 0, 1, 35]]
    p = cal.placement
    assert (round(p.x_mm, 9), round(p.y_mm, 9), p.z_mm, round(p.rz_deg, 9)) == (2000.0, 1000.0, 35.0, 90.0)
    assert max(cal.residuals_mm) < 1e-9 and cal.rms_mm < 1e-9
    # any reading order, a different sensor offset (250 mm: every x_B 50 mm shorter along the gantry's x)
    cal2 = calibrate_block(design, readings[::-1], z_mm=35.0)
    assert cal2.placement == cal.placement
    shifted = calibrate_block(design, [x.model_copy(update={"x_vision_mm": x.x_vision_mm + 50.0}) for x in readings],
                              offset_mm=250.0, z_mm=35.0)
    np.testing.assert_allclose([shifted.placement.x_mm, shifted.placement.y_mm, shifted.placement.rz_deg],
                               [2000.0, 1000.0, 90.0], atol=1e-9)


# --------------------------------------------------------------------------------------
# recovery of injected offsets
# --------------------------------------------------------------------------------------


def _rot(deg):
    t = math.radians(deg)
    return np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])


def sensed(design, nominal: Placement, true: Placement, rng=None, sigma=0.0, gantry_rz=0.0, offset=300.0):
    """What a vision sensor sees (written out here, independent of the module): the gantry
    brings the sensor over each marker's nominal position; the reading is the true marker
    in the sensor's frame."""
    out = []
    for n, d in enumerate(np.asarray(design)):
        nominal_w = _rot(nominal.rz_deg) @ d + [nominal.x_mm, nominal.y_mm]
        true_w = _rot(true.rz_deg) @ d + [true.x_mm, true.y_mm]
        g = nominal_w - _rot(gantry_rz) @ [offset, 0.0]
        b = _rot(gantry_rz).T @ (true_w - g)
        v = np.array([b[0] - offset, b[1]])
        if rng is not None:
            v = v + rng.normal(0.0, sigma, 2)
        out.append(MarkerReading(marker=f"M{n + 1}", x_vision_mm=v[0], y_vision_mm=v[1], gantry_x_mm=g[0],
                                 gantry_y_mm=g[1], gantry_rz_deg=gantry_rz))
    return out


def _angle_error(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


def test_exact_recovery_without_noise():
    design = design_markers_mm(fr65_like_block())
    nominal = Placement(x_mm=1000.0, y_mm=-1500.0, rz_deg=0.0)
    true = Placement(x_mm=1006.5, y_mm=-1503.25, rz_deg=1.75)
    for grz in (0.0, 30.0, -90.0):
        cal = calibrate_block(design, sensed(design, nominal, true, gantry_rz=grz))
        assert cal.ok
        assert abs(cal.placement.x_mm - true.x_mm) < 1e-9 and abs(cal.placement.y_mm - true.y_mm) < 1e-9
        assert _angle_error(cal.placement.rz_deg, true.rz_deg) < 1e-9 and max(cal.residuals_mm) < 1e-9


def test_offsets_of_several_mm_and_2_degrees_recovered_with_noise():
    """50 seeded trials: offsets up to 8 mm and 2°, sensor noise sigma 0.1 mm; the worst error
    of {O}'s origin and of its rotation stays within 0.5 mm and 0.05°."""
    design = design_markers_mm(fr65_like_block())
    nominal = Placement(x_mm=1000.0, y_mm=-1500.0, rz_deg=90.0)
    rng = np.random.default_rng(14)
    worst_mm = worst_deg = 0.0
    for _ in range(50):
        dx, dy = rng.uniform(-8.0, 8.0, 2)
        drz = rng.uniform(-2.0, 2.0)
        true = Placement(x_mm=nominal.x_mm + dx, y_mm=nominal.y_mm + dy, rz_deg=nominal.rz_deg + drz)
        cal = calibrate_block(design, sensed(design, nominal, true, rng, sigma=0.1))
        assert cal.ok, cal.reason
        worst_mm = max(worst_mm, math.hypot(cal.placement.x_mm - true.x_mm, cal.placement.y_mm - true.y_mm))
        worst_deg = max(worst_deg, _angle_error(cal.placement.rz_deg, true.rz_deg))
    # measured: worst 0.29 mm and 0.0030° over these 50 trials (the origin lies 3.9 m from the
    # markers' centroid: 0.003° there is 0.2 mm)
    assert worst_mm < 0.5 and worst_deg < 0.05
    assert worst_mm > 0.01  # the noise is really there


def test_a_displaced_marker_is_rejected_by_name():
    design = design_markers_mm(fr65_like_block())
    nominal = Placement(x_mm=1000.0, y_mm=-1500.0)
    true = Placement(x_mm=1003.0, y_mm=-1498.0, rz_deg=0.5)
    readings = sensed(design, nominal, true)
    # M3 sits 5 mm off where the drawing has it (the sticker was put on wrong)
    readings[2] = readings[2].model_copy(update={"x_vision_mm": readings[2].x_vision_mm + 3.0,
                                                 "y_vision_mm": readings[2].y_vision_mm - 4.0})
    cal = calibrate_block(design, readings, tolerance_mm=1.0)
    assert not cal.ok and cal.suspect == "M3"
    # the rigid fit spreads M3's 5 mm over all three residuals (here M2's is the largest);
    # the distances tell: M1-M2 is as drawn, M2-M3 is 4 mm and M1-M3 1.3 mm longer/shorter
    assert max(cal.residuals_mm) > 1.0 and 4.0 < sum(cal.residuals_mm) < 8.0
    assert cal.reason.startswith(f"marker M3 is off: residual {cal.residuals_mm[2]:.2f} mm (residuals M1 "
                                 f"{cal.residuals_mm[0]:.2f} mm, M2 {cal.residuals_mm[1]:.2f} mm, M3 ")
    assert "M1–M2 by +0.00 mm" in cal.reason and cal.reason.endswith("the block is not run")
    # a second marker off as well: no single suspect, the worst residual is named
    # (along M1-M2: moved at right angles to it, M1-M2 would keep its length and three markers
    # could not tell; see odd_marker)
    readings[0] = readings[0].model_copy(update={"x_vision_mm": readings[0].x_vision_mm + 6.0})
    two = calibrate_block(design, readings, tolerance_mm=1.0)
    worst = int(np.argmax(two.residuals_mm))
    assert not two.ok and two.suspect is None
    assert two.reason.startswith(f"marker {two.markers[worst]}: residual {two.residuals_mm[worst]:.2f} mm exceeds")
    readings = sensed(design, nominal, true)
    readings[2] = readings[2].model_copy(update={"x_vision_mm": readings[2].x_vision_mm + 3.0,
                                                 "y_vision_mm": readings[2].y_vision_mm - 4.0})
    # a generous tolerance accepts it; 5 mm never vanishes into the fit
    assert calibrate_block(design, readings, tolerance_mm=5.0).ok
    assert cal.rms_mm > 1.0


def test_calibration_refuses_missing_or_unknown_readings():
    design = design_markers_mm(fr65_like_block())
    readings = sensed(design, Placement(), Placement())
    with pytest.raises(UserInputError, match="no reading of marker M2"):
        calibrate_block(design, [readings[0], readings[2]])
    with pytest.raises(UserInputError, match="read twice"):
        calibrate_block(design, [readings[0], readings[0], readings[1], readings[2]])
    with pytest.raises(UserInputError, match="tolerance"):
        calibrate_block(design, readings, tolerance_mm=float("nan"))


# --------------------------------------------------------------------------------------
# marker observation files
# --------------------------------------------------------------------------------------

GOOD = ("# vision sensor, block FR65\n" + HEADER
        + "M1,12.5,-7.0,1587.5,1107.0,0.0\n\n"
        + "M2,-50,20,1920,1850,90\n"
        + "# a comment between lines\n"
        + "M3,0,0,1100,1100,0\n")


def test_read_marker_file(tmp_path):
    p = tmp_path / "FR65.markers.csv"
    p.write_text(GOOD, encoding="utf-8")
    rs = read_marker_file(p)
    assert [(r.marker, r.source_line) for r in rs] == [("M1", 3), ("M2", 5), ("M3", 7)]
    assert rs[1].model_dump(exclude={"source_line"}) == dict(marker="M2", x_vision_mm=-50.0, y_vision_mm=20.0,
                                                            gantry_x_mm=1920.0, gantry_y_mm=1850.0,
                                                            gantry_rz_deg=90.0)
    # columns in another order
    q = tmp_path / "swapped.csv"
    q.write_text("gantry_rz_deg,gantry_y_mm,gantry_x_mm,y_vision_mm,x_vision_mm,marker\n0,1,2,3,4,M1\n"
                 "0,0,0,0,0,M2\n0,0,0,0,0,M3\n", encoding="utf-8")
    r1 = read_marker_file(q)[0]
    assert (r1.x_vision_mm, r1.y_vision_mm, r1.gantry_x_mm, r1.gantry_y_mm) == (4.0, 3.0, 2.0, 1.0)


def test_marker_file_round_trip(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text(GOOD, encoding="utf-8")
    rs = read_marker_file(p)
    text = marker_file_text(rs, comment="block FR65")
    assert text.splitlines()[:3] == ["# block FR65", HEADER.strip(), "M1,12.5000,-7.0000,1587.5000,1107.0000,0.0000"]
    q = tmp_path / "again.csv"
    q.write_text(text, encoding="utf-8")
    assert [r.model_dump(exclude={"source_line"}) for r in read_marker_file(q)] == \
           [r.model_dump(exclude={"source_line"}) for r in rs]


@pytest.mark.parametrize("text, line, expected", [
    (HEADER + "M1,nan,0,0,0,0\nM2,0,0,0,0,0\nM3,0,0,0,0,0\n", 2, "column x_vision_mm: expected a number"),
    (HEADER + "M1,0,0,0,0,0\nM2,0,abc,0,0,0\nM3,0,0,0,0,0\n", 3, "column y_vision_mm: expected a number in mm"),
    (HEADER + "M1,0,0,0,0,1e9\nM2,0,0,0,0,0\nM3,0,0,0,0,0\n", 2, "column gantry_rz_deg: '1e9' is out of range"),
    ("marker,x_vision_mm,y_vision_mm,gantry_x_mm,gantry_y_mm\nM1,0,0,0,0\n", 1, "missing column gantry_rz_deg"),
    ("# c\nmarker,x_vision_mm,y_vision_mm,gantry_x_mm,gantry_y_mm,gantry_rz_deg,z\n", 2, "unknown column z"),
    (HEADER + "M1,0,0,0,0,0\nM1,1,0,0,0,0\nM3,0,0,0,0,0\n", 3, "marker M1 appears twice (first on line 2)"),
    (HEADER + "M1,0,0,0,0,0\nM4,0,0,0,0,0\n", 3, "unknown marker 'M4'; expected one of M1, M2, M3"),
    (HEADER + "M1,0,0,0,0,0\nM3,0,0,0,0,0\n", 3, "2 marker(s); expected 3 (M1, M2, M3): M2 missing"),
    (HEADER + "M1,0,0,0,0\n", 2, "5 fields; expected 6"),
    ("# only a comment\n", 1, "empty; expected the header"),
])
def test_marker_file_errors_name_file_line_and_what_was_expected(tmp_path, text, line, expected):
    p = tmp_path / "bad.csv"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(MarkerFileError) as e:
        read_marker_file(p)
    assert str(e.value).startswith(f"{p}:{line}: ")
    assert expected in str(e.value)
    assert "\n" not in str(e.value)


def test_marker_file_not_utf8_or_missing(tmp_path):
    p = tmp_path / "bin.csv"
    p.write_bytes(HEADER.encode() + b"M1,\xff,0,0,0,0\n")
    with pytest.raises(MarkerFileError, match=r"bin.csv:2: not UTF-8"):
        read_marker_file(p)
    with pytest.raises(MarkerFileError, match="nope.csv: file not found"):
        read_marker_file(tmp_path / "nope.csv")
    with pytest.raises(MarkerFileError, match="is a folder, expected a marker observation file"):
        read_marker_file(tmp_path)
