"""``olp new-plugin``: the tutorial's minimal plugin is generated, loaded and runs a job.

The generated plugin is put on ``sys.path`` and registered with
``load_plugins(extra=[...])`` instead of being pip-installed: installing into the shared
venv from a test would leave a stray distribution with an ``olp`` entry point behind
(visible to every other run and test) whenever the test is interrupted, and takes
seconds. The entry point wiring that pip would install is still checked: the
``[project.entry-points.olp]`` value of the generated pyproject is resolved with
:class:`importlib.metadata.EntryPoint` — the same loader ``load_plugins`` uses.
"""

from __future__ import annotations

import importlib
import importlib.metadata as md
import sys
import tomllib
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from olp_core.commands.scaffold import add_commands
from olp_core.errors import UserInputError
from olp_core.jobs import StageSpec, load_job
from olp_core.plugins import load_plugins
from olp_core.runner import run_job
from olp_core.scaffold import write_plugin_skeleton

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def acme(tmp_path):
    files = write_plugin_skeleton("acme", tmp_path)
    root = tmp_path / "olp-acme"
    sys.path.insert(0, str(root))
    yield root, files
    sys.path.remove(str(root))
    for mod in [m for m in sys.modules if m == "olp_acme" or m.startswith("olp_acme.")]:
        del sys.modules[mod]


def test_skeleton_files_and_entry_point(acme):
    root, files = acme
    assert [f.relative_to(root).as_posix() for f in files] == [
        "pyproject.toml", "README.md", "olp_acme/__init__.py", "olp_acme/plugin.py", "olp_acme/writer.py",
        "olp_acme/link.py", "tests/test_acme_writer.py"]
    meta = tomllib.loads((root / "pyproject.toml").read_text())
    assert meta["project"]["name"] == "olp-acme"
    value = meta["project"]["entry-points"]["olp"]["acme"]
    module = md.EntryPoint(name="acme", value=value, group="olp").load()
    assert module.__name__ == "olp_acme.plugin"
    for f in files:
        if f.suffix == ".py":
            compile(f.read_text(), str(f), "exec")


def test_generated_plugin_runs_a_job(acme, tmp_path):
    root, _ = acme
    plugin = importlib.import_module("olp_acme.plugin")
    plugins = load_plugins(extra=[("acme", plugin)])
    assert plugins.registry.get("program_writer", "acme").plugin == "acme"
    loaded = load_job(REPO / "jobs" / "spot21.yaml")  # seed 2's 21 spots, in the file's order
    inbox = tmp_path / "inbox"
    inbox.mkdir()
    stages = [s for s in loaded.job.stages if s.stage in ("read", "classify")]
    stages += [StageSpec(stage="sequence", use="as-read"), StageSpec(stage="plan", use="standard"),
               StageSpec(stage="write", use="acme"),
               StageSpec(stage="link", use="acme-folder", options={"inbox": str(inbox)})]
    loaded.job.stages = stages
    res = run_job(loaded, plugins, out=tmp_path / "out")
    assert res.summary["programs"] == ["acme/spot21_R1.txt"]
    lines = (res.out_dir / "acme/spot21_R1.txt").read_text().splitlines()
    assert lines[0] == "PROGRAM spot21_R1 ROBOT R1 BLOCK spot21" and lines[-1] == "END"
    neutral = res.state.programs.neutral[0]
    assert sum(ln.startswith("POINT ") for ln in lines) == len(neutral.points)
    assert sum(not ln.startswith(("POINT ", "PROGRAM ", "END")) for ln in lines) == len(neutral.steps)
    assert lines.count("ARCON") == 21 and lines[-2] == "HOME"
    assert [p.name for p in inbox.iterdir()] == ["spot21_R1.txt"]
    assert res.state.link.robots[0].transferred and res.state.link.link == "acme-folder"


def test_generated_test_passes(acme):
    root, _ = acme
    ns: dict = {}
    exec(compile((root / "tests" / "test_acme_writer.py").read_text(), "test_acme_writer.py", "exec"), ns)
    ns["test_writer_writes_one_line_per_step"](root / "tmp_out")


def test_bad_names_and_existing_folders(tmp_path):
    with pytest.raises(UserInputError, match="lower-case letters"):
        write_plugin_skeleton("Acme-Robots", tmp_path)
    write_plugin_skeleton("kuka_like", tmp_path)
    assert (tmp_path / "olp-kuka-like" / "olp_kuka_like" / "writer.py").is_file()
    assert "class KukaLikeWriter" in (tmp_path / "olp-kuka-like" / "olp_kuka_like" / "writer.py").read_text()
    with pytest.raises(UserInputError, match="exists already"):
        write_plugin_skeleton("kuka_like", tmp_path)


def test_cli_command(tmp_path):
    app = typer.Typer()
    add_commands(app)

    @app.command("noop")
    def _noop() -> None:  # a second command, so typer keeps the command names
        pass

    r = CliRunner().invoke(app, ["new-plugin", "yaskawa", "--dest", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "olp-yaskawa/olp_yaskawa/plugin.py" in r.output
    r = CliRunner().invoke(app, ["new-plugin", "Bad Name", "--dest", str(tmp_path)])
    assert r.exit_code == 2
