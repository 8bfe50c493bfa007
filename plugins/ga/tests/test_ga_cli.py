"""``olp sequence`` through typer's CliRunner on a root app of our own."""

import json
from importlib import resources

import typer
from typer.testing import CliRunner

from olp_ga.cli import add_commands

TABLE2 = str(resources.files("olp_ga") / "data" / "seed2_table2.csv")


def app():
    a = typer.Typer()

    @a.callback()
    def main():
        pass

    add_commands(a)
    return a


def test_json_table2_l1_certified():
    res = CliRunner().invoke(app(), ["sequence", TABLE2, "--metric", "l1", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert set(out) == {"order", "cost", "metric", "optimal", "seconds"}
    assert sorted(out["order"]) == list(range(21))
    assert abs(out["cost"] - 154.645) < 1e-6 and out["optimal"] is True and out["metric"] == "l1"


def test_points_closed_with_start_and_report(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("x,y\n0,0\n1,0\n2,0\n10,0\n")
    res = CliRunner().invoke(app(), ["sequence", str(f), "--closed", "--start", "3", "--json"])
    out = json.loads(res.stdout)
    assert out["order"][0] == 3 and abs(out["cost"] - 20.0) < 1e-9
    res = CliRunner().invoke(app(), ["sequence", str(f), "--mode", "paper", "--seed", "1"])
    assert res.exit_code == 0 and "order (row indices)" in res.stdout and "cost" in res.stdout


def test_bad_csv_one_line_exit_2(tmp_path):
    f = tmp_path / "bad.csv"
    f.write_text("x,y\n1,2\n3,abc\n")
    res = CliRunner().invoke(app(), ["sequence", str(f)])
    assert res.exit_code == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and f"{f}:3:2:" in lines[0]
    res = CliRunner().invoke(app(), ["sequence", str(f), "--metric", "nope"])
    assert res.exit_code == 2 and "--metric" in res.stderr


def test_time_metric_needs_speeds(tmp_path):
    res = CliRunner().invoke(app(), ["sequence", TABLE2, "--metric", "time"])
    assert res.exit_code == 2 and "--vmax" in res.stderr
    res = CliRunner().invoke(app(), ["sequence", TABLE2, "--metric", "time", "--vmax", "100", "--amax", "300",
                                     "--json"])
    assert res.exit_code == 0 and json.loads(res.stdout)["optimal"] is True
