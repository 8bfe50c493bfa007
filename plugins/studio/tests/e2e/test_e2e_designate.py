"""The designation screen in the browser: clicks on two coloured dots of known pixel position
come back as those pixels (the click-ray mapping, measured on the screen, not assumed), a
polygon, Save from the browser, and the file read by olp_csm's reader in click order."""

from __future__ import annotations

import numpy as np
import pytest

from olp_studio.designate import DesignationSession
from olp_studio.designate_app import build_designate_screen

pytestmark = pytest.mark.e2e

W, H = 400, 300
RED_UV = (295.0, 75.0)  # the centres of the 10 x 10 px dots, pixels (x right, y down)
BLUE_UV = (65.0, 225.0)


def _image() -> np.ndarray:
    img = np.full((H, W, 3), 128, np.uint8)
    img[70:80, 290:300] = (255, 0, 0)
    img[220:230, 60:70] = (0, 0, 255)
    return img


def _centroid(shot: np.ndarray, channel: int, box) -> tuple[float, float]:
    """Screen centre (CSS px, pixel centres at +0.5) of the pixels where ``channel`` dominates,
    inside ``box`` = (x0, y0, x1, y1): the picture's extent on the screen."""
    x0, y0, x1, y1 = box
    a = shot[y0:y1, x0:x1].astype(int)
    others = [c for c in range(3) if c != channel]
    m = (a[..., channel] - a[..., others[0]] > 60) & (a[..., channel] - a[..., others[1]] > 60)
    ys, xs = np.nonzero(m)
    assert len(xs) > 20, f"dot of channel {channel} not found on the screen"
    return x0 + xs.mean() + 0.5, y0 + ys.mean() + 0.5


def test_clicks_on_the_image_are_its_pixels_and_save_writes_the_csm_file(server, ui, wait, tmp_path):
    clicks = pytest.importorskip("olp_csm.clicks")
    session = DesignationSession(width_px=W, height_px=H, camera=2, rig_note="seed=2 surface=plane cameras=3")
    out = tmp_path / "clicks.csv"
    screen = build_designate_screen(server, _image(), session, out)
    page = ui.page
    ui.open(server, "/designate/image")
    ui.settle(1500)
    shot = ui.shot()
    # the picture on the screen: pixels that are neither the white page nor the GUI panel
    grey = (np.abs(shot.astype(int) - shot[360, 400].astype(int)).sum(axis=2) < 12)
    xs = np.nonzero(grey[400:600].any(axis=0))[0]  # rows below the GUI panel
    ys = np.nonzero(grey[:, 300:900].any(axis=1))[0]  # columns left of it
    box = (int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1)
    scale = (box[3] - box[1]) / H  # screen px per image px (the view fits the picture's height)
    assert scale > 1.5 and (box[2] - box[0]) / W == pytest.approx(scale, rel=0.01)
    left = (box[0], box[1], 920, box[3])  # the dots' part of the picture, clear of the (blue-buttoned) panel
    red, blue = _centroid(shot, 0, left), _centroid(shot, 2, left)
    page.mouse.click(*red)
    wait(lambda: len(session.targets()) == 1, "the first click")
    page.mouse.click(*blue)
    wait(lambda: len(session.targets()) == 2, "the second click")
    got = [(c.u_px, c.v_px) for c in session.targets()]
    assert got[0] == pytest.approx(RED_UV, abs=1.0)  # within an image pixel of the dot's centre
    assert got[1] == pytest.approx(BLUE_UV, abs=1.0)
    ui.wait_text("2 targets, 0 polygon vertices")
    screen.mode.value = "polygon"
    for k, (fu, fv) in enumerate(((0.1, 0.1), (0.65, 0.12), (0.85, 0.9), (0.12, 0.88))):
        page.mouse.click(box[0] + fu * (box[2] - box[0]), box[1] + fv * (box[3] - box[1]))
        wait(lambda k=k: len(session.polygon()) == k + 1, f"polygon vertex {k + 1} ({session.clicks})")
    page.get_by_role("button", name="Save").click()
    wait(out.exists, "the saved file")
    ui.wait_text("saved 2 targets, 4 polygon vertices")
    des = clicks.read_designation(out, n_cameras=3)
    assert des.labels == ["1", "2"] and des.cameras == [1, 1]
    assert des.clicks_px[0] == pytest.approx(RED_UV, abs=1.0)
    assert des.polygon_px[0] == pytest.approx((0.1 * W, 0.1 * H), abs=2.0)
    assert ui.blocked == [], f"non-local requests: {ui.blocked}"
