"""The viser wiring without a browser: the scene and GUI a StudioApp builds, its callbacks
driven through the handles, and the standalone HTML replay."""

from __future__ import annotations

import time
import urllib.request

import numpy as np
import pytest


@pytest.fixture
def app(spot21_state, free_port):
    from olp_studio.app import StudioApp

    a = StudioApp(spot21_state, port=free_port)
    yield a
    a.stop()


def test_serves_the_client_on_localhost(app):
    assert app.url.startswith("http://127.0.0.1:")
    with urllib.request.urlopen(app.url, timeout=10) as r:
        page = r.read()
    assert r.status == 200 and b"<html" in page.lower()


def test_clicking_a_point_fills_the_panel(app):
    i = next(i for i, p in enumerate(app.points) if p.name == "start")
    p = app.points[i]

    class Click:
        instance_index = i

    app._on_point_click(Click())
    assert app.selected_point is p
    assert f"**seam**: {p.seam}" in app.point_panel.content
    assert "**reachable**: yes" in app.point_panel.content


def test_pose_the_robot_at_a_point_puts_its_tcp_there(app):
    assert app.pose_at_point() is False  # nothing selected
    i = next(i for i, p in enumerate(app.points) if p.name == "start")
    p = app.select_point(i)
    assert app.pose_at_point() is True
    np.testing.assert_allclose(app.joggers["R1"].tcp_world()[:3, 3], p.position_mm, atol=1e-6)
    assert not app.clock.playing


def test_go_to_the_seam_of_a_point_scrubs_to_its_first_sample(app):
    assert app.go_to_seam() is None
    i = next(i for i, p in enumerate(app.points) if p.name == "start")
    p = app.select_point(i)
    k = app.go_to_seam()
    r = app.state.robots[0]
    assert k is not None and r.activity_at(k) == f"at {p.seam}" and r.activity_at(k - 1) != f"at {p.seam}"
    assert app.clock.index == k and not app.clock.playing
    np.testing.assert_allclose(app.joggers["R1"].q, r.controller_at(k))


def test_scrub_shows_the_sample_and_the_joggers_start_there(app):
    r = app.state.robots[0]
    app.time_slider.value = 1.008  # the slider's callback runs on viser's thread pool
    deadline = time.time() + 10
    while app.clock.index != 63 and time.time() < deadline:
        time.sleep(0.02)
    assert app.clock.index == 63
    deadline = time.time() + 10
    while not np.allclose(app.joggers["R1"].q, r.controller_at(63)) and time.time() < deadline:
        time.sleep(0.02)
    np.testing.assert_allclose(app.joggers["R1"].q, r.controller_at(63))
    assert "sample 64 of" in app.readout.content


def test_play_advances_in_true_time_and_pause_stops(app):
    app._on_play()
    time.sleep(0.8)
    app._on_play()
    t = app.clock.t_s
    assert 0.3 < t < 1.6  # 0.8 s of wall time at ×1 (a slow machine shows fewer frames, never more time)
    assert app.frames_shown >= 3 and app.play_button.label == "Play"
    time.sleep(0.2)
    assert app.clock.t_s == t


def test_joint_and_coordinate_jog_through_the_gui(app):
    jg = app.joggers["R1"]
    q0 = jg.q.copy()
    app._joint_jog("R1", 0, 1.0)  # one press of "joint_1 +" at step 1 deg
    assert jg.q[0] == pytest.approx(q0[0] + 1.0)
    assert app.joint_sliders["R1"][0].value == pytest.approx(q0[0] + 1.0)
    t0 = jg.tcp_world()
    app.jog_frame.value = "tool"
    app._cartesian_jog(2, 1.0)  # "Z+" in the tool frame, 1 mm
    np.testing.assert_allclose(jg.tcp_world()[:3, 3] - t0[:3, 3], t0[:3, 2], atol=1e-6)
    assert "**R1** ok" in app.jog_readout.content and "**TCP in tool**" in app.jog_readout.content


def test_gizmo_drag_moves_the_tcp(app):
    app.gizmo_on.value = True
    app._place_gizmo()
    jg = app.joggers["R1"]
    t0 = jg.tcp_world()
    app.gizmo.position = app.gizmo.position + np.array([0.0, 0.0, 0.005])  # 5 mm up, as a drag would
    app._on_gizmo()
    np.testing.assert_allclose(jg.tcp_world()[:3, 3] - t0[:3, 3], [0.0, 0.0, 5.0], atol=1e-6)


def test_export_is_one_offline_html_file(spot21_state):
    from olp_studio.app import export_html

    html, frames = export_html(spot21_state, max_frames=50)
    assert frames == 51  # every 60th of 2961 samples, and the last
    assert "window.__VISER_EMBED_DATA__=" in html
    assert '<script src="http' not in html and '<link href="http' not in html
    assert len(html) > 500_000
