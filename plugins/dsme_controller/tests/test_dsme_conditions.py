"""The welding-condition database: CSV → SQLite, lookup rule, errors."""

from __future__ import annotations

import sqlite3

import pytest

from olp_core.errors import UserInputError
from olp_dsme_controller.conditions import condition_rows_from_csv, create_condition_database

HEADER = ("position,leg_mm,thickness_min_mm,thickness_max_mm,passes,current_a,voltage_v,speed_mm_s,"
          "wire_feed_m_min,weave_mm\n")


@pytest.fixture
def db(tmp_path):
    d = create_condition_database(tmp_path / "c.sqlite")
    yield d
    d.close()


def test_bundled_table_values_are_realistic(db):
    assert db.count() == 16
    con = sqlite3.connect(db._con.execute("PRAGMA database_list").fetchone()[2])
    rows = con.execute("SELECT current_a, voltage_v, speed_mm_s, leg_mm FROM welding_condition "
                       "WHERE position IN ('H', 'F')").fetchall()
    assert all(220 <= a <= 300 and 26 <= v <= 32 and 4 <= s <= 9 and 5 <= leg <= 8 for a, v, s, leg in rows)
    # schema has the lookup index
    idx = con.execute("SELECT name FROM sqlite_master WHERE type='index' AND tbl_name='welding_condition'").fetchall()
    assert ("welding_condition_key",) in idx
    con.close()


def test_lookup_exact_leg(db):
    m = db.lookup("h", 6.0, 15.5, seam_id="W-1")
    c = m.conditions
    assert (c.current_a, c.voltage_v, c.speed_mm_s, c.wire_feed_m_min, c.weave_mm) == (265.0, 28.5, 6.5, 11.5, 0.0)
    assert m.key == "H/6/15.5" and m.passes == 1


def test_lookup_rounds_leg_up_and_takes_leg_from_thickness(db):
    # 6.2 mm asked: the next leg in the table, 7 mm, on the 14-20 mm band
    assert db.lookup("H", 6.2, 15.5, seam_id="W-1").conditions.current_a == 285.0
    # no leg: 0.4 x 15.5 = 6.2 mm -> the same row
    m = db.lookup("H", None, 15.5, seam_id="W-1")
    assert m.conditions.current_a == 285.0 and m.key == "H/6.2/15.5"
    # no leg on 12 mm: 4.8 -> 5 mm leg; 12 is a band boundary (6-12 and 12-20): the band above wins
    assert db.lookup("H", None, 12.0, seam_id="W-2").conditions.current_a == 250.0


def test_vertical_rows_weave(db):
    c = db.lookup("V", 6.0, 15.5, seam_id="W-9").conditions
    assert (c.current_a, c.speed_mm_s, c.weave_mm) == (230.0, 4.5, 5.0)


def test_missing_condition_names_seam_and_key(db):
    with pytest.raises(UserInputError) as e:
        db.lookup("OH", 6.0, 15.5, seam_id="W-7")
    assert "seam W-7" in str(e.value) and "position=OH leg>=6 mm thickness=15.5 mm" in str(e.value)
    with pytest.raises(UserInputError) as e:
        db.lookup("H", None, 30.0, seam_id="W-8")
    assert "seam W-8" in str(e.value) and "leg 12 mm = 0.4 x thickness" in str(e.value)


@pytest.mark.parametrize(
    ("body", "line", "fragment"),
    [
        ("H,6,8,12,1,255,28.0,fast,11.0,0\n", 2, "field 8 (speed_mm_s): expected a number, found 'fast'"),
        ("H,6,8,12,1,255,28.0,7.0,11.0,0\nH,6,8,12,1,255,28.0,7.0,11.0,0\n", 3, "repeats the key of line 2"),
        ("H,6,12,8,1,255,28.0,7.0,11.0,0\n", 2, "thickness_max_mm 8.0 < thickness_min_mm 12.0"),
        ("H,6,8,12,1,255,28.0\n", 2, "expected 10 fields, found 7"),
        ("H,6,8,12,0,255,28.0,7.0,11.0,0\n", 2, "field 5 (passes): 0 must be positive"),
        ("H,-6,8,12,1,255,28.0,7.0,11.0,0\n", 2, "field 2 (leg_mm)"),
    ],
)
def test_bad_csv_rows_name_the_line(tmp_path, body, line, fragment):
    p = tmp_path / "bad.csv"
    p.write_text(HEADER + body)
    with pytest.raises(UserInputError) as e:
        condition_rows_from_csv(p)
    assert e.value.line == line and fragment in e.value.message and e.value.path == str(p)


def test_bad_header(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("position,leg_mm,current_a\nH,6,250\n")
    with pytest.raises(UserInputError) as e:
        condition_rows_from_csv(p)
    assert e.value.line == 1 and "thickness_min_mm" in e.value.message


def test_user_csv_replaces_bundled(tmp_path):
    p = tmp_path / "mine.csv"
    p.write_text(HEADER + "H,6,10,20,2,275,29.0,5.5,,3\n")
    with create_condition_database(tmp_path / "x.sqlite", p) as d:
        m = d.lookup("H", 5.0, 14.0, seam_id="W-1")
        assert (m.conditions.current_a, m.passes, m.conditions.wire_feed_m_min, m.conditions.weave_mm) == \
            (275.0, 2, None, 3.0)
        assert d.source == "mine.csv"
