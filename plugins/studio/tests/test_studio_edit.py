"""Edit and re-verify: a teaching point moved or its torch turned, the seam re-checked as the
planner verifies it, the edit saved into the job's overrides and applied by the next run."""

from __future__ import annotations

import json

import pytest

from olp_core.errors import UserInputError


@pytest.fixture
def web(web_run, tmp_path):
    """A fresh copy of the web run and its job (saving edits changes the overrides file)."""
    import shutil

    folder = tmp_path / "web"
    shutil.copytree(web_run.parent, folder)
    from olp_studio.state import StudioState

    return StudioState.load(folder / "out", folder / "web.yaml")


def _point(state, key):
    from olp_studio.points import teaching_points

    return next(p for p in teaching_points(state) if p.key == key)


def test_seam_edit_of_a_weld_point_and_what_it_refuses(web):
    from olp_studio.edit import seam_edit

    start = _point(web, "W-1/start")
    assert start.index == 0 and _point(web, "W-1/end").index == 1
    assert seam_edit(start, {"dz_mm": -2.0, "dx_mm": 0.0}, note="bracket lower") == {
        "seam": "W-1", "point": 0, "dz_mm": -2.0, "note": "bracket lower"}
    assert seam_edit(start, {"work_deg": 5.0}, whole_seam=True) == {"seam": "W-1", "work_deg": 5.0}
    with pytest.raises(UserInputError, match="follows its seam's start"):
        seam_edit(_point(web, "W-1/approach"), {"dz_mm": 1.0})
    with pytest.raises(UserInputError, match="changes nothing"):
        seam_edit(start, {"dz_mm": 0.0})
    with pytest.raises(UserInputError, match="W-1/start"):
        seam_edit(start, {"dz_mm": 900.0})  # beyond the ±500 mm an override may move


def test_preview_moves_the_point_and_carries_the_approach(web):
    from olp_studio.edit import SeamEditor, seam_edit

    seam = SeamEditor(web).preview(seam_edit(_point(web, "W-1/start"), {"dz_mm": 2.0}))
    before = web.seams.by_id()["W-1"]
    assert seam.points[0].position[2] == pytest.approx(before.points[0].position[2] + 2.0)
    assert seam.approach.position[2] == pytest.approx(before.approach.position[2] + 2.0)
    assert seam.points[1].position == before.points[1].position


def test_recheck_ok_and_not_ok_and_save_only_when_ok(web):
    from olp_studio.edit import SeamEditor, seam_edit

    ed = SeamEditor(web)
    start = _point(web, "W-1/start")
    bad = seam_edit(start, {"dx_mm": 5.0})  # 5 mm into the web
    r = ed.recheck(bad)
    assert not r.ok and any("plate WEB" in line for line in r.lines)
    with pytest.raises(UserInputError, match="re-check this edit first"):
        ed.save(bad)
    good = seam_edit(start, {"dz_mm": 2.0}, note="studio test")
    with pytest.raises(UserInputError, match="re-check this edit first"):
        ed.save(good)  # the last re-check was of another edit
    r = ed.recheck(good)
    assert r.ok, r.lines
    path = ed.save(good)
    assert path == web.job_file.parent / "web.overrides.yaml"
    import yaml

    assert yaml.safe_load(path.read_text())["edits"] == [{"seam": "W-1", "point": 0, "dz_mm": 2.0,
                                                          "note": "studio test"}]


def test_a_saved_edit_survives_the_next_run(web, plugins):
    from olp_core.jobs import load_job
    from olp_core.runner import run_job

    from olp_studio.edit import SeamEditor, seam_edit

    ed = SeamEditor(web)
    edit = seam_edit(_point(web, "W-1/start"), {"dz_mm": 2.0})
    assert ed.recheck(edit).ok
    ed.save(edit)
    z0 = web.seams.by_id()["W-1"].points[0].position[2]
    out = web.outdir.parent / "out2"
    assert run_job(load_job(web.job_file), plugins, out=out).exit_code == 0
    seams = {s["id"]: s for s in json.loads((out / "artifacts" / "classify.json").read_text())["seams"]}
    assert seams["W-1"]["points"][0]["position"][2] == pytest.approx(z0 + 2.0)


def test_the_edit_tab_drives_the_same_flow(web, free_port):
    from olp_studio.app import StudioApp

    app = StudioApp(web, port=free_port)
    try:
        i = next(i for i, p in enumerate(app.points) if p.key == "W-1/start")
        app.edit_recheck()
        assert app.edit_result.content.startswith("**not done**: select a teaching point")
        app.select_point(i)
        assert app.edit_target.content == "**editing**: W-1/start (weld point 0 of W-1)"
        app.edit_inputs["dz_mm"].value = 2.0
        app.edit_preview()
        assert app.preview_node is not None
        app.edit_recheck()
        assert app.edit_result.content.startswith("**re-check**: ok")
        app.edit_save()
        assert app.edit_result.content.startswith(f"**saved** to {web.job_file.parent / 'web.overrides.yaml'}")
    finally:
        app.stop()
