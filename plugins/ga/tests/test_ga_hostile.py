"""``olp sequence`` on hostile CSV files and options: one line naming file, line and column,
exit code 2, never a traceback (through the real ``olp`` app, so the CLI's error policy applies)."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app


def olp(*args):
    return CliRunner().invoke(build_app(), [str(a) for a in args])


def one_error_line(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert "Traceback" not in res.output
    return lines[0]


@pytest.fixture
def points(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("x,y\n0,0\n1,0\n0,1\n")
    return f


@pytest.mark.parametrize("mode", ["default", "paper", "sa"])
def test_a_negative_seed_is_a_usage_error(points, mode):
    res = olp("sequence", points, "--mode", mode, "--seed", "-1")
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert "--seed" in res.output


@pytest.mark.parametrize("value", ["nan", "inf", "-1"])
def test_a_region_weight_that_is_not_finite_and_non_negative_is_refused(tmp_path, value):
    f = tmp_path / "r.csv"
    f.write_text("x,y,region\n0,0,1\n1,0,2\n0,1,1\n")
    res = olp("sequence", f, "--lambda", value)
    assert res.exit_code == 2
    assert "--lambda" in one_error_line(res)


def test_a_region_cell_that_is_not_finite_names_line_and_column(tmp_path):
    f = tmp_path / "r.csv"
    f.write_text("x,y,region\n0,0,1\n1,0,nan\n0,1,1\n")
    res = olp("sequence", f, "--lambda", "1")
    assert res.exit_code == 2
    assert f"{f}:3:3: expected a finite number in column 'region'" in one_error_line(res)


@pytest.mark.parametrize("opt, value", [("--vmax", "nan"), ("--vmax", "inf"), ("--amax", "1,nan,1,1,1,1")])
def test_joint_speeds_that_are_not_finite_are_refused(tmp_path, opt, value):
    f = tmp_path / "j.csv"
    f.write_text("j1,j2,j3,j4,j5,j6\n0,0,0,0,0,0\n10,10,10,10,10,10\n5,5,5,5,5,5\n")
    other = "--amax" if opt == "--vmax" else "--vmax"
    res = olp("sequence", f, "--metric", "time", opt, value, other, "100")
    assert res.exit_code == 2
    assert opt in one_error_line(res)


def test_a_repeated_column_name_is_refused(tmp_path):
    f = tmp_path / "d.csv"
    f.write_text("x,x,y\n0,0,0\n1,1,1\n")
    res = olp("sequence", f)
    assert res.exit_code == 2
    assert f"{f}:1:2: column 'x' appears twice" in one_error_line(res)


def test_non_utf8_bytes_name_line_and_column(tmp_path):
    f = tmp_path / "b.csv"
    f.write_bytes(b"x,y\n0,0\n1,2\xff\n")
    res = olp("sequence", f)
    assert res.exit_code == 2
    assert f"{f}:3:4:" in one_error_line(res)


def test_a_folder_is_not_a_csv(tmp_path):
    res = olp("sequence", tmp_path)
    assert res.exit_code == 2
    assert one_error_line(res).endswith(": is a folder, expected a CSV file")
