"""Packaging of the core and the bundled plugins: one version (olp_core.__version__), py.typed in every
package, the slow marker, ruff in the developer requirements and in CI."""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

import olp_core
from olp_core.cli import build_app

ROOT = Path(__file__).resolve().parents[1]
PLUGINS = {"tribon": "olp_tribon", "dsme_controller": "olp_dsme_controller", "ga": "olp_ga", "fanuc": "olp_fanuc",
           "studio": "olp_studio"}
DISTRIBUTIONS = {"olp-core", "olp-tribon", "olp-dsme-controller", "olp-ga", "olp-fanuc", "olp-studio"}


def _pyproject(folder: Path) -> dict:
    return tomllib.loads((folder / "pyproject.toml").read_text(encoding="utf-8"))


def test_the_version_is_a_plain_literal_in_olp_core():
    # setuptools reads it statically (no import): it must stay a literal assignment
    text = (ROOT / "olp_core" / "__init__.py").read_text(encoding="utf-8")
    assert re.search(r'^__version__ = "\d+\.\d+\.\d+"$', text, re.M)
    assert re.fullmatch(r"\d+\.\d+\.\d+", olp_core.__version__)


@pytest.mark.parametrize("folder", [ROOT, *(ROOT / "plugins" / p for p in PLUGINS)], ids=lambda p: p.name)
def test_every_pyproject_takes_its_version_from_olp_core(folder):
    data = _pyproject(folder)
    assert "version" not in data["project"], f"{folder}: a static version besides olp_core.__version__"
    assert data["project"]["dynamic"] == ["version"]
    assert data["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "olp_core.__version__"}
    if folder != ROOT:  # where olp_core lies, seen from the plugin; not packaged with it
        assert data["tool"]["setuptools"]["package-dir"] == {"olp_core": "../../olp_core"}
        assert (folder / "../../olp_core/__init__.py").resolve() == (ROOT / "olp_core" / "__init__.py").resolve()
        assert data["tool"]["setuptools"]["packages"]["find"]["include"] == [f"{PLUGINS[folder.name]}*"]


PACKAGES = [(ROOT, "olp_core"), *((ROOT / "plugins" / p, k) for p, k in PLUGINS.items())]


@pytest.mark.parametrize("folder, package", PACKAGES, ids=[k for _, k in PACKAGES])
def test_every_package_ships_py_typed(folder, package):
    assert (folder / package / "py.typed").is_file()
    assert "py.typed" in _pyproject(folder)["tool"]["setuptools"]["package-data"][package]


def test_the_plugins_carry_no_version_of_their_own():
    for package in PLUGINS.values():
        init = next((ROOT / "plugins").glob(f"*/{package}/__init__.py"))
        text = init.read_text(encoding="utf-8")
        assert "__version__" not in text or "from olp_core import __version__" in text, init


def test_olp_plugins_shows_the_one_version_for_every_bundled_distribution():
    # installed metadata: after changing olp_core.__version__ reinstall (pip install -r requirements-dev.txt)
    res = CliRunner().invoke(build_app(), ["plugins", "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)
    versions = {r["distribution"]: r["version"] for r in rows if r["distribution"] in DISTRIBUTIONS}
    assert set(versions) == DISTRIBUTIONS
    assert set(versions.values()) == {olp_core.__version__}, (
        f"installed {versions}, source {olp_core.__version__}: reinstall (pip install -r requirements-dev.txt)")


def test_slow_marker_registered_and_ruff_pinned_and_run_by_ci():
    ini = _pyproject(ROOT)["tool"]["pytest"]["ini_options"]
    assert any(m.startswith("slow:") for m in ini["markers"]) and "--strict-markers" in ini["addopts"]
    reqs = (ROOT / "requirements-dev.txt").read_text(encoding="utf-8")
    assert re.search(r"^ruff>=[\d.]+,<[\d.]+$", reqs, re.M)
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert ci.index("ruff check .") < ci.index("-m pytest")
