"""The playback clock: time → sample at 16 ms, play/pause/scrub/speed, the readout."""

from __future__ import annotations

import pytest

from olp_studio.clock import PlaybackClock, index_at


def test_index_at_is_the_sample_at_or_before_the_time():
    assert index_at(0.0, 100) == 0
    assert index_at(0.015, 100) == 0
    assert index_at(0.016, 100) == 1
    assert index_at(0.048, 100) == 3  # 0.048 / 0.016 = 2.9999999999999996 in floats
    assert index_at(1.0, 100) == 62  # 62.5 samples
    assert index_at(-1.0, 100) == 0
    assert index_at(99.0, 100) == 99
    assert index_at(5.0, 0) == 0


def test_duration_and_seek_clamp():
    c = PlaybackClock(101)
    assert c.duration_s == pytest.approx(1.6)
    assert c.seek(0.8) == 50
    assert c.seek(7.0) == 100 and c.t_s == pytest.approx(1.6)
    assert c.seek(-3.0) == 0
    assert c.seek_index(37) == 37 and c.t_s == pytest.approx(0.592)
    assert c.seek_index(1000) == 100
    with pytest.raises(ValueError):
        c.seek(float("nan"))


def test_play_ticks_at_speed_and_stops_at_the_end():
    c = PlaybackClock(101)
    assert c.tick(0.5) == 0  # paused: time stands
    c.play()
    assert c.playing
    assert c.tick(0.16) == 10
    c.set_speed(2.0)
    assert c.tick(0.16) == 30
    assert c.tick(10.0) == 100 and not c.playing  # stopped at the end
    c.play()  # from the end: starts again at 0
    assert c.t_s == 0.0 and c.playing


def test_loop_wraps():
    c = PlaybackClock(11, loop=True)  # 10 intervals: 0.16 s, period 0.176 s with the last sample shown once
    c.play()
    assert c.tick(0.176 + 0.032) == 2
    assert c.playing


def test_toggle_step_and_pause():
    c = PlaybackClock(50)
    assert c.toggle() is True
    assert c.toggle() is False
    c.seek_index(10)
    assert c.step(3) == 13 and not c.playing
    assert c.step(-20) == 0


def test_readout_names_time_sample_and_speed():
    c = PlaybackClock(2961)
    c.seek_index(63)
    assert c.readout() == "1.008 s / 47.360 s (sample 64 of 2961) ×1, paused"
    c.set_speed(10)
    c.play()
    assert c.readout() == "1.008 s / 47.360 s (sample 64 of 2961) ×10"


def test_bad_values_are_refused():
    with pytest.raises(ValueError):
        PlaybackClock(-1)
    with pytest.raises(ValueError):
        PlaybackClock(10, dt_s=0.0)
    c = PlaybackClock(10)
    with pytest.raises(ValueError):
        c.set_speed(0.0)
    with pytest.raises(ValueError):
        c.tick(-0.1)


def test_one_sample_does_not_play():
    c = PlaybackClock(1)
    c.play()
    assert not c.playing and c.index == 0 and c.duration_s == 0.0
