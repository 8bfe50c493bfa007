"""``olp robot fk|ik`` take negative values as a user types them (issue 13: ``olp robot fk
fanuc_m6ib -15.7,12.9,…`` failed with ``No such option: -1``), and the help shows how."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from olp_core.cli import build_app


def olp(*args):
    return CliRunner().invoke(build_app(), [str(a) for a in args])


def test_fk_takes_a_leading_negative_value_as_typed_and_as_after_double_dash():
    typed = olp("robot", "fk", "fanuc_m6ib", "-15.7,12.9,0,0,-90,0", "--json")
    assert typed.exit_code == 0, typed.output
    dashed = olp("robot", "fk", "fanuc_m6ib", "--json", "--", "-15.7,12.9,0,0,-90,0")
    assert dashed.exit_code == 0, dashed.output
    assert json.loads(typed.stdout) == json.loads(dashed.stdout)
    assert json.loads(typed.stdout)["flange"]["r"] == -15.7


def test_ik_takes_a_leading_negative_value_as_typed():
    res = olp("robot", "ik", "fanuc_m6ib", "-800,-200,300,-180,0,-15", "--json")
    assert res.exit_code == 0, res.output
    sols = json.loads(res.stdout)["solutions"]
    assert sols and all(abs(s["joints"][0] + 169.928) < 1e-3 for s in sols)


def test_a_word_in_place_of_the_values_is_still_a_one_line_error():
    res = olp("robot", "fk", "fanuc_m6ib", "-x")
    assert res.exit_code == 2
    assert res.stderr.strip() == ("error: joint values: '-x' is not a number (expected comma-separated numbers in "
                                  "ASCII digits)")


def test_the_help_shows_negative_values():
    for cmd in ("fk", "ik"):
        res = olp("robot", cmd, "--help")
        assert res.exit_code == 0
        assert f"Negative values as typed: olp robot {cmd} fanuc_m6ib -" in res.stdout


def test_values_that_are_not_ascii_digits_or_are_huge_are_refused():
    # found going further than issue 13: `١٥` was taken as 15, 1e308 gave a pose and a 300-digit warning
    res = olp("robot", "fk", "fanuc_m6ib", "١٥,0,0,0,0,0")
    assert res.exit_code == 2
    assert res.stderr.strip() == ("error: joint values: '١٥' is not a number (expected comma-separated numbers in "
                                  "ASCII digits)")
    res = olp("robot", "ik", "fanuc_m6ib", "800,0,300,1e308,0,0")
    assert res.exit_code == 2
    assert res.stderr.strip() == ("error: pose x,y,z,w,p,r: '1e308' is out of range: at most 10,000,000 (mm or "
                                  "degrees) in magnitude is accepted (docs/limits.md)")
    res = olp("robot", "fk", "fanuc_m6ib", "nan,0,0,0,0,0")
    assert res.exit_code == 2 and res.stderr.strip() == "error: joint values: 'nan' is not a finite number"
