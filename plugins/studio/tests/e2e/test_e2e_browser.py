"""The browser itself, first: WebGL is there (SwiftShader on a machine without a GPU), else
every screenshot after this would be blank and "pass"; and the request counter catches a page
that reaches off the machine."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.e2e


def test_webgl_is_present_on_the_software_renderer(server, ui):
    server.scene.add_icosphere("/probe", radius=0.2, color=(200, 30, 30))
    ui.open(server, "/probe")
    renderer = ui.webgl_renderer()
    assert renderer, "no WebGL context in headless chromium: the studio cannot render (check the launch flags)"
    assert "SwiftShader" in renderer or "ANGLE" in renderer, f"unexpected WebGL renderer {renderer!r}"
    # the viewer's own canvas draws: the red sphere is on the screen (once the page is still:
    # the scene's lighting arrives over the first frames)
    shot = ui.stable_shot().astype(int)
    red = (shot[..., 0] - shot[..., 1] > 80) & (shot[..., 0] - shot[..., 2] > 80)
    assert red.sum() > 500, f"the viewer drew no red sphere ({int(red.sum())} red pixels)"
    assert ui.blocked == [], f"non-local requests: {ui.blocked}"


def test_non_local_requests_are_aborted_and_counted(server, ui):
    ui.open(server)
    ui.page.evaluate("""async () => {
        for (const u of ['https://example.com/x.js', 'http://10.255.255.1/y.png']) {
            try { await fetch(u, {mode: 'no-cors'}); } catch (e) {} } }""")
    assert ui.blocked == ["https://example.com/x.js", "http://10.255.255.1/y.png"]
    assert ui.page.net.local > 0  # the viewer's own page and assets went through
