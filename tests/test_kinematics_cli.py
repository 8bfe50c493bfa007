"""`olp robots`, `olp robot fk` and `olp robot ik` through typer."""

from __future__ import annotations

import json

import pytest
import typer
from typer.testing import CliRunner

from olp_core.commands.robots import add_commands


@pytest.fixture(scope="module")
def app() -> typer.Typer:
    a = typer.Typer()

    @a.callback()
    def main() -> None:  # a group, as the real CLI is
        """test app"""

    add_commands(a)
    return a


def _run(app, *args):
    return CliRunner().invoke(app, list(args))


def test_robots_lists_the_bundled_models(app):
    res = _run(app, "robots", "--json")
    assert res.exit_code == 0
    rows = {r["name"]: r for r in json.loads(res.stdout)}
    assert rows["fanuc_m6ib"]["plugin"] == "fanuc" and rows["fanuc_m6ib"]["dof"] == 6
    assert rows["dsme_gantry_robot"]["plugin"] == "dsme_controller" and rows["dsme_gantry_robot"]["dof"] == 10


def test_fk_json_at_zero(app):
    res = _run(app, "robot", "fk", "fanuc_m6ib", "0,0,0,0,0,0", "--json")
    assert res.exit_code == 0
    out = json.loads(res.stdout)
    assert set(out) >= {"flange", "tcp"}
    assert (out["flange"]["x"], out["flange"]["y"], out["flange"]["z"]) == (865.0, 0.0, 700.0)
    assert out["flange"]["p"] == -90.0


def test_ik_lists_solutions_that_fk_back(app):
    res = _run(app, "robot", "ik", "fanuc_m6ib", "900,100,200,180,0,30", "--json")
    assert res.exit_code == 0
    sols = json.loads(res.stdout)["solutions"]
    assert len(sols) >= 2
    for s in sols[:3]:
        fk = json.loads(_run(app, "robot", "fk", "fanuc_m6ib", ",".join(map(str, s["joints"])), "--json").stdout)
        assert fk["tcp"]["x"] == pytest.approx(900, abs=1e-3) and fk["tcp"]["r"] == pytest.approx(30, abs=1e-3)


def test_ik_says_why_there_is_no_solution(app):
    res = _run(app, "robot", "ik", "fanuc_m6ib", "3000,0,0,180,0,0")
    assert res.exit_code == 2  # a pose nobody can reach is bad input, not an internal failure (exit 1)
    assert "out_of_reach" in res.stderr and res.stderr.count("\n") == 1


@pytest.mark.parametrize("args, message", [
    (("robot", "fk", "fanuc_m6ib", "1,2,x"), "'x' is not a number"),
    (("robot", "fk", "fanuc_m6ib", "1,2,3"), "has 6 joints"),
    (("robot", "fk", "no_such_robot", "1,2,3"), "no robot model named 'no_such_robot'"),
    (("robot", "ik", "fanuc_m6ib", "1,2,3"), "expected 6 comma-separated numbers"),
    (("robot", "ik", "dsme_gantry_robot", "1,2,3,4,5,6"), "needs a cell"),
])
def test_bad_input_is_one_line_and_exit_2(app, args, message):
    res = _run(app, *args)
    assert res.exit_code == 2
    err = res.stderr if hasattr(res, "stderr") else res.output
    assert message in err and err.count("\n") == 1
