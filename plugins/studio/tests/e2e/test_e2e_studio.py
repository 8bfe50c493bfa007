"""The studio of a small finished run (spot21 with the kinematic check: 1 FANUC M-6iB, 21 spots,
63 teaching points, 2961 samples) in headless chromium: click a teaching point and read its
panel; hold a joint's jog button and read the TCP move by the amount computed by hand; scrub
the trace and read the readout; screenshots against the software renderer's baselines.
Every test also asserts that the page made no request off the machine."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

pytestmark = pytest.mark.e2e

CENTRE = (640, 360)  # the viewport's centre: where the camera's look-at point is drawn


@pytest.fixture
def studio(spot21_state, free_port):
    from olp_studio.app import StudioApp

    app = StudioApp(spot21_state, host="127.0.0.1", port=free_port)
    yield app
    app.stop()


def overview_camera(app) -> None:
    """The fixed camera of the screenshots: the teaching points' centre from the front right."""
    c = np.array([p.position_mm for p in app.points]).mean(axis=0) / 1000.0
    app.server.initial_camera.look_at = tuple(c)
    app.server.initial_camera.position = tuple(c + np.array([1.2, -1.6, 1.0]))
    app.server.initial_camera.up = (0.0, 0.0, 1.0)


def _floats(pattern: str, text: str) -> list[float]:
    m = re.search(pattern, text)
    assert m, f"{pattern!r} not in the page: {text[:1500]}"
    return [float(g) for g in m.groups()]


def test_click_a_teaching_point_and_read_its_panel(studio, ui, wait):
    from olp_core.simulate import pose_of_point

    i = len(studio.points) // 2
    p = studio.points[i]

    class _P:
        position, rpy_deg = p.position_mm, p.rpy_deg

    t = pose_of_point(_P())
    # look along the point's y axis at a spot 40 mm out on its x axis: that arm of its axes is
    # under the screen's centre, clear of its neighbours (which sit along its z, the torch axis)
    aim = (t[:3, 3] + 40.0 * t[:3, 0]) / 1000.0
    studio.server.initial_camera.look_at = tuple(aim)
    studio.server.initial_camera.position = tuple(aim - 0.35 * t[:3, 1])
    studio.server.initial_camera.up = tuple(t[:3, 2])
    ui.open(studio.server, "/points")
    ui.settle(1500)
    ui.page.mouse.click(*CENTRE)
    wait(lambda: studio.selected_point is not None, "the teaching point's click")
    assert studio.selected_point.key == p.key
    ui.page.get_by_role("tab", name="Teaching point").click()
    ui.wait_text(f"seam: {p.seam}")
    text = ui.text()
    assert f"point: {p.name} ({p.role})" in text
    j1 = f"{p.joint_names[0]} {p.joints[0]:.2f} {p.joint_units[0]}"
    assert j1 in text, f"{j1!r} not in the panel: {text}"
    x, y, z = p.position_mm
    assert f"x {x:.1f} mm, y {y:.1f} mm, z {z:.1f} mm" in text
    assert ui.blocked == [], f"non-local requests: {ui.blocked}"


def test_hold_a_joint_jog_button_and_read_the_tcp_move(studio, ui, spot21_state):
    overview_camera(studio)
    ui.open(studio.server, "/points")
    ui.page.get_by_role("tab", name="Jog").click()
    jg = studio.joggers["R1"]
    name = jg.names[0]
    ui.wait_text("TCP in world")
    pose = r"TCP in world: x (-?[\d.]+) mm, y (-?[\d.]+) mm, z (-?[\d.]+) mm"
    joint = rf"{name} (-?[\d.]+) deg"
    before, q0 = _floats(pose, ui.text()), _floats(joint, ui.text())[0]
    button = ui.page.get_by_role("button", name=f"{name} +", exact=True)
    button.hover()
    ui.page.mouse.down()
    ui.page.wait_for_timeout(400)
    ui.page.mouse.up()
    ui.page.wait_for_function(f"() => !document.body.innerText.includes('{name} {q0:.2f} deg')")
    ui.settle(1000)  # a held button repeats at 10 Hz: let the last repeat arrive
    after, q1 = _floats(pose, ui.text()), _floats(joint, ui.text())[0]
    steps = q1 - q0  # the jog step is 1 deg a press or repeat
    assert steps >= 0.99 and abs(steps - round(steps)) < 0.011, f"{name} moved {steps} deg, not whole 1 deg steps"
    # by hand: joint 1 turns the arm about the vertical through the robot's base (0, 0) mm, so
    # the TCP turns by the same angle about that line at constant height
    base = spot21_state.robots[0].root_world_mm[:3, 3]
    a = math.radians(steps)
    dx, dy = before[0] - base[0], before[1] - base[1]
    want = (base[0] + dx * math.cos(a) - dy * math.sin(a), base[1] + dx * math.sin(a) + dy * math.cos(a), before[2])
    assert after == pytest.approx(want, abs=0.3), f"TCP {before} -> {after} mm after {steps:g} deg, expected {want}"
    assert math.dist(before, after) > 10.0  # it did move (radius ~1.4 m: ~24 mm a degree)
    assert ui.blocked == [], f"non-local requests: {ui.blocked}"


def test_scrub_the_trace_and_read_the_readout(studio, ui, spot21_state):
    ui.open(studio.server, "/points")
    ui.wait_text("sample 1 of 2961")
    box = ui.gui_input("time (s)")
    box.fill("23.68")
    box.press("Enter")
    ui.wait_text("23.680 s / 47.360 s (sample 1481 of 2961)")  # 23.68 s / 16 ms = sample index 1480
    cycle = spot21_state.robots[0].cycle_time_s
    assert f"cycle time: R1 {cycle:.2f} s" in ui.text()
    assert studio.clock.index == 1480
    # drag on the track: a quarter of the way along
    track = ui.page.locator(".mantine-Slider-root").first.bounding_box()
    ui.page.mouse.click(track["x"] + 0.25 * track["width"], track["y"] + track["height"] / 2)
    ui.page.wait_for_function("() => !document.body.innerText.includes('23.680 s / 47.360 s')")
    ui.settle(800)
    t, k = _floats(r"time: (\d+\.\d+) s / 47\.360 s \(sample (\d+) of 2961\)", ui.text())
    assert t == pytest.approx(0.25 * 47.36, abs=47.36 * 6 / track["width"])  # a few track pixels
    assert k == round(t / 0.016) + 1
    assert ui.blocked == [], f"non-local requests: {ui.blocked}"


def test_screenshots_match_the_software_renderer_baselines(studio, ui):
    overview_camera(studio)
    ui.open(studio.server, "/points")
    ui.settle(2500)
    ui.compare("spot21_scene")
    studio.select_point(len(studio.points) // 2)
    ui.page.get_by_role("tab", name="Teaching point").click()
    ui.wait_text("seam:")
    ui.settle(1200)
    ui.compare("spot21_point_panel")
    studio.time_slider.value = 23.68  # time driven from Python, playback paused
    ui.page.get_by_role("tab", name="Playback").click()
    ui.wait_text("sample 1481 of 2961")
    ui.settle(2000)
    ui.compare("spot21_mid_trace")
    assert ui.blocked == [], f"non-local requests: {ui.blocked}"
