"""Docs as tests: every hook is documented with its exact arguments (datasette's idea)."""

from __future__ import annotations

from pathlib import Path

import pytest

from olp_core.plugins import new_plugin_manager

DOC = (Path(__file__).resolve().parents[1] / "docs" / "plugin-hooks.md").read_text(encoding="utf-8")
HOOKS = [n for n in dir(new_plugin_manager().hook) if n.startswith("olp_")]


def test_there_is_one_registration_hook_per_stage_kind():
    from olp_core.plugins import stage_kinds

    assert {k.hook for k in stage_kinds().values()} == {h for h in HOOKS if h.startswith("olp_register_")} - {
        "olp_register_commands"}


@pytest.mark.parametrize("hook", HOOKS)
def test_hook_is_documented_with_its_arguments(hook):
    caller = getattr(new_plugin_manager().hook, hook)
    signature = f"{hook}({', '.join(caller.spec.argnames)})"
    assert signature in DOC
