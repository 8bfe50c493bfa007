"""Shared fixtures of the studio tests: a small finished run made once per session.

``spot21_run``: jobs/spot21.yaml (seed 2's 21 spot points, one FANUC M-6iB) with the kinematic
check, which saves the simulated trajectory the studio plays, and the GA's exact optimality
certificate off (the GA's order is kept): a few seconds of CPU."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def spot21k_job_text() -> str:
    text = (ROOT / "jobs" / "spot21.yaml").read_text(encoding="utf-8")
    text = text.replace("../plugins/ga/", f"{(ROOT / 'plugins' / 'ga').as_posix()}/")
    text = text.replace("mode: default}", "mode: default, exact_max_nodes: 0}")
    head, rest = text.split("  - stage: check\n", 1)
    tail = rest[rest.index("  - stage: write\n"):]
    return head + "  - stage: check\n    use: kinematic\n" + tail


@pytest.fixture(scope="session")
def plugins():
    from olp_core.plugins import load_plugins

    return load_plugins()


@pytest.fixture(scope="session")
def spot21_run(tmp_path_factory, plugins) -> Path:
    from olp_core.jobs import load_job
    from olp_core.runner import run_job

    folder = tmp_path_factory.mktemp("studio")
    job = folder / "spot21k.yaml"
    job.write_text(spot21k_job_text(), encoding="utf-8")
    out = folder / "out"
    result = run_job(load_job(job), plugins, out=out)
    assert result.exit_code == 0
    return out


@pytest.fixture(scope="session")
def spot21_state(spot21_run):
    from olp_studio.state import StudioState

    return StudioState.load(spot21_run, spot21_run.parent / "spot21k.yaml")


@pytest.fixture
def free_port() -> int:
    """A port free on 127.0.0.1 now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def web_run(tmp_path_factory, plugins) -> Path:
    """The core's web-fillet fixture (tests/fixtures/web_fillet: a 12 mm web on a base plate,
    W-1 and W-2 welded by a FANUC M-6iB, verified plan, kinematic check) with an overrides
    file named in the job, run once: the output folder (its job beside it, ``web.yaml``)."""
    import shutil

    from olp_core.jobs import load_job
    from olp_core.runner import run_job

    folder = tmp_path_factory.mktemp("web")
    for f in (ROOT / "tests" / "fixtures" / "web_fillet").iterdir():
        shutil.copy(f, folder / f.name)
    job = folder / "web.yaml"
    job.write_text(job.read_text(encoding="utf-8").replace("seed: 1\n", "seed: 1\noverrides: web.overrides.yaml\n"),
                   encoding="utf-8")
    (folder / "web.overrides.yaml").write_text("edits: []\n", encoding="utf-8")
    out = folder / "out"
    assert run_job(load_job(job), plugins, out=out).exit_code == 0
    return out
