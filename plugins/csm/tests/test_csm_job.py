"""The ``csm-rig`` reader in jobs: jobs/csm130.yaml through the CLI (the 130 dots → GA →
FANUC program → checks), byte-identical programs for the same rig seed, the designation
file's errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.errors import CadFileError

REPO = Path(__file__).resolve().parents[3]
JOB = REPO / "jobs" / "csm130.yaml"
DOTS = REPO / "data" / "csm" / "dots130_cam1.csv"


def small_job(folder: Path, rig_seed: int = 2, keep: int = 12, extra_rows: tuple[str, ...] = ()) -> Path:
    """jobs/csm130.yaml on the first ``keep`` dots (and ``extra_rows``), in ``folder``."""
    lines = DOTS.read_text(encoding="utf-8").splitlines()
    head = [ln for ln in lines if not ln.startswith("target,")]
    targets = [ln for ln in lines if ln.startswith("target,")][:keep]
    (folder / "dots.csv").write_text("\n".join(head + targets + list(extra_rows)) + "\n", encoding="utf-8")
    job = JOB.read_text(encoding="utf-8").replace("../data/csm/dots130_cam1.csv", "dots.csv")
    job = job.replace("rig_seed: 2", f"rig_seed: {rig_seed}")
    p = folder / "job.yaml"
    p.write_text(job, encoding="utf-8")
    return p


@pytest.mark.slow
def test_csm130_through_the_cli(plugins, tmp_path):
    from olp_core.cli import build_app

    out = tmp_path / "out"
    res = CliRunner().invoke(build_app(lambda: plugins), ["run", str(JOB), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "Camera-space manipulation" in res.output
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    csm = summary["sections"]["csm_positioning"]
    assert csm["targets_designated"] == 130 and csm["targets_positioned"] == 130
    assert csm["error_mm"]["mean"] <= 0.5
    assert len(csm["targets"]) == 130 and all(t["error_mm"] is not None for t in csm["targets"])
    programs = list((out / "fanuc").glob("*.LS"))
    assert len(programs) == 1
    assert programs[0].read_text(encoding="ascii").count("SPOT[") == 130
    assert sorted(p.name for p in (out / "read" / "images").iterdir()) == ["camera1.png", "camera2.png",
                                                                          "camera3.png"]


def test_same_rig_seed_same_program_bytes(plugins, tmp_path):
    from olp_core.jobs import load_job
    from olp_core.runner import run_job

    def program(folder: Path, seed: int) -> tuple[bytes, dict]:
        folder.mkdir()
        r = run_job(load_job(small_job(folder, seed)), plugins, out=folder / "out")
        ls = list((folder / "out" / "fanuc").glob("*.LS"))
        return ls[0].read_bytes(), r.summary["sections"]["csm_positioning"]

    a, sa = program(tmp_path / "a", 2)
    b, _ = program(tmp_path / "b", 2)
    assert a == b
    assert sa["targets_positioned"] == 12 and sa["error_mm"]["max"] < 1.5
    # another rig seed is another rig: its clicks (made on seed 2) are refused, not misused
    from olp_core.errors import OlpError

    (tmp_path / "c").mkdir()
    with pytest.raises(OlpError, match="seed=2, the job's rig has seed=3"):
        run_job(load_job(small_job(tmp_path / "c", 3)), plugins, out=tmp_path / "c" / "out")


def test_left_out_targets_are_reported_not_dropped(plugins, tmp_path):
    from olp_core.jobs import load_job
    from olp_core.runner import run_job

    job = small_job(tmp_path, keep=3, extra_rows=("target,corner,1,2.000,2.000",))
    r = run_job(load_job(job), plugins, out=tmp_path / "out")
    sec = {s.key: s for s in r.sections}
    assert "target corner: left out: outside the operator's polygon" in sec["csm_left_out"].lines
    assert sec["csm_positioning"].data["targets_positioned"] == 3
    rows = (tmp_path / "out" / "read" / "csm_targets.csv").read_text(encoding="utf-8").splitlines()
    assert rows[-1].startswith('corner,left_out,"outside the operator\'s polygon"')


@pytest.mark.parametrize("text, line, message", [
    ("kind,label,cam,u_px,v_px\n", 1, "expected the header"),
    ("kind,label,camera,u_px,v_px\ntarget,1,4,10,10\n", 2, "camera must be a number 1..3"),
    ("kind,label,camera,u_px,v_px\ntarget,1,1,ten,10\n", 2, "u_px must be a pixel coordinate"),
    ("kind,label,camera,u_px,v_px\ntarget,1,1,1,1\ntarget,1,1,2,2\n", 3, "appears twice"),
    ("kind,label,camera,u_px,v_px\npolygon,1,1,0,0\npolygon,2,2,5,5\n", 3, "polygon vertex on camera 2"),
    ("kind,label,camera,u_px,v_px\nspot,1,1,0,0\n", 2, "kind must be"),
])
def test_designation_file_errors_name_the_line(tmp_path, text, line, message):
    from olp_csm.clicks import read_designation

    p = tmp_path / "d.csv"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(CadFileError, match=message) as exc:
        read_designation(p, 3)
    assert exc.value.line == line


def test_designation_needs_a_polygon(tmp_path):
    from olp_csm.clicks import read_designation

    p = tmp_path / "d.csv"
    p.write_text("kind,label,camera,u_px,v_px\ntarget,1,1,5,5\n", encoding="utf-8")
    with pytest.raises(CadFileError, match="at least 3 vertices"):
        read_designation(p, 3)


def test_the_bundled_designation_is_the_rigs(tmp_path):
    from olp_csm.clicks import dot_designation_text
    from olp_csm.rig import RigSpec, build_rig

    assert dot_designation_text(build_rig(RigSpec(seed=2)), 0) == DOTS.read_text(encoding="utf-8")


def test_olp_csm_designate_writes_the_bundled_file_and_images(plugins, tmp_path):
    from PIL import Image

    from olp_core.cli import build_app

    out = tmp_path / "d.csv"
    res = CliRunner().invoke(build_app(lambda: plugins),
                             ["csm", "designate", str(out), "--images", str(tmp_path / "img")])
    assert res.exit_code == 0, res.output
    assert out.read_bytes() == DOTS.read_bytes()
    first = (tmp_path / "img" / "camera1.png").read_bytes()
    img = Image.open(tmp_path / "img" / "camera1.png").convert("RGB")
    assert img.size == (640, 480)
    import numpy as np

    a = np.asarray(img, dtype=int)
    assert ((a[..., 0] > 200) & (a[..., 1] < 80)).sum() > 300  # laser spots drawn red
    assert (a.max(axis=2) < 20).sum() > 130  # the dots
    res = CliRunner().invoke(build_app(lambda: plugins),
                             ["csm", "designate", str(tmp_path / "e.csv"), "--images", str(tmp_path / "img")])
    assert (tmp_path / "img" / "camera1.png").read_bytes() == first  # same rig, same bytes
    bad = CliRunner().invoke(build_app(lambda: plugins), ["csm", "designate", str(tmp_path / "f.csv"),
                                                          "--camera", "4"])
    assert bad.exit_code == 2 and "--camera must be 1..3" in bad.output


def test_report_sections_name_every_left_out_target_and_count_the_spots():
    from olp_csm.summary import LIST_AT_MOST, report_sections

    stats = {"n": 2, "mean": 0.3, "std": 0.1, "max": 0.4}
    data = {
        "rig": {"seed": 2, "surface": "plane", "cameras": 2, "noise_px": 0.3, "base_error_mm": 2.0,
                "base_error_deg": 0.2, "droop_deg": 0.0},
        "targets_designated": 3, "targets_positioned": 2,
        "left_out": [{"label": "9", "reason": "out of the arm's reach: no inverse-kinematics solution"}],
        "error_mm": stats, "axis_error_deg": stats, "camera_error_px": stats, "eq3_residual_px": stats,
        "nominal_model_error_mm": stats, "global_view_rms_px": [9.5, 8.25], "tool_samples": 192,
        "spots": {"total": 588, "unseen": 10, "one_camera": [f"A1-1-{i}" for i in range(1, 16)],
                  "outside_polygon": 30, "kept": 400},
        "user_order": {"labels": ["1", "2"], "l1_deg": 12.5, "l2_deg": 8.25},
        "targets": [{"label": "1", "error_mm": 0.2}, {"label": "2", "error_mm": 0.4}],
    }
    main, left = report_sections(data)
    cells = dict((r[0], r[1]) for r in main.table.rows)
    assert cells["targets positioned"] == "2 of 3"
    assert cells["positioning error mean / std / max (mm)"] == "0.300 / 0.100 / 0.400"
    assert cells["user order (designation), joint travel l1 / l2 (deg)"] == "12.500 / 8.250"
    assert cells["largest errors (mm)"] == "2: 0.400, 1: 0.200"
    assert left.lines[0] == "target 9: left out: out of the arm's reach: no inverse-kinematics solution"
    assert left.lines[1].startswith("15 laser spot(s) seen by one camera only, not located (eq. 2 needs two): A1-1-1")
    assert left.lines[1].endswith(f"and {15 - LIST_AT_MOST} more")
