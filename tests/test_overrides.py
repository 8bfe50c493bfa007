"""Operator overrides (olp_core/overrides.py): the file, the edits' geometry, and ``olp run``
applying them after classify.

The runs use ``tests/fixtures/web_fillet``: a FANUC M-6iB (base 450 mm up) welding the two
fillets of a 12 mm web standing on a base plate (W-1 at x = 800 mm along +Y, torch from −x
at 45°; W-2 on the far side), verified plan, FANUC program.
"""

from __future__ import annotations

import json
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app
from olp_core.domain import GeometryClass, Seam, SeamSet, TeachingPoint
from olp_core.errors import UserInputError
from olp_core.geometry.rotations import matrix_from_rpy_deg
from olp_core.overrides import SeamEdit, apply_overrides, edited_seam, load_overrides, merged_edits, save_override
from olp_core.plan.torch_variants import TorchVariant, variant_from_description

FIXTURE = Path(__file__).parent / "fixtures" / "web_fillet"


def _seam(rpy=(180.0, 0.0, 0.0)) -> Seam:
    """A straight seam along +Y at x = 800 mm, torch straight down, approach 100 mm above."""
    tp = lambda role, p: TeachingPoint(role=role, position=p, rpy_deg=rpy)  # noqa: E731
    return Seam(id="W-1", joint="J-1", position="H", geometry_class=GeometryClass.HORIZONTAL_LINE,
                length_mm=300.0, thickness_mm=12.0, torch=(0.0, 0.0, -1.0),
                points=[tp("start", (800.0, -150.0, 0.0)), tp("end", (800.0, 150.0, 0.0))],
                approach=tp("approach", (800.0, -150.0, 100.0)), retreat=tp("retreat", (800.0, 150.0, 100.0)))


def _rx(a):
    c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


# --------------------------------------------------------------------------- the edits' geometry

def test_a_move_of_one_point_moves_it_and_its_approach_by_exactly_the_vector():
    s, touched = edited_seam(_seam(), SeamEdit(seam="W-1", point=0, dx_mm=1.5, dy_mm=-20.0, dz_mm=2.25))
    assert s.points[0].position == (801.5, -170.0, 2.25)
    assert s.approach.position == (801.5, -170.0, 102.25)
    assert s.points[1].position == (800.0, 150.0, 0.0) and s.retreat.position == (800.0, 150.0, 100.0)
    assert s.points[0].rpy_deg == (180.0, 0.0, 0.0)
    assert touched == [{"index": 0, "position_before": [800.0, -150.0, 0.0], "position": [801.5, -170.0, 2.25],
                        "rpy_before_deg": [180.0, 0.0, 0.0], "rpy_deg": [180.0, 0.0, 0.0]}]


def test_a_move_without_point_moves_the_whole_seam():
    s, touched = edited_seam(_seam(), SeamEdit(seam="W-1", dz_mm=-3.0))
    assert [p.position for p in s.points] == [(800.0, -150.0, -3.0), (800.0, 150.0, -3.0)]
    assert s.approach.position[2] == 97.0 and s.retreat.position[2] == 97.0 and len(touched) == 2


def test_work_angle_turns_the_torch_about_the_seams_forward_direction():
    # torch down (Rx(180)); forward = +Y; work +10: R' = Ry(10) · Rx(180), axis (−sin 10, 0, −cos 10)
    s, _ = edited_seam(_seam(), SeamEdit(seam="W-1", work_deg=10.0))
    want = _ry(10.0) @ _rx(180.0)
    for p in s.points:
        np.testing.assert_allclose(matrix_from_rpy_deg(*p.rpy_deg), want, atol=1e-12)
    np.testing.assert_allclose(matrix_from_rpy_deg(*s.points[0].rpy_deg)[:, 2],
                               [-math.sin(math.radians(10)), 0.0, -math.cos(math.radians(10))], atol=1e-12)
    # the approach keeps its 100 mm stand-off along the new torch axis
    np.testing.assert_allclose(s.approach.position, (800.0 + 100 * math.sin(math.radians(10)), -150.0,
                                                     100 * math.cos(math.radians(10))), atol=1e-9)


def test_travel_angle_tilts_the_torch_toward_the_forward_direction():
    # travel +10 toward +Y: the axis rotates about z × d = (0,0,−1) × (0,1,0) = (1,0,0) by +10
    s, _ = edited_seam(_seam(), SeamEdit(seam="W-1", point=1, travel_deg=10.0))
    want = _rx(10.0) @ _rx(180.0)
    np.testing.assert_allclose(matrix_from_rpy_deg(*s.points[1].rpy_deg), want, atol=1e-12)
    np.testing.assert_allclose(want[:, 2], [0.0, math.sin(math.radians(10)), -math.cos(math.radians(10))],
                               atol=1e-12)
    assert s.points[0].rpy_deg == (180.0, 0.0, 0.0)  # only point 1
    np.testing.assert_allclose(s.retreat.position, (800.0, 150.0 - 100 * math.sin(math.radians(10)),
                                                    100 * math.cos(math.radians(10))), atol=1e-9)


def test_roll_turns_about_the_torch_axis_and_a_combined_edit_is_travel_then_work_then_roll():
    s, _ = edited_seam(_seam(), SeamEdit(seam="W-1", point=0, roll_deg=30.0))
    np.testing.assert_allclose(matrix_from_rpy_deg(*s.points[0].rpy_deg), _rx(180.0) @ _rz(30.0), atol=1e-12)
    s, _ = edited_seam(_seam(), SeamEdit(seam="W-1", point=0, work_deg=-5.0, travel_deg=7.0, roll_deg=30.0))
    want = _ry(-5.0) @ _rx(7.0) @ _rx(180.0) @ _rz(30.0)
    np.testing.assert_allclose(matrix_from_rpy_deg(*s.points[0].rpy_deg), want, atol=1e-12)


def test_the_torch_edit_is_the_planners_variant_turn():
    from olp_core.plan.torch_variants import seam_with_variant

    edit = SeamEdit(seam="W-1", work_deg=7.5, travel_deg=-5.0, roll_deg=60.0)
    mine, _ = edited_seam(_seam((150.0, 20.0, 35.0)), edit)
    planner = seam_with_variant(_seam((150.0, 20.0, 35.0)), TorchVariant(60.0, 7.5, -5.0), False)
    for a, b in zip(mine.points, planner.points):
        np.testing.assert_allclose(matrix_from_rpy_deg(*a.rpy_deg), matrix_from_rpy_deg(*b.rpy_deg), atol=1e-5)


def test_a_point_in_joint_space_or_out_of_range_is_refused():
    s = _seam()
    with pytest.raises(ValueError, match="has 2 weld points .0 … 1.: no point 2"):
        edited_seam(s, SeamEdit(seam="W-1", point=2, dz_mm=1.0))
    j = s.model_copy(update={"points": [s.points[0].model_copy(update={"joints_deg": [0.0] * 6}), s.points[1]]})
    with pytest.raises(ValueError, match="point 0 is a robot configuration"):
        edited_seam(j, SeamEdit(seam="W-1", point=0, dz_mm=1.0))


def test_an_edit_of_a_seam_the_classifier_no_longer_makes_is_an_error_naming_it(tmp_path):
    f = tmp_path / "o.yaml"
    f.write_text("edits:\n  - {seam: W-1, dz_mm: 1.0}\n  - {seam: W-7, point: 0, dz_mm: 1.0}\n")
    ss = SeamSet(block="b", classifier="t", seams=[_seam()])
    with pytest.raises(UserInputError) as e:
        apply_overrides(ss, load_overrides(f))
    assert str(e.value) == (f"{f}:3: edits[1].seam: the classifier made no seam 'W-7' (the CAD file changed?): "
                            "expected one of W-1; remove or re-key the edit")


def test_variant_descriptions_read_back():
    for v in (TorchVariant(), TorchVariant(30.0, -7.5, 10.0, 300.0, 5.0, 10.0, 20.0), TorchVariant(travel_deg=-5.0)):
        assert variant_from_description(v.describe()) == v
    with pytest.raises(ValueError, match="not a torch attitude"):
        variant_from_description("sideways 3°")


# --------------------------------------------------------------------------- the file

@pytest.mark.parametrize("text, message", [
    ("edits:\n  - {seam: W-1, point: 0, dz: 1.0}\n", ":2: edits[0].dz: unknown key"),
    ("edits:\n  - seam: W-1\n    dz_mm: .nan\n", ":3:12: edits[0].dz_mm: expected a finite number, got '.nan'"),
    ("edits:\n  - {seam: W-1, point: -1, dz_mm: 1.0}\n", ":2: edits[0].point: Input should be greater than or "
                                                           "equal to 0"),
    ("edits:\n  - {seam: W-1, note: nothing}\n", ":2: edits[0]: the edit changes nothing: expected one of dx_mm, "
                                                  "dy_mm, dz_mm, work_deg, travel_deg, roll_deg not 0"),
    ("edits:\n  - {seam: W-1, dx_mm: 900}\n", ":2: edits[0].dx_mm: Input should be less than or equal to 500"),
    ("seams: {}\n", ":1: seams: unknown key"),
    ("- 1\n", ":1: expected a mapping with 'edits:' (a list of seam edits)"),
])
def test_a_bad_overrides_file_is_one_line_with_its_line(tmp_path, text, message):
    f = tmp_path / "o.yaml"
    f.write_text(text)
    with pytest.raises(UserInputError) as e:
        load_overrides(f)
    assert str(e.value) == f"{f}{message}"


def test_save_override_merges_by_seam_and_point_and_writes_atomically(tmp_path):
    f = tmp_path / "o.yaml"
    f.write_text("# a comment that is not kept\nedits:\n  - {seam: W-1, point: 0, dz_mm: -2.0, note: first}\n")
    save_override(f, "W-1", {"point": 0, "dz_mm": -0.5, "work_deg": 5.0, "note": "second"})
    save_override(f, "W-2", SeamEdit(seam="W-2", roll_deg=30.0))
    edits = load_overrides(f).edits
    assert [e.model_dump(exclude_defaults=True) for e in edits] == [
        {"seam": "W-1", "point": 0, "dz_mm": -2.5, "work_deg": 5.0, "note": "first; second"},
        {"seam": "W-2", "roll_deg": 30.0}]
    assert "a comment" not in f.read_text() and "comments are not kept" in f.read_text()
    save_override(f, "W-2", {"roll_deg": -30.0})  # back to nothing: the edit goes
    assert [e.seam for e in load_overrides(f).edits] == ["W-1"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.yaml"]  # no temporary left
    assert merged_edits([], SeamEdit(seam="W-3", dx_mm=1.0))[0].dx_mm == 1.0


# --------------------------------------------------------------------------- olp run

def _job(tmp_path: Path, overrides: str | None) -> Path:
    for f in FIXTURE.iterdir():
        shutil.copy(f, tmp_path / f.name)
    job = tmp_path / "web.yaml"
    if overrides is not None:
        job.write_text(job.read_text().replace("seed: 1\n", "seed: 1\noverrides: web.overrides.yaml\n"))
        (tmp_path / "web.overrides.yaml").write_text(overrides)
    return job


def _run(job: Path, out: Path):
    return CliRunner().invoke(build_app(), ["run", str(job), "--out", str(out), "--json"])


def _ls_positions(ls: Path) -> dict[int, tuple[float, float, float]]:
    """P[n] → (X, Y, Z) mm of a FANUC .LS program's Cartesian positions."""
    out = {}
    for n, x, y, z in re.findall(r"P\[(\d+)\]\{[^}]*?X =\s*(\S+)\s+mm,\s*Y =\s*(\S+)\s+mm,\s*Z =\s*(\S+)\s+mm",
                                 ls.read_text()):
        out[int(n)] = (float(x), float(y), float(z))
    return out


def _plan_points(out: Path) -> dict[str, tuple]:
    plan = json.loads((out / "artifacts" / "plan.json").read_text())
    return {p["name"]: tuple(p["position"]) for r in plan["robots"] for p in r["program"]["points"]}


@pytest.mark.parametrize("text, message", [
    ("edits:\n  - {seam: W-1, point: 0, dz: 1.0}\n", "web.overrides.yaml:2: edits[0].dz: unknown key"),
    ("edits:\n  - {seam: W-9, point: 0, dz_mm: 1.0}\n",
     "web.overrides.yaml:2: edits[0].seam: the classifier made no seam 'W-9' (the CAD file changed?): expected one "
     "of W-1, W-2; remove or re-key the edit"),
    ("edits:\n  - {seam: W-1, point: 3, dz_mm: 1.0}\n",
     "web.overrides.yaml:2: edits[0]: seam W-1 has 2 weld points (0 … 1): no point 3"),
])
def test_olp_run_with_a_bad_overrides_file_exits_2_with_one_line_and_no_output(tmp_path, text, message):
    job = _job(tmp_path, text)
    res = _run(job, tmp_path / "out")
    assert res.exit_code == 2, res.output
    assert res.stderr.splitlines() == [f"error: {tmp_path / message}"]
    assert res.stdout == "" and not (tmp_path / "out").exists() and not list(tmp_path.glob(".out.tmp-*"))


def test_olp_run_applies_the_overrides_and_a_saved_edit_round_trips(tmp_path):
    base = tmp_path / "base"
    base.mkdir()
    res = _run(_job(base, None), base / "out")
    assert res.exit_code == 0, res.output
    # an empty overrides file: programs byte-identical to a run without one
    empty = tmp_path / "empty"
    empty.mkdir()
    res = _run(_job(empty, "edits: []\n"), empty / "out")
    assert res.exit_code == 0, res.output
    assert (empty / "out/fanuc/WEB_R1.LS").read_bytes() == (base / "out/fanuc/WEB_R1.LS").read_bytes()
    assert json.loads((empty / "out/summary.json").read_text())["overrides"]["edits"] == 0
    # the operator re-checks W-1 with its start 20 mm further along the web (-Y) and saves it
    cli = CliRunner().invoke(build_app(), ["recheck", str(empty / "out"), "W-1", "--point", "0", "--dy-mm", "-20",
                                           "--dz-mm", "0.5", "--note", "longer web", "--save"])
    assert cli.exit_code == 0, cli.output
    assert f"saved into {empty / 'web.overrides.yaml'}" in cli.stdout
    assert load_overrides(empty / "web.overrides.yaml").edits == [
        SeamEdit(seam="W-1", point=0, dy_mm=-20.0, dz_mm=0.5, note="longer web")]
    # the next run applies it
    res = _run(empty / "web.yaml", empty / "out")
    assert res.exit_code == 0, res.output
    summary = json.loads((empty / "out/summary.json").read_text())
    assert summary["overrides"]["edits"] == 1 and summary["overrides"]["seams"] == 1
    assert summary["sections"]["operator_overrides"] == {"file": "web.overrides.yaml", "edits": 1, "seams": 1}
    record = json.loads((empty / "out/overrides.json").read_text())
    assert record["applied"][0]["points"][0]["position"] == [800.0, -170.0, 0.5]
    seams = json.loads((empty / "out/artifacts/classify.json").read_text())["seams"]
    assert seams[0]["points"][0]["position"] == [800.0, -170.0, 0.5]
    # in the plan and the FANUC program the weld start moved by exactly (0, -20, 0.5) mm, nothing else
    before, after = _plan_points(base / "out"), _plan_points(empty / "out")
    moved = {k: np.subtract(after[k], before[k]).round(9).tolist() for k in before if after[k] != before[k]}
    starts = [k for k, v in moved.items() if v == [0.0, -20.0, 0.5]]
    assert starts, moved
    p0, p1 = _ls_positions(base / "out/fanuc/WEB_R1.LS"), _ls_positions(empty / "out/fanuc/WEB_R1.LS")
    shifted = [n for n in p0 if np.allclose(np.subtract(p1[n], p0[n]), (0.0, -20.0, 0.5), atol=1e-9)]
    assert shifted, (p0, p1)
    w1 = (800.0, -150.0, -450.0)  # the base is 450 mm up: FANUC Z = world z − 450
    assert any(p0[n] == w1 and p1[n] == (800.0, -170.0, -449.5) for n in shifted)
