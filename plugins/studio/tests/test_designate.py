"""Point designation without a browser: the click ray -> pixel mapping of the image plane, the
session's order and labels, and the file through olp_csm's own reader and the csm-rig job
(the designated order is the report's "user" order, beside the GA's)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from olp_studio.designate import DesignationSession, ImagePlane

REPO = Path(__file__).resolve().parents[3]


def _ray_to(plane: ImagePlane, u: float, v: float, origin) -> tuple[np.ndarray, np.ndarray]:
    p = plane.point_from_pixel(u, v)
    d = p - np.asarray(origin, float)
    return np.asarray(origin, float), d / np.linalg.norm(d)


def test_identity_plane_maps_corners_and_centre_by_hand():
    plane = ImagePlane(width_px=640, height_px=480, render_width=2.0)
    assert plane.render_height == pytest.approx(1.5)
    # image x along +x, image y along +y, centred on the origin: (0, 0) px is (-1, -0.75, 0)
    assert plane.point_from_pixel(0, 0) == pytest.approx([-1.0, -0.75, 0.0])
    assert plane.point_from_pixel(640, 480) == pytest.approx([1.0, 0.75, 0.0])
    assert plane.point_from_pixel(320, 240) == pytest.approx([0.0, 0.0, 0.0])
    # a ray straight down the local +z axis through (0.5, -0.375, -1): pixel (480, 120)
    assert plane.pixel_from_ray((0.5, -0.375, -1.0), (0, 0, 1)) == pytest.approx((480.0, 120.0))


def test_rotated_plane_round_trips_every_pixel_from_an_oblique_camera():
    half = math.radians(35.0) / 2.0
    wxyz = (math.cos(half), math.sin(half) * 0.6, math.sin(half) * 0.0, math.sin(half) * 0.8)
    plane = ImagePlane(width_px=1280, height_px=1024, render_width=0.8, position=(0.3, -1.2, 2.0), wxyz=wxyz)
    cam = plane.viewing_camera()["position"]
    eye = np.asarray(cam) + np.array([0.05, -0.02, 0.03])  # a little off the square-on view
    rng = np.random.default_rng(7)
    for u, v in rng.uniform([0, 0], [1280, 1024], size=(50, 2)):
        got = plane.pixel_from_ray(*_ray_to(plane, u, v, eye))
        assert got == pytest.approx((u, v), abs=1e-6)


def test_rays_that_miss_the_picture_give_none():
    plane = ImagePlane(width_px=100, height_px=50, render_width=1.0)
    assert plane.pixel_from_ray((0, 0, -1), (1, 0, 0)) is None  # parallel to the plane
    assert plane.pixel_from_ray((0, 0, -1), (0, 0, -1)) is None  # pointing away
    assert plane.pixel_from_ray((0.6, 0, -1), (0, 0, 1)) is None  # beside the picture (x > 0.5)
    assert plane.pixel_from_ray((0.49, 0.24, -1), (0, 0, 1)) == pytest.approx((99.0, 49.0))


def test_viewing_camera_looks_at_the_centre_with_image_up_on_screen_up():
    plane = ImagePlane(width_px=400, height_px=300, render_width=1.0)
    cam = plane.viewing_camera(fov_deg=50.0, fill=0.9)
    # square on from local -z; the picture's height (0.75) is 90 % of the view's
    dist = 0.75 / 2 / 0.9 / math.tan(math.radians(25.0))
    assert cam["position"] == pytest.approx((0.0, 0.0, -dist))
    assert cam["look_at"] == pytest.approx((0.0, 0.0, 0.0))
    assert cam["up"] == pytest.approx((0.0, -1.0, 0.0))  # image row 0 (local -y) at the top
    o = np.asarray(cam["position"])
    assert plane.pixel_from_ray(o, -o / np.linalg.norm(o)) == pytest.approx((200.0, 150.0))


def test_session_labels_order_undo_and_refusals(tmp_path):
    s = DesignationSession(width_px=200, height_px=100, camera=2)
    assert s.add("target", 10, 20).label == "1"
    assert s.add("target", 30, 40, label="7").label == "7"
    assert s.add("target", 50, 60).label == "8"  # one more than the largest number
    with pytest.raises(ValueError, match="already designated"):
        s.add("target", 1, 1, label="7")
    with pytest.raises(ValueError, match="off the 200 x 100 px image"):
        s.add("target", 201, 1)
    with pytest.raises(ValueError, match="comma"):
        s.add("target", 1, 1, label="a,b")
    assert s.problem() == "the polygon needs at least 3 vertices, it has 0"
    out = tmp_path / "clicks.csv"
    with pytest.raises(ValueError, match="polygon"):
        s.save(out)
    assert not out.exists()
    for uv in ((0, 0), (200, 0), (200, 100), (5, 5)):
        s.add("polygon", *uv)
    assert s.undo().label == "4"
    assert [c.label for c in s.polygon()] == ["1", "2", "3"]
    assert s.problem() is None
    s.save(out)
    text = out.read_text(encoding="utf-8")
    assert text.splitlines()[1:] == [
        "kind,label,camera,u_px,v_px",
        "polygon,1,2,0.000,0.000", "polygon,2,2,200.000,0.000", "polygon,3,2,200.000,100.000",
        "target,1,2,10.000,20.000", "target,7,2,30.000,40.000", "target,8,2,50.000,60.000"]


def test_file_round_trips_through_the_csm_reader(tmp_path):
    clicks = pytest.importorskip("olp_csm.clicks")
    s = DesignationSession(width_px=1280, height_px=1024, camera=3, rig_note="seed=2 surface=plane cameras=3")
    order = [("12", 640.25, 511.5), ("3", 100.125, 900.0), ("40", 1279.0, 0.5)]
    for lab, u, v in order:
        s.add("target", u, v, label=lab)
    for uv in ((50, 50), (1200, 60), (1100, 1000), (80, 990)):
        s.add("polygon", *uv)
    des = clicks.read_designation(s.save(tmp_path / "c.csv"), n_cameras=3)
    assert des.labels == ["12", "3", "40"]  # click order, the reader's (and the report's user) order
    assert des.cameras == [2, 2, 2] and des.polygon_camera == 2
    assert des.clicks_px == [(640.25, 511.5), (100.125, 900.0), (1279.0, 0.5)]
    assert des.polygon_px == [(50, 50), (1200, 60), (1100, 1000), (80, 990)]
    assert des.rig == {"seed": "2", "surface": "plane", "cameras": "3"}


def test_designated_order_is_the_csm_reports_user_order(tmp_path):
    """Clicks on the simulated rig's camera 1 (its own dot centres, in an order the operator
    chose) -> the csm-rig job: the report's user order is the click order; the GA's beside it."""
    pytest.importorskip("olp_csm")
    from olp_core.jobs import load_job
    from olp_core.plugins import load_plugins
    from olp_core.runner import run_job
    from olp_csm.rig import RigSpec, build_rig

    rig = build_rig(RigSpec(seed=2, surface="plane", cameras=3, noise_px=0.3))
    labels, uv, seen = rig.dot_clicks(0)
    pick = ["27", "5", "64", "13", "42"]
    s = DesignationSession(width_px=int(rig.cameras[0].size_px[0]), height_px=int(rig.cameras[0].size_px[1]),
                           camera=1, rig_note="seed=2 surface=plane cameras=3")
    for lab in pick:
        i = list(labels).index(lab)
        assert seen[i]
        s.add("target", float(uv[i][0]), float(uv[i][1]), label=lab)
    w, h = s.width_px, s.height_px
    for u, v in ((4, 4), (w - 4, 4), (w - 4, h - 4), (4, h - 4)):  # the operator's region: all the picture
        s.add("polygon", u, v)
    s.save(tmp_path / "dots.csv")
    job = (REPO / "jobs" / "csm130.yaml").read_text(encoding="utf-8").replace("../data/csm/dots130_cam1.csv",
                                                                               "dots.csv")
    (tmp_path / "job.yaml").write_text(job, encoding="utf-8")
    run_job(load_job(tmp_path / "job.yaml"), load_plugins(), out=tmp_path / "out")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text(encoding="utf-8"))
    csm = summary["sections"]["csm_positioning"]
    assert csm["targets_positioned"] == 5
    assert csm["user_order"]["labels"] == pick
    assert csm["user_order"]["l1_deg"] > 0.0
