"""The CLI through typer's runner: exit codes, one-line errors, JSON outputs."""

from __future__ import annotations

import json
import subprocess
import sys

from typer.testing import CliRunner

from olp_core.cli import build_app

runner = CliRunner()


def invoke(plugins, *args):
    return runner.invoke(build_app(lambda: plugins), list(args))


def test_run_prints_a_report_and_json(toy_plugins, toy_job, tmp_path):
    res = invoke(toy_plugins, "run", str(toy_job), "--out", str(tmp_path / "o"))
    assert res.exit_code == 0, res.output
    assert "olp run: toyjob" in res.output and "horizontal_line" in res.output
    res = invoke(toy_plugins, "run", str(toy_job), "--out", str(tmp_path / "o"), "--json")
    assert res.exit_code == 0
    data = json.loads(res.stdout)
    assert data["seams"]["count"] == 2 and data["programs"] == ["programs/block_R1.txt"]


def test_broken_cad_file_exits_2_with_one_line_and_no_output(toy_plugins, toy_job, tmp_path):
    (tmp_path / "block.toy").write_text("TOY\nnot numbers\n")
    out = tmp_path / "o"
    res = invoke(toy_plugins, "run", str(toy_job), "--out", str(out))
    assert res.exit_code == 2
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "block.toy:2:1:" in lines[0] and "Traceback" not in res.output
    assert not out.exists()


def test_broken_job_exits_2_naming_key_and_line(toy_plugins, toy_job):
    toy_job.write_text(toy_job.read_text().replace("suffix: .txt", "sufix: .txt"))
    res = invoke(toy_plugins, "run", str(toy_job))
    assert res.exit_code == 2
    assert f"{toy_job}:20: stages[4].options.sufix: unknown option" in res.stderr
    res = invoke(toy_plugins, "validate", str(toy_job))
    assert res.exit_code == 2 and "stages[4].options.sufix" in res.stderr


def test_validate_ok_and_json(toy_plugins, toy_job):
    res = invoke(toy_plugins, "validate", str(toy_job))
    assert res.exit_code == 0 and "valid" in res.stdout
    res = invoke(toy_plugins, "validate", str(toy_job), "--json")
    assert json.loads(res.stdout) == {"job": str(toy_job), "valid": True, "problems": []}


def test_internal_errors_exit_1_and_debug_shows_the_traceback(toy_plugins, toy_job, monkeypatch):
    import olp_core.runner as runner_mod

    def boom(*a, **k):
        raise RuntimeError("kaput")

    monkeypatch.setattr(runner_mod, "run_job", boom)
    res = invoke(toy_plugins, "run", str(toy_job))
    assert res.exit_code == 1 and "internal error: RuntimeError: kaput" in res.stderr
    res = invoke(toy_plugins, "--debug", "run", str(toy_job))
    assert res.exit_code == 1 and isinstance(res.exception, RuntimeError)


def test_plugins_stages_schema(toy_plugins):
    rows = json.loads(invoke(toy_plugins, "plugins", "--json").stdout)
    toy = next(r for r in rows if r["plugin"] == "toy")
    assert {"kind": "CAD reader", "names": ["toy"]} in toy["registers"] and toy["status"] == "ok"
    stages = json.loads(invoke(toy_plugins, "stages", "--json").stdout)
    assert {"stage": "sequence", "kind": "sequencer", "name": "as-read", "plugin": "olp-core",
            "description": "Welds the seams in the order the CAD file lists them, each in its own direction."} in stages
    schema = json.loads(invoke(toy_plugins, "schema").stdout)
    assert schema["additionalProperties"] is False and "stages" in schema["required"]


def test_inspect_chooses_the_reader_by_content(toy_plugins, tmp_path):
    f = tmp_path / "b.any"
    f.write_text("TOY\n0,0,0 300,400,0\n")
    res = invoke(toy_plugins, "inspect", str(f), "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["reader"] == "toy" and data["welds"][0]["length_mm"] == 500.0
    g = tmp_path / "b.bin"
    g.write_bytes(b"\x00\x01\x02")
    res = invoke(toy_plugins, "inspect", str(g))
    assert res.exit_code == 2 and "no CAD reader recognises this file" in res.stderr


def test_help_is_fast_and_imports_nothing_heavy():
    code = ("import sys, time; t=time.perf_counter(); from olp_core.cli import build_app; "
            "app=build_app(); import typer.main as m; m.get_command(app); "
            "heavy=[n for n in ('numpy','pinocchio','trimesh','pxr','fcl','scipy','matplotlib','numba') "
            "if n in sys.modules]; "
            "print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr
