"""The printable work order: files written, the table's numbers, the same bytes twice."""

from __future__ import annotations

import csv

import pytest

from olp_floor.markers import hull_markers_mm
from olp_floor.problem import Pose, Rect, RobotZone
from olp_floor.work_order import OrderEntry, csv_text, table_rows, to_world, write_work_order

FLOOR = Rect(0, 0, 12000, 3000)
ZONES = [RobotZone("R1", 0, 4000), RobotZone("R2", 4000, 8000), RobotZone("R3", 8000, 12000)]
KEEP = [Rect(5000, 0, 6000, 1000, "pillar")]
SQ = ((0.0, 0.0), (3000.0, 0.0), (3000.0, 2000.0), (0.0, 2000.0))


def entries():
    marks = tuple(hull_markers_mm(SQ))
    return [OrderEntry("A", SQ, marks, Pose(1000.0, 500.0, 0.0)),
            OrderEntry("B", SQ, marks, Pose(9000.0, 0.0, 90.0), fixed=True),
            OrderEntry("C", SQ, marks, None, "its footprint is larger than the floor")]


def test_markers_follow_the_rule_largest_hull_triangle_inset_100_mm():
    # the rectangle's hull from (0, 0) counter-clockwise: (0,0), (3000,0), (3000,2000), (0,2000);
    # the first largest triangle is (0,0), (3000,0), (3000,2000); centroid (1500, 1000); each corner
    # moved 100 mm toward it along the diagonal (3000, 2000)/3605.55
    m = hull_markers_mm(SQ)
    d = 100.0 / (1500.0**2 + 1000.0**2) ** 0.5
    assert m[0] == pytest.approx((1500 * d, 1000 * d))
    assert m[1] == pytest.approx((3000 - 1500 * d, 1000 * d))
    assert m[2] == pytest.approx((3000 - 1500 * d, 2000 - 1000 * d))
    with pytest.raises(ValueError, match="line or a point"):
        hull_markers_mm([(0, 0), (1, 1), (2, 2)])


def test_table_and_csv_give_pose_and_markers_in_the_floor_frame():
    rows = table_rows(entries())
    assert rows[0][:4] == ["A", "1000", "500", "0.0"]
    assert rows[0][4].startswith("M1 (1083, 555); M2 (3917, 555); M3 (3917, 2445)")
    # B turned 90°: its {O} x along the floor's y; M1 at (83, 55) in {O} → (9000 - 55, 83)
    assert rows[1][:4] == ["B", "9000", "0", "90.0"] and rows[1][5] == "as the job places it"
    assert rows[1][4].startswith("M1 (8945, 83)")
    assert rows[2] == ["C", "", "", "", "", "does not fit: its footprint is larger than the floor"]
    table = list(csv.reader(csv_text(entries()).splitlines()))
    assert table[0][:4] == ["block", "x_mm", "y_mm", "rz_deg"]
    assert table[1][:6] == ["A", "1000.0", "500.0", "0.000", "1083.2", "555.5"]
    assert table[3][-1] == "does not fit: its footprint is larger than the floor"
    assert to_world([(1.0, 0.0)], Pose(0, 0, 90.0))[0] == pytest.approx((0.0, 1.0))


def test_work_order_pdf_png_csv_written_and_byte_identical_twice(tmp_path):
    a = write_work_order(tmp_path / "a", FLOOR, KEEP, ZONES, entries(), gantry_x_mm=(0.0, 12000.0), title="day 1")
    b = write_work_order(tmp_path / "b", FLOOR, KEEP, ZONES, entries(), gantry_x_mm=(0.0, 12000.0), title="day 1")
    assert [p.name for p in a] == ["work_order.pdf", "work_order.png", "work_order.csv"]
    for pa, pb in zip(a, b):
        assert pa.read_bytes() == pb.read_bytes(), pa.name
    pdf, png = a[0].read_bytes(), a[1].read_bytes()
    assert pdf.startswith(b"%PDF") and b"CreationDate" not in pdf
    assert png.startswith(b"\x89PNG")
    from PIL import Image

    with Image.open(a[1]) as im:  # A4 landscape at 120 dpi
        assert im.size == (1402, 992)  # 11.69 × 8.27 in × 120 dpi, truncated
    # another pose, other bytes
    moved = entries()
    moved[0] = OrderEntry("A", SQ, moved[0].markers_mm, Pose(1100.0, 500.0, 0.0))
    c = write_work_order(tmp_path / "c", FLOOR, KEEP, ZONES, moved, gantry_x_mm=(0.0, 12000.0), title="day 1")
    assert c[0].read_bytes() != pdf and c[2].read_bytes() != a[2].read_bytes()
