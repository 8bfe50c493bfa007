"""The import boundary between the core and the plugins (olp_core/api.py).

Every module of every bundled plugin package (``plugins/*/olp_*/``) is parsed: it may
import from the core only the modules of :data:`olp_core.api.PUBLIC_MODULES`, never a name
with a leading underscore, and never another plugin's package.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from olp_core.api import PUBLIC_MODULES, is_public_module

ROOT = Path(__file__).resolve().parents[1]
PLUGIN_PACKAGES = sorted(p for p in ROOT.glob("plugins/*/olp_*") if p.is_dir() and (p / "__init__.py").exists())
CORE_MODULES = {".".join(p.relative_to(ROOT).with_suffix("").parts[:-1] if p.name == "__init__.py"
                         else p.relative_to(ROOT).with_suffix("").parts) for p in (ROOT / "olp_core").rglob("*.py")}


def boundary_violations(source: str, own_package: str, plugin_packages: set[str]) -> list[str]:
    """The import-boundary violations of one plugin module's ``source``, as
    ``"line N: <what>"`` strings (empty when the module keeps to the public API).

    ``own_package``: the plugin's package (``olp_fanuc``); ``plugin_packages``: every
    plugin package name. Checked: ``import X``, ``from X import y`` (also under
    ``if TYPE_CHECKING:`` and inside functions) and attribute access ``m._name`` on a name
    bound to a core module.
    """
    out: list[str] = []
    core_aliases: set[str] = set()

    def check_module(mod: str, line: int) -> None:
        top = mod.split(".")[0]
        if top == "olp_core":
            if not is_public_module(mod):
                out.append(f"line {line}: imports {mod}, which is not in olp_core.api.PUBLIC_MODULES")
        elif top in plugin_packages and top != own_package:
            out.append(f"line {line}: imports {mod} from another plugin")

    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                check_module(alias.name, node.lineno)
                if alias.name.startswith("olp_core"):
                    core_aliases.add(alias.asname or "olp_core")
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            check_module(node.module, node.lineno)
            if node.module.split(".")[0] != "olp_core":
                continue
            for alias in node.names:
                if alias.name.startswith("_") and not (alias.name.startswith("__") and alias.name.endswith("__")):
                    out.append(f"line {node.lineno}: imports the private name {alias.name} from {node.module}")
                sub = f"{node.module}.{alias.name}"
                if sub in CORE_MODULES:  # from olp_core.kinematics import solver
                    check_module(sub, node.lineno)
                    core_aliases.add(alias.asname or alias.name)
    for node in ast.walk(ast.parse(source)):
        if (isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__")
                and isinstance(node.value, ast.Name) and node.value.id in core_aliases):
            out.append(f"line {node.lineno}: uses the private name {node.value.id}.{node.attr}")
    return sorted(out, key=lambda v: int(v.split(":")[0].split()[1]))


def test_the_public_modules_exist():
    missing = [m for m in PUBLIC_MODULES if m not in CORE_MODULES]
    assert not missing, missing


def test_every_bundled_plugin_is_checked():
    assert {p.name for p in PLUGIN_PACKAGES} >= {"olp_dsme_controller", "olp_fanuc", "olp_ga", "olp_tribon"}


@pytest.mark.parametrize("package", PLUGIN_PACKAGES, ids=lambda p: p.name)
def test_plugin_imports_only_the_public_core_api_and_no_other_plugin(package: Path):
    names = {p.name for p in PLUGIN_PACKAGES}
    found = []
    for path in sorted(package.rglob("*.py")):
        for v in boundary_violations(path.read_text(encoding="utf-8"), package.name, names):
            found.append(f"{path.relative_to(ROOT)}: {v}")
    assert not found, "\n".join(found)


def test_the_checker_finds_each_kind_of_violation():
    src = """
from olp_core.errors import UserInputError
from olp_core.check.kinematic import KinematicChecker
from olp_core.kinematics.solver import _memo_arm_base_pose
import olp_core.collision.world
from olp_core.kinematics import solver as s, sweep_stuff
import olp_core.naming as naming
from olp_ga.pipeline import run
from olp_mine.part import x

def f():
    from olp_core.classify._build import seams
    s._private()
    naming._helper()
    naming.safe_filename("a")
"""
    got = boundary_violations(src, "olp_mine", {"olp_mine", "olp_ga"})
    assert got == [
        "line 3: imports olp_core.check.kinematic, which is not in olp_core.api.PUBLIC_MODULES",
        "line 4: imports the private name _memo_arm_base_pose from olp_core.kinematics.solver",
        "line 5: imports olp_core.collision.world, which is not in olp_core.api.PUBLIC_MODULES",
        "line 8: imports olp_ga.pipeline from another plugin",
        "line 12: imports olp_core.classify._build, which is not in olp_core.api.PUBLIC_MODULES",
        "line 13: uses the private name s._private",
        "line 14: uses the private name naming._helper",
    ]
