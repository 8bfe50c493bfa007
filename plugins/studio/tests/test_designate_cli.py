"""``olp studio designate IMAGE -o clicks.csv``: one-line errors, and it serves the image until
Ctrl-C (the camera number from a ``cameraN.png`` name)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
import urllib.request

import numpy as np
from typer.testing import CliRunner

from olp_studio.designate_commands import camera_of_image

OLP = [sys.executable, "-c", "from olp_core.cli import main; main()"]


def _cli(plugins, args):
    from olp_core.cli import build_app

    return CliRunner().invoke(build_app(lambda: plugins), args)


def test_camera_number_from_the_csm_image_name(tmp_path):
    assert camera_of_image(tmp_path / "camera3.png") == 3
    assert camera_of_image(tmp_path / "Camera12.PNG") == 12
    assert camera_of_image(tmp_path / "photo.png") == 1


def test_bad_images_and_missing_output_are_one_line_and_exit_2(plugins, tmp_path):
    res = _cli(plugins, ["studio", "designate", str(tmp_path / "none.png"), "-o", str(tmp_path / "c.csv")])
    assert res.exit_code == 2 and res.output.strip().splitlines() == [f"error: {tmp_path / 'none.png'}: "
                                                                       "no such image file"]
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not a png")
    res = _cli(plugins, ["studio", "designate", str(bad), "-o", str(tmp_path / "c.csv")])
    assert res.exit_code == 2 and "not an image Pillow can read" in res.output and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1
    res = _cli(plugins, ["studio", "designate", str(bad)])
    assert res.exit_code == 2 and "IMAGE -o clicks.csv" in res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.png"]


def test_serves_the_image_and_stops_on_ctrl_c(tmp_path, free_port):
    from PIL import Image

    img = tmp_path / "camera2.png"
    Image.fromarray(np.full((48, 64, 3), 90, np.uint8)).save(img)
    out = tmp_path / "clicks.csv"
    proc = subprocess.Popen([*OLP, "studio", "designate", str(img), "-o", str(out), "--port", str(free_port)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        lines = []
        deadline = time.time() + 60
        while time.time() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            lines.append(line)
            if line.startswith("olp studio designate:"):
                break
        assert lines and lines[-1].strip() == (f"olp studio designate: {img} (64 x 48 px, camera 2) on "
                                               f"http://127.0.0.1:{free_port}; Save writes {out} (Ctrl-C stops it)"), \
            "".join(lines)
        with urllib.request.urlopen(f"http://127.0.0.1:{free_port}", timeout=10) as r:
            assert r.status == 200
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0
        assert not out.exists()  # nothing saved: nothing was clicked
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
