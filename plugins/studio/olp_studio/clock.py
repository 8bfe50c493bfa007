"""The studio's playback clock: time (s) of the executed trace → sample index at 16 ms.

Pure: it never reads a wall clock itself. The viser wiring calls :meth:`PlaybackClock.tick`
with the wall-clock seconds elapsed since its last call; tests call it with exact numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

SAMPLE_S = 0.016
"""The trace's sampling period, s (the core's ``olp_core.motion.trajectory.SAMPLE_S``)."""

SPEEDS = (0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 100.0)
"""The playback speeds the studio offers (× real time)."""


@dataclass
class PlaybackClock:
    """Play, pause, scrub and speed over ``samples`` samples every ``dt_s`` s.

    ``t_s`` is the playback time in [0, duration_s]; :attr:`index` the sample shown at it
    (the last sample at or before ``t_s``, so a scrub to a sample's time shows that sample).
    Playing past the end stops at the end (``loop`` False) or wraps to 0 (``loop`` True).
    """

    samples: int
    dt_s: float = SAMPLE_S
    t_s: float = 0.0
    speed: float = 1.0
    playing: bool = False
    loop: bool = False

    def __post_init__(self) -> None:
        if self.samples < 0:
            raise ValueError(f"samples must be >= 0, not {self.samples}")
        if not (self.dt_s > 0 and math.isfinite(self.dt_s)):
            raise ValueError(f"dt_s must be a positive number of seconds, not {self.dt_s}")
        self.set_speed(self.speed)
        self.seek(self.t_s)

    # ------------------------------------------------------------------ readouts
    @property
    def duration_s(self) -> float:
        """Time of the last sample, s (0 for 0 or 1 samples)."""
        return max(0, self.samples - 1) * self.dt_s

    @property
    def index(self) -> int:
        """The sample shown at ``t_s`` (0 … samples-1; 0 when there are none)."""
        return index_at(self.t_s, self.samples, self.dt_s)

    def readout(self) -> str:
        """``12.345 s / 61.200 s (sample 772 of 3826) ×1``: the cycle-time readout."""
        speed = f"{self.speed:g}"
        return (f"{self.t_s:.3f} s / {self.duration_s:.3f} s (sample {self.index + 1 if self.samples else 0} "
                f"of {self.samples}) ×{speed}{'' if self.playing else ', paused'}")

    # ------------------------------------------------------------------ controls
    def play(self) -> None:
        """Start playing; at the end, play starts again from 0."""
        if self.samples and self.t_s >= self.duration_s:
            self.t_s = 0.0
        self.playing = self.samples > 1

    def pause(self) -> None:
        self.playing = False

    def toggle(self) -> bool:
        """Play when paused, pause when playing; returns whether it plays now."""
        if self.playing:
            self.pause()
        else:
            self.play()
        return self.playing

    def seek(self, t_s: float) -> int:
        """Scrub to ``t_s`` (clamped into [0, duration_s]); returns the sample index."""
        if not math.isfinite(t_s):
            raise ValueError(f"time must be a finite number of seconds, not {t_s}")
        self.t_s = min(max(float(t_s), 0.0), self.duration_s)
        return self.index

    def seek_index(self, k: int) -> int:
        """Scrub to sample ``k`` (clamped); returns it."""
        k = min(max(int(k), 0), max(self.samples - 1, 0))
        self.t_s = k * self.dt_s
        return k

    def step(self, samples: int = 1) -> int:
        """Pause and move by ``samples`` samples (negative: back); returns the index."""
        self.pause()
        return self.seek_index(self.index + samples)

    def set_speed(self, speed: float) -> None:
        if not (speed > 0 and math.isfinite(speed)):
            raise ValueError(f"speed must be a positive factor of real time, not {speed}")
        self.speed = float(speed)

    def tick(self, wall_dt_s: float) -> int:
        """Advance by ``wall_dt_s`` wall-clock seconds × speed when playing; returns the index."""
        if wall_dt_s < 0 or not math.isfinite(wall_dt_s):
            raise ValueError(f"elapsed time must be >= 0 s, not {wall_dt_s}")
        if not self.playing:
            return self.index
        t = self.t_s + wall_dt_s * self.speed
        if t >= self.duration_s:
            if self.loop and self.duration_s > 0:
                t = math.fmod(t, self.duration_s + self.dt_s)
            else:
                t = self.duration_s
                self.playing = False
        self.t_s = t
        return self.index


def index_at(t_s: float, samples: int, dt_s: float = SAMPLE_S) -> int:
    """The sample shown at time ``t_s``: ``floor(t / dt)`` clamped into [0, samples-1].

    A tolerance of 1e-9 of a sample absorbs binary rounding (``0.048 / 0.016`` is
    2.9999999999999996 in floats, but 0.048 s is sample 3's time)."""
    if samples <= 0:
        return 0
    k = math.floor(t_s / dt_s + 1e-9)
    return min(max(k, 0), samples - 1)
