"""The studio in headless chromium on the software renderer (SwiftShader), not a test:

- **first frame**: seconds from starting ``olp studio OUTDIR`` (the process) to the first WebGL
  frame drawn after the scene's main node (``/block``, else ``/points``) is in the client's
  scene; also when the server printed its URL and when the page connected;
- **playing**: frames per second the browser draws (requestAnimationFrame callbacks counted over
  ``--play-s`` seconds, 10 by default) while the trace plays at 1x, and how far the trace's time
  advanced in that wall time.

The browser (Debian's /usr/bin/chromium, Playwright) is launched before the clock starts. The
studio's server side alone (load, scene, ms per frame) is bench/studio_server.py.

``--screenshots DIR`` (with one OUTDIR): also save the must-show screenshots of that run in the
studio: scene.png, point_panel.png, jog.png, trace_mid_run.png (in-process StudioApp, fixed
1280 x 720 viewport and camera).

Usage: python bench/studio.py OUTDIR[:JOB] [OUTDIR[:JOB] ...] [--play-s S] [--screenshots DIR]
       e.g. python bench/studio.py out/fr65 out/spot21k:jobs/spot21k.yaml
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--enable-unsafe-swiftshader", "--use-gl=angle", "--use-angle=swiftshader", "--disable-background-networking",
        "--disable-component-update", "--no-first-run", "--disable-sync", "--disable-quic"]
VIEWPORT = {"width": 1280, "height": 720}
HAS_NODE = """(names) => { const m = window.__viserMutable; if (!m || !m.nodeRefFromName) return null;
  for (const n of names) if (m.nodeRefFromName[n] != null) return n; return null; }"""
NEXT_FRAME = "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(performance.now()))))"
COUNT_FRAMES = """(ms) => new Promise(r => { let n = 0; const t0 = performance.now();
  function f(t) { n++; if (t - t0 < ms) requestAnimationFrame(f); else r([n, t - t0]); }
  requestAnimationFrame(f); })"""


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _context(browser):
    ctx = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    blocked: list[str] = []

    def route(r):
        host = r.request.url.split("/")[2].split(":")[0] if "://" in r.request.url else ""
        if r.request.url.startswith(("data:", "blob:")) or host in ("127.0.0.1", "localhost"):
            r.continue_()
        else:
            blocked.append(r.request.url)
            r.abort()

    ctx.route("**/*", route)
    return ctx, blocked


def bench_one(browser, outdir: str, job: str | None, play_s: float) -> dict:
    port = _port()
    cmd = [sys.executable, "-c", "from olp_core.cli import main; main()", "studio", outdir, "--port", str(port)]
    if job:
        cmd += ["--job", job]
    ctx, blocked = _context(browser)
    page = ctx.new_page()
    page.set_default_timeout(600_000)
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        for line in proc.stdout:
            if line.startswith("olp studio:"):
                break
        else:
            raise RuntimeError(f"olp studio {outdir} exited with {proc.wait()} before serving")
        t_url = time.perf_counter() - t0
        with urllib.request.urlopen(f"http://127.0.0.1:{port}", timeout=60) as r:
            r.read()
        page.goto(f"http://127.0.0.1:{port}/")
        page.wait_for_function("() => !document.body.innerText.includes('Connecting')", timeout=600_000)
        t_conn = time.perf_counter() - t0
        node = page.wait_for_function(HAS_NODE, arg=["/block", "/points"], timeout=600_000).json_value()
        page.evaluate(NEXT_FRAME)
        t_frame = time.perf_counter() - t0
        renderer = page.evaluate("""() => { const g = document.createElement('canvas').getContext('webgl2');
          const e = g && g.getExtension('WEBGL_debug_renderer_info');
          return g ? (e ? g.getParameter(e.UNMASKED_RENDERER_WEBGL) : 'webgl2') : 'none'; }""")
        page.wait_for_timeout(2000)
        idle_n, idle_ms = page.evaluate(COUNT_FRAMES, 3000)
        page.get_by_role("button", name="Play", exact=True).click()
        page.wait_for_function("() => !document.body.innerText.includes('paused')", timeout=60_000)
        n, ms = page.evaluate(COUNT_FRAMES, play_s * 1000.0)
        return {"run": Path(job).stem if job else Path(outdir).name, "node": node,
                "url_s": t_url, "connected_s": t_conn, "first_frame_s": t_frame,
                "idle_fps": idle_n / idle_ms * 1000.0, "play_fps": n / ms * 1000.0, "frames": n, "play_s": ms / 1000.0,
                "blocked": len(blocked), "renderer": renderer}
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        ctx.close()


def _stable(page, name: Path, max_s: float = 300.0) -> None:
    """Save a screenshot once two taken 0.8 s apart are the same bytes (the scene has loaded)."""
    last = page.screenshot()
    t0 = time.monotonic()
    while time.monotonic() - t0 < max_s:
        page.wait_for_timeout(800)
        shot = page.screenshot()
        if shot == last:
            break
        last = shot
    name.write_bytes(last)


def p_collides(p) -> bool:
    return bool(getattr(p, "collisions", None))


def screenshots(browser, outdir: str, job: str | None, folder: Path) -> list[Path]:
    """scene, a selected point's panel, a jog, the trace mid-run: PNGs in ``folder``."""
    import numpy as np

    from olp_studio.app import StudioApp
    from olp_studio.state import StudioState

    folder.mkdir(parents=True, exist_ok=True)
    state = StudioState.load(Path(outdir), Path(job) if job else None)
    app = StudioApp(state, host="127.0.0.1", port=_port())
    ctx, blocked = _context(browser)
    page = ctx.new_page()
    page.set_default_timeout(600_000)
    try:
        mesh = state.block_mesh_m()
        pts = np.array([p.position_mm for p in app.points]) / 1000.0
        lo, hi = (mesh.bounds if mesh is not None else (pts.min(axis=0), pts.max(axis=0)))
        c, span = (np.asarray(lo) + np.asarray(hi)) / 2.0, float(np.max(np.asarray(hi) - np.asarray(lo)))
        app.server.initial_camera.look_at = tuple(c)
        app.server.initial_camera.position = tuple(c + span * np.array([0.35, -0.75, 0.55]))
        app.server.initial_camera.up = (0.0, 0.0, 1.0)
        page.goto(app.url + "/")
        page.wait_for_function("() => !document.body.innerText.includes('Connecting')")
        page.wait_for_function(HAS_NODE, arg=["/block", "/points"])
        page.add_style_tag(content=".mantine-Notification-root { display: none !important; }")
        out = []
        _stable(page, folder / "scene.png")
        out.append(folder / "scene.png")
        welded = [i for i, p in enumerate(app.points) if p.robot and p.joints is not None]
        clean = [i for i in welded if not p_collides(app.points[i])] or welded
        app.select_point(clean[len(clean) // 2])
        page.get_by_role("tab", name="Teaching point").click()
        page.wait_for_function("() => document.body.innerText.includes('seam:')")
        _stable(page, folder / "point_panel.png")
        out.append(folder / "point_panel.png")
        page.get_by_role("tab", name="Jog").click()
        jg = app.joggers[app.state.robots[0].name]
        j = next((k for k, u in enumerate(jg.units) if u == "deg"), 0)  # the first turning joint: a visible jog
        q0 = float(jg.q[j])
        app.jog_step.value = "10"
        button = page.get_by_role("button", name=f"{jg.names[j]} +", exact=True)
        button.scroll_into_view_if_needed()
        button.hover()
        page.mouse.down()
        page.wait_for_timeout(600)
        page.mouse.up()
        page.wait_for_timeout(1500)
        page.get_by_text("TCP in world").first.scroll_into_view_if_needed()
        _stable(page, folder / "jog.png")
        out.append(folder / "jog.png")
        print(f"jog: {jg.names[j]} {q0:.2f} -> {float(jg.q[j]):.2f} {jg.units[j]}", file=sys.stderr)
        app.time_slider.value = round(app.clock.duration_s * 0.5 / state.dt_s) * state.dt_s
        page.get_by_role("tab", name="Playback").click()
        page.wait_for_timeout(1500)
        _stable(page, folder / "trace_mid_run.png")
        out.append(folder / "trace_mid_run.png")
        if blocked:
            raise RuntimeError(f"non-local requests: {blocked}")
        return out
    finally:
        ctx.close()
        app.stop()


def main(argv: list[str]) -> int:
    from playwright.sync_api import sync_playwright

    play_s, shots, runs = 10.0, None, []
    it = iter(argv)
    for a in it:
        if a == "--play-s":
            play_s = float(next(it))
        elif a == "--screenshots":
            shots = Path(next(it))
        else:
            outdir, _, job = a.partition(":")
            runs.append((outdir, job or None))
    if not runs or not Path(CHROMIUM).is_file():
        print(__doc__, file=sys.stderr)
        return 2
    load = os.getloadavg()[0]
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        try:
            if shots is not None:
                for p in screenshots(browser, *runs[0], shots):
                    print(p)
            rows = [bench_one(browser, o, j, play_s) for o, j in runs]
            version = browser.version
        finally:
            browser.close()
    print(f"chromium {version}, {rows[0]['renderer']}; 1280 x 720; load average {load:.1f} at the start "
          f"({os.cpu_count()} cores)")
    print(f"{'run':<10} {'URL printed s':>13} {'connected s':>11} {'first frame s':>13} {'idle frames/s':>13} "
          f"{'playing frames/s':>16} {'non-local':>9}")
    for r in rows:
        print(f"{r['run']:<10} {r['url_s']:>13.1f} {r['connected_s']:>11.1f} {r['first_frame_s']:>13.1f} "
              f"{r['idle_fps']:>13.2f} {r['play_fps']:>16.2f} {r['blocked']:>9d}")
    print(f"(first frame: the frame after {', '.join(sorted({r['node'] for r in rows}))} reached the client; "
          f"playing: requestAnimationFrame callbacks over {play_s:g} s at 1x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
