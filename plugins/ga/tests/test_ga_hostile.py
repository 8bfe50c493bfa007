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


# ------------------------------------------------------------------ issue 13
@pytest.mark.parametrize("cell, message", [
    ("1e308", "number '1e308' in column 'y' is out of range: at most 10,000,000 (mm or degrees) in magnitude"),
    ("99999999999999999999999", "number '99999999999999999999999' in column 'y' is out of range"),
    ("١٥", "expected a number in column 'y', found '١٥'"),
    ("１836", "expected a number in column 'y', found '１836'"),
    ("1_000", "expected a number in column 'y', found '1_000'"),
    ("nan", "expected a finite number in column 'y'"),
])
@pytest.mark.parametrize("mode", ["default", "paper"])
def test_numbers_that_are_not_ascii_or_overflow_are_refused_at_their_cell(tmp_path, cell, message, mode):
    # 1e308 was exit 1: "ValueError: 3 is not in list" (paper mode: "cannot convert float NaN to integer")
    f = tmp_path / "p.csv"
    f.write_text(f"x,y\n0,0\n1,{cell}\n0,1\n2,2\n", encoding="utf-8")
    res = olp("sequence", f, "--mode", mode)
    assert res.exit_code == 2
    err = one_error_line(res)
    assert err.startswith(f"error: {f}:3:2: ") and message in err, err


def test_more_rows_than_the_limit_are_refused(tmp_path, monkeypatch):
    import olp_ga.csvinput as csvinput

    monkeypatch.setattr(csvinput, "MAX_TASKS", 3)
    f = tmp_path / "p.csv"
    f.write_text("x,y\n0,0\n1,0\n0,1\n2,2\n")
    res = olp("sequence", f)
    assert res.exit_code == 2
    assert one_error_line(res) == (f"error: {f}:5: more than 3 rows: at most that many tasks are accepted "
                                   "(docs/limits.md)")


def test_a_fifo_is_not_read(tmp_path):
    import os

    fifo = tmp_path / "p.csv"
    os.mkfifo(fifo)
    res = olp("sequence", fifo)
    assert res.exit_code == 2
    assert one_error_line(res) == f"error: {fifo}: not a regular file (a FIFO (named pipe)): expected a CSV file"


def test_out_naming_a_file_is_refused_before_the_search(points, tmp_path):
    afile = tmp_path / "afile.txt"
    afile.write_text("keep me")
    res = olp("sequence", points, "--out", afile)  # was exit 1, FileExistsError, after the search
    assert res.exit_code == 2
    assert one_error_line(res) == f"error: {afile}: --out: is a file, expected a folder (for convergence.png)"
    assert afile.read_text() == "keep me"
    res = olp("sequence", points, "--out", afile / "sub")
    assert res.exit_code == 2
    assert one_error_line(res) == f"error: {afile / 'sub'}: --out: {afile} is a file, so the folder cannot be created"


def test_out_in_a_folder_the_system_refuses_is_one_line(points, tmp_path, monkeypatch):
    res = olp("sequence", points, "--out", "/sys/olp-out")  # sysfs refuses new folders, even to root
    assert res.exit_code == 2
    assert one_error_line(res).startswith("error: /sys/olp-out: --out: ")
    import os
    from pathlib import Path

    def refuse(self, *a, **k):  # a read-only folder (root passes os.access, so refuse at mkdir)
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(Path, "mkdir", refuse)
    monkeypatch.setattr(os, "access", lambda *a, **k: True)
    out = tmp_path / "ro" / "conv"
    res = olp("sequence", points, "--out", out)  # was exit 1, PermissionError
    assert res.exit_code == 2
    assert one_error_line(res) == f"error: {out}: --out: cannot write convergence.png: Permission denied"


def test_a_full_disk_leaves_no_half_written_picture(points, tmp_path, monkeypatch):
    # found after issue 13: --out on a full disk left an empty convergence.png (and its folder)
    from pathlib import Path

    import olp_ga.pictures

    def full(path, *a, **k):
        Path(path).write_bytes(b"")  # savefig opens the file, then the disk is full
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(olp_ga.pictures, "convergence_png", full)
    out = tmp_path / "conv"
    res = olp("sequence", points, "--out", out)
    assert res.exit_code == 2
    assert one_error_line(res) == f"error: {out}: --out: cannot write convergence.png: No space left on device"
    assert not out.exists()
    out.mkdir()
    (out / "mine.txt").write_text("kept")
    assert olp("sequence", points, "--out", out).exit_code == 2
    assert sorted(q.name for q in out.iterdir()) == ["mine.txt"]  # a folder the user made stays


def random_points(tmp_path, n: int, seed: int = 5):
    import numpy as np

    p = np.random.default_rng(seed).uniform(0, 10_000, (n, 2))
    f = tmp_path / f"p{n}.csv"
    f.write_text("x,y\n" + "\n".join(f"{a:.3f},{b:.3f}" for a, b in p) + "\n")
    return f


@pytest.mark.parametrize("mode", ["default", "paper", "sa"])
def test_a_time_limit_returns_the_best_order_found_by_then(tmp_path, mode):
    import json
    import time

    f = random_points(tmp_path, 400)
    t0 = time.perf_counter()
    res = olp("sequence", f, "--mode", mode, "--time-limit", "0.3", "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert sorted(out["order"]) == list(range(400))
    assert out["stopped_by_time_limit"] is True
    assert out["seconds"] < 5 and time.perf_counter() - t0 < 30
    text = olp("sequence", f, "--mode", mode, "--time-limit", "0.3")
    assert "(stopped at the time limit of 0.3 s: the best order found by then)" in " ".join(text.stdout.split())


def test_without_a_time_limit_the_order_is_the_same_as_with_a_limit_never_reached(tmp_path):
    import json

    f = random_points(tmp_path, 40)
    plain = json.loads(olp("sequence", f, "--seed", "4", "--json").stdout)
    limited = json.loads(olp("sequence", f, "--seed", "4", "--json", "--time-limit", "3600").stdout)
    assert limited.pop("stopped_by_time_limit") is False
    assert "stopped_by_time_limit" not in plain
    plain.pop("seconds"), limited.pop("seconds")
    assert plain == limited


@pytest.mark.parametrize("metric", ["euclidean", "l1"])
def test_joint_speeds_with_a_metric_that_does_not_use_them_are_refused(points, metric):
    # found after issue 13: `olp sequence pts.csv --vmax 1,2` ran and ignored --vmax
    res = olp("sequence", points, "--metric", metric, "--vmax", "100")
    assert res.exit_code == 2
    assert one_error_line(res) == f"error: --vmax and --amax are for --metric time; metric {metric} does not use them"


@pytest.mark.parametrize("value", ["0", "-1", "nan"])
def test_a_time_limit_that_is_not_positive_is_a_usage_error(points, value):
    res = olp("sequence", points, "--time-limit", value)
    assert res.exit_code == 2 and "--time-limit" in res.output and "Traceback" not in res.output


@pytest.mark.parametrize("args, message", [
    (("--lambda", "1e308"), "error: --lambda 1e+308: expected a finite weight from 0 to 1e+06"),
    (("--metric", "time", "--vmax", "1e-300", "--amax", "100"),
     "error: --vmax: expected values from 0.001 to 1e+06 (docs/limits.md), got '1e-300'"),
    (("--metric", "time", "--vmax", "100", "--amax", "1e308"),
     "error: --amax: expected values from 0.001 to 1e+06 (docs/limits.md), got '1e308'"),
    (("--metric", "time", "--vmax", "١٥", "--amax", "100"),
     "error: --vmax: expected numbers (ASCII digits) separated by commas, got '١٥'"),
])
def test_options_whose_costs_would_overflow_are_refused(tmp_path, args, message):
    # found going further than issue 13: --lambda 1e308 was exit 1 ("ValueError: 4 is not in list") after
    # NumPy overflow warnings; --vmax 1e308 gave every move a time of 0 s
    f = tmp_path / "r.csv"
    f.write_text("j1,j2,region\n0,0,1\n10000000,10000000,2\n5,5,3\n9,9,1\n")
    res = olp("sequence", f, *args)
    assert res.exit_code == 2
    assert one_error_line(res) == message
