"""``olp studio``: serve (URL printed, Ctrl-C stops it), export, and one-line errors."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import urllib.request

from typer.testing import CliRunner

OLP = [sys.executable, "-c", "from olp_core.cli import main; main()"]


def _cli(plugins, args):
    from olp_core.cli import build_app

    return CliRunner().invoke(build_app(lambda: plugins), args)


def test_export_writes_one_html_file(spot21_run, plugins, tmp_path):
    out = tmp_path / "replay.html"
    res = _cli(plugins, ["studio", "export", str(spot21_run), "-o", str(out), "--job",
                         str(spot21_run.parent / "spot21k.yaml"), "--max-frames", "20"])
    assert res.exit_code == 0, res.output
    assert out.is_file() and "window.__VISER_EMBED_DATA__=" in out.read_text(encoding="utf-8")
    assert "21 frames of 2961 samples (47.4 s)" in res.output
    assert [p.name for p in tmp_path.iterdir()] == ["replay.html"]


def test_bad_targets_are_one_line_and_exit_2(plugins, tmp_path):
    res = _cli(plugins, ["studio", str(tmp_path / "nothing")])
    assert res.exit_code == 2 and res.output.strip().splitlines() == [
        f"error: {tmp_path / 'nothing'}: expected a run's output folder or a job file (.yaml)"]
    res = _cli(plugins, ["studio", str(tmp_path)])
    assert res.exit_code == 2 and "not a finished olp run" in res.output and "Traceback" not in res.output
    res = _cli(plugins, ["studio", "export", str(tmp_path)])
    assert res.exit_code == 2 and "-o replay.html" in res.output
    assert not list(tmp_path.iterdir())


def test_serves_on_localhost_prints_the_url_and_stops_on_ctrl_c(spot21_run, free_port):
    env = dict(os.environ)
    proc = subprocess.Popen([*OLP, "studio", str(spot21_run), "--port", str(free_port), "--job",
                             str(spot21_run.parent / "spot21k.yaml")], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env, cwd=spot21_run.parent)
    try:
        lines = []
        deadline = time.time() + 120
        while time.time() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            lines.append(line)
            if line.startswith("olp studio:"):
                break
        assert lines and lines[-1].strip() == (f"olp studio: spot21 ({spot21_run}) on http://127.0.0.1:{free_port} "
                                               "(Ctrl-C stops it)"), "".join(lines)
        with urllib.request.urlopen(f"http://127.0.0.1:{free_port}", timeout=10) as r:
            assert r.status == 200
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_a_job_target_uses_its_output_folder_and_runs_it_only_when_there_is_none(web_run, tmp_path, monkeypatch):
    import shutil

    from olp_studio.commands import resolve_target

    folder = tmp_path / "web"
    shutil.copytree(web_run.parent, folder, ignore=shutil.ignore_patterns("out"))
    monkeypatch.chdir(tmp_path)
    job = folder / "web.yaml"
    out, job_file = resolve_target(str(job), None)  # no out/web yet: the job is run first
    assert out.resolve() == (tmp_path / "out" / "web").resolve()  # out/<job name> in the working folder
    assert job_file == job and (out / "summary.json").is_file()
    stamp = (out / "summary.json").stat().st_mtime_ns
    out2, _ = resolve_target(str(job), None)  # now there is one: shown as it is
    assert out2 == out and (out / "summary.json").stat().st_mtime_ns == stamp
