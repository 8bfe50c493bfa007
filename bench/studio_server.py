"""The studio's server side on finished runs, no browser (not a test): seconds to load a run
and build its scene, milliseconds to pose every robot at one sample (what playback sends per
frame, and a full update with TCP frames, sliders and joggers), the samples playback draws per
second of wall time with no client connected, and the standalone replay's size and seconds.

The browser side (time to first frame, frame rate on the software renderer) is measured by the
studio's end-to-end bench.

Usage: python bench/studio_server.py OUTDIR [OUTDIR ...] [--play-s S] [--frames N]
       e.g. olp run jobs/fr65.yaml --out out/fr65; python bench/studio_server.py out/fr65
"""

from __future__ import annotations

import socket
import sys
import time


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bench(out_dir: str, play_s: float, frames: int) -> list[str]:
    from olp_studio.app import StudioApp, export_html
    from olp_studio.state import StudioState

    t0 = time.perf_counter()
    state = StudioState.load(out_dir)
    load_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    app = StudioApp(state, port=_port())
    scene_s = time.perf_counter() - t0
    try:
        ks = [int(state.samples * i / 50) for i in range(50)]
        t0 = time.perf_counter()
        for k in ks:
            with app.server.atomic():
                app.show_sample(k, full=False)
        frame_ms = (time.perf_counter() - t0) * 1000 / len(ks)
        t0 = time.perf_counter()
        for k in ks:
            app.show_sample(k)
        full_ms = (time.perf_counter() - t0) * 1000 / len(ks)
        app.clock.seek(0.0)
        n0 = app.frames_shown
        app._on_play()
        time.sleep(play_s)
        app._on_play()
        fps = (app.frames_shown - n0) / play_s
        points = len(app.points)
    finally:
        app.stop()
    t0 = time.perf_counter()
    html, n = export_html(state, max_frames=frames)
    export_s = time.perf_counter() - t0
    return [out_dir, f"{len(state.robots)}", f"{state.samples:,}", f"{points}", f"{load_s:.2f}", f"{scene_s:.2f}",
            f"{frame_ms:.1f}", f"{full_ms:.1f}", f"{fps:.1f}", f"{n}", f"{len(html.encode()) / 1e6:.2f}",
            f"{export_s:.1f}"]


def main(argv: list[str]) -> None:
    play_s, frames, dirs = 5.0, 2000, []
    it = iter(argv)
    for a in it:
        if a == "--play-s":
            play_s = float(next(it))
        elif a == "--frames":
            frames = int(next(it))
        else:
            dirs.append(a)
    if not dirs:
        sys.exit(__doc__)
    head = ["run", "robots", "samples", "points", "load s", "scene s", "frame ms", "full ms", "frames/s played",
            "replay frames", "replay MB", "replay s"]
    rows = [bench(d, play_s, frames) for d in dirs]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        print("| " + " | ".join(r) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
