"""Browser end-to-end tests of the studio: Debian's chromium (headless, SwiftShader WebGL)
driven by Playwright against a fresh viser server per test on a free 127.0.0.1 port.

- Never ``playwright install``: the browser is /usr/bin/chromium (``.ci/chromium.sh`` installs
  it in CI). Without it the tests skip, except under CI (env ``CI`` set), where they fail.
- Every request that is not local (127.0.0.1, localhost, data:, blob:) is aborted and counted;
  each test asserts the count is 0.
- Screenshots: 1280 x 720, fixed initial camera, the "Software WebGL" toast hidden, compared with
  baselines/ made on this software renderer (``OLP_E2E_UPDATE_BASELINES=1`` rewrites them).
"""

from __future__ import annotations

import io
import os
import socket
import time
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest

CHROMIUM = Path(os.environ.get("OLP_CHROMIUM", "/usr/bin/chromium"))
CHROMIUM_ARGS = [
    "--enable-unsafe-swiftshader", "--use-gl=angle", "--use-angle=swiftshader",
    "--disable-background-networking", "--disable-component-update", "--no-first-run",
    "--disable-sync", "--disable-quic",
]
VIEWPORT = {"width": 1280, "height": 720}
BASELINES = Path(__file__).parent / "baselines"
UPDATE_BASELINES = os.environ.get("OLP_E2E_UPDATE_BASELINES", "") not in ("", "0")
DIFF_LIMIT = 0.02  # normalised pixel difference (sum |a - b| / (w h 3 255))
LOCAL_HOSTS = {"127.0.0.1", "localhost", "[::1]", "::1"}
REPO = Path(__file__).resolve().parents[4]
# SwiftShader on 2 shared cores draws a few frames a second when the machine is busy (measured:
# 2.6 frames/s for an empty viser scene at load 8): generous waits, never sleeps in place of them
TIMEOUT_MS = 90_000


def _no_browser(why: str):
    if os.environ.get("CI"):
        pytest.fail(f"the studio's browser tests need chromium under CI: {why}", pytrace=False)
    pytest.skip(f"no browser for the studio's end-to-end tests: {why}")


@pytest.fixture(scope="session")
def browser():
    if not CHROMIUM.is_file():
        _no_browser(f"{CHROMIUM} is missing (apt-get install chromium chromium-driver fonts-dejavu-core)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError as exc:
        _no_browser(f"playwright is not installed ({exc})")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


def is_local(url: str) -> bool:
    """Whether a request stays on this machine (the only requests the studio may make)."""
    p = urlparse(url)
    if p.scheme in ("data", "blob", "about"):
        return True
    return p.scheme in ("http", "https", "ws", "wss") and (p.hostname or "") in LOCAL_HOSTS


@dataclass
class Net:
    """The requests of one page: every non-local one was aborted and is listed here."""

    blocked: list[str] = field(default_factory=list)
    local: int = 0


@pytest.fixture
def page(browser):
    """A fresh 1280 x 720 page whose non-local requests are aborted and counted (``page.net``)."""
    ctx = browser.new_context(viewport=VIEWPORT, device_scale_factor=1)
    net = Net()

    def route(r):
        if is_local(r.request.url):
            net.local += 1
            r.continue_()
        else:
            net.blocked.append(r.request.url)
            r.abort()

    ctx.route("**/*", route)
    pg = ctx.new_page()
    pg.set_default_timeout(TIMEOUT_MS)
    pg.net = net
    yield pg
    ctx.close()


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def server():
    """A fresh viser server on a free 127.0.0.1 port (viser's state outlives page loads)."""
    import viser

    srv = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    yield srv
    srv.stop()


def url_of(srv) -> str:
    return f"http://127.0.0.1:{srv.get_port()}/"


JS_HAS_NODE = """(name) => { const m = window.__viserMutable;
  return !!(m && m.nodeRefFromName && m.nodeRefFromName[name] != null); }"""


def open_viewer(pg, url: str, node: str | None = None, timeout_ms: int = TIMEOUT_MS) -> None:
    """Load the viewer, wait for the websocket and (optionally) for scene node ``node``."""
    pg.goto(url)
    pg.wait_for_function("() => !document.body.innerText.includes('Connecting')", timeout=timeout_ms)
    if node:
        pg.wait_for_function(JS_HAS_NODE, arg=node, timeout=timeout_ms)
    hide_toasts(pg)


def hide_toasts(pg) -> None:
    """Hide viser's notifications (the persistent "Software WebGL rendering detected" one)."""
    pg.add_style_tag(content=".mantine-Notification-root, .mantine-Notifications-root { display: none !important; }")


def webgl_renderer(pg) -> str | None:
    return pg.evaluate("""() => { const c = document.createElement('canvas');
      const g = c.getContext('webgl2') || c.getContext('webgl'); if (!g) return null;
      const e = g.getExtension('WEBGL_debug_renderer_info');
      return e ? g.getParameter(e.UNMASKED_RENDERER_WEBGL) : g.getParameter(g.RENDERER); }""")


def gui_input(pg, label: str):
    """The input of the GUI row labelled ``label``."""
    row = pg.locator("label", has_text=label).first.locator("xpath=ancestor::div[contains(@class, 'Flex-root')][1]")
    return row.locator("input:not([type='hidden'])").first


def settle(pg, ms: int = 600) -> None:
    """Let a few frames render (the software renderer is slow)."""
    pg.wait_for_timeout(ms)


def screenshot_array(pg) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(pg.screenshot())).convert("RGB"), dtype=np.uint8)


def stable_screenshot(pg, max_s: float = 90.0, gap_ms: int = 700) -> np.ndarray:
    """A screenshot once two taken ``gap_ms`` apart are identical: the scene has finished
    loading (environment map, labels fade in over several frames on the software renderer)."""
    t0 = time.monotonic()
    last = screenshot_array(pg)
    while True:
        pg.wait_for_timeout(gap_ms)
        shot = screenshot_array(pg)
        if np.array_equal(shot, last):
            return shot
        if time.monotonic() - t0 > max_s:
            raise AssertionError(f"the page did not settle within {max_s:g} s (still changing)")
        last = shot


def pixel_diff(a: np.ndarray, b: np.ndarray) -> float:
    """Normalised pixel difference of two same-size RGB images: 0 identical, 1 all opposite."""
    if a.shape != b.shape:
        return 1.0
    return float(np.abs(a.astype(np.int16) - b.astype(np.int16)).sum()) / (a.size * 255.0)


def compare_with_baseline(pg, name: str, out_dir: Path) -> float:
    """Screenshot the page and compare it with baselines/NAME.png (rewritten when
    OLP_E2E_UPDATE_BASELINES is set); the diff, after asserting it is within DIFF_LIMIT."""
    from PIL import Image

    shot = stable_screenshot(pg)
    base = BASELINES / f"{name}.png"
    if UPDATE_BASELINES or not base.is_file():
        if not UPDATE_BASELINES and os.environ.get("CI"):
            pytest.fail(f"no baseline {base} (make it with OLP_E2E_UPDATE_BASELINES=1)", pytrace=False)
        BASELINES.mkdir(exist_ok=True)
        Image.fromarray(shot).save(base, optimize=True)
        return 0.0
    ref = np.asarray(Image.open(base).convert("RGB"), dtype=np.uint8)
    diff = pixel_diff(shot, ref)
    if diff > DIFF_LIMIT:
        out_dir.mkdir(parents=True, exist_ok=True)
        Image.fromarray(shot).save(out_dir / f"{name}.actual.png")
    assert diff <= DIFF_LIMIT, (f"screenshot {name}: normalised pixel diff {diff:.4f} > {DIFF_LIMIT} against {base} "
                                f"(actual saved in {out_dir})")
    return diff


class Ui:
    """The helpers above bound to one test's page (the ``ui`` fixture)."""

    def __init__(self, pg, out_dir: Path):
        self.page, self.out_dir = pg, out_dir

    def open(self, srv, node: str | None = None, timeout_ms: int = TIMEOUT_MS) -> None:
        open_viewer(self.page, url_of(srv), node, timeout_ms)

    def settle(self, ms: int = 600) -> None:
        settle(self.page, ms)

    def shot(self) -> np.ndarray:
        return screenshot_array(self.page)

    def stable_shot(self) -> np.ndarray:
        return stable_screenshot(self.page)

    def compare(self, name: str) -> float:
        return compare_with_baseline(self.page, name, self.out_dir)

    def gui_input(self, label: str):
        return gui_input(self.page, label)

    def text(self) -> str:
        return self.page.evaluate("() => document.body.innerText")

    def wait_text(self, text: str, timeout_ms: int = 15_000) -> None:
        self.page.wait_for_function("(t) => document.body.innerText.includes(t)", arg=text, timeout=timeout_ms)

    def webgl_renderer(self) -> str | None:
        return webgl_renderer(self.page)

    @property
    def blocked(self) -> list[str]:
        return self.page.net.blocked


@pytest.fixture
def ui(page, tmp_path) -> Ui:
    return Ui(page, tmp_path / "screens")


def wait_until(cond, what: str, timeout_s: float = 20.0) -> None:
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout_s:
            raise AssertionError(f"timed out after {timeout_s:g} s waiting for {what}")
        time.sleep(0.05)


@pytest.fixture
def wait():
    """``wait(cond, what)``: poll a Python-side condition (a callback has run)."""
    return wait_until
