"""Names from CAD files become file names; nothing escapes the output folder."""

from __future__ import annotations

import pytest

from olp_core.context import StageContext
from olp_core.domain import Cell, RobotMount
from olp_core.errors import UserInputError
from olp_core.naming import safe_filename, safe_join


@pytest.mark.parametrize("name, expected", [
    ("FR65-74sl", "FR65-74sl"),
    ("../../x", "x"),
    ("/etc/passwd", "etc_passwd"),
    ("a/../../b", "a_b"),
    ("..", "unnamed"),
    ("", "unnamed"),
    ("CON", "_CON"),
    ("Blöck 7", "Block_7"),
    ("x" * 100, "x" * 64),
    ("B" * 80 + "_R1", "B" * 61 + "_R1"),  # the robot suffix survives the cut
    ("B" * 80 + "_R2", "B" * 61 + "_R2"),
    ("B" * 80 + "_" + "s" * 30, ("B" * 80 + "_" + "s" * 30)[:64]),  # a long last part is cut as usual
])
def test_safe_filename(name, expected):
    assert safe_filename(name) == expected


def test_safe_join_rejects_escapes(tmp_path):
    assert safe_join(tmp_path, "a", "b.txt") == tmp_path / "a" / "b.txt"
    for bad in ("../x", "/abs", "a/../../x", "a\\..\\x"):
        with pytest.raises(UserInputError, match="would leave the output folder"):
            safe_join(tmp_path, bad)


def test_output_path_of_a_cad_block_name_stays_inside(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    ctx = StageContext(cell=Cell(robots=[RobotMount(name="R1", model="m")]), out_dir=out)
    p = ctx.output_path("programs", safe_filename("../../x") + ".pgm")
    p.write_text("ok")
    assert p.resolve().is_relative_to(out.resolve())
    assert not (tmp_path / "x.pgm").exists()
    with pytest.raises(UserInputError):
        ctx.output_path("../../x.pgm")
