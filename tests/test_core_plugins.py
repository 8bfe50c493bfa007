"""The plugin contract: registration, attribution, duplicates, validation, lifecycle order."""

from __future__ import annotations

import pytest

from olp_core import hookimpl, hookspecs
from olp_core.errors import DuplicateImplementationError, PluginError
from olp_core.plugins import load_plugins
from olp_core.stages import Sequencer


class _Seq(Sequencer):
    """A sequencer for tests."""

    def run(self, inputs, ctx):  # pragma: no cover - never run
        raise NotImplementedError


def test_registered_implementations_are_attributed_to_their_plugin():
    class P:
        @hookimpl
        def olp_register_sequencers(self, register):
            register("mine", _Seq)

    plugins = load_plugins(entry_points=False, extra=[("p1", P())])
    entry = plugins.registry.get("sequencer", "mine")
    assert entry.plugin == "p1" and entry.impl is _Seq
    assert plugins.registry.get("sequencer", "as-read").plugin == "olp-core"


def test_duplicate_name_is_an_error_naming_both_plugins():
    class A:
        @hookimpl
        def olp_register_sequencers(self, register):
            register("dup", _Seq)

    class B:
        @hookimpl
        def olp_register_sequencers(self, register):
            register("dup", _Seq)

    plugins = load_plugins(entry_points=False, extra=[("first", A()), ("second", B())])
    with pytest.raises(DuplicateImplementationError) as exc:
        _ = plugins.registry
    assert "'first'" in str(exc.value) and "'second'" in str(exc.value) and "'dup'" in str(exc.value)


def test_duplicate_with_a_builtin_name_names_the_core():
    class A:
        @hookimpl
        def olp_register_sequencers(self, register):
            register("as-read", _Seq)

    with pytest.raises(DuplicateImplementationError, match="by plugin 'olp-core' and by plugin 'x'"):
        _ = load_plugins(entry_points=False, extra=[("x", A())]).registry


def test_unknown_hook_is_rejected_by_check_pending():
    class Typo:
        @hookimpl
        def olp_register_sequencer(self, register):  # missing 's'
            pass

    with pytest.raises(PluginError, match="olp_register_sequencer"):
        load_plugins(entry_points=False, extra=[("typo", Typo())])


def test_wrong_base_class_and_bad_names_are_plugin_errors():
    class Wrong:
        @hookimpl
        def olp_register_sequencers(self, register):
            register("ok-name", object)

    with pytest.raises(PluginError, match="plugin 'wrong'.*subclass of olp_core.stages.Sequencer"):
        _ = load_plugins(entry_points=False, extra=[("wrong", Wrong())]).registry

    class BadName:
        @hookimpl
        def olp_register_sequencers(self, register):
            register("../evil", _Seq)

    with pytest.raises(PluginError, match="not valid"):
        _ = load_plugins(entry_points=False, extra=[("bad", BadName())]).registry


def test_a_failing_registration_hook_names_the_plugin():
    class Broken:
        @hookimpl
        def olp_register_sequencers(self, register):
            raise RuntimeError("boom")

    with pytest.raises(PluginError, match="plugin 'broken': olp_register_sequencers failed: RuntimeError: boom"):
        _ = load_plugins(entry_points=False, extra=[("broken", Broken())]).registry
    lenient = load_plugins(entry_points=False, extra=[("broken", Broken())], strict=False)
    assert "as-read" in lenient.registry.names("sequencer")
    assert [i.status for i in lenient.infos if i.name == "broken"] == ["failed"]


def test_every_hook_is_prefixed_and_documented():
    names = [n for n in dir(hookspecs) if n.startswith("olp_")]
    assert set(names) == set(hookspecs.__all__) - {"hookspec"}
    for n in names:
        doc = getattr(hookspecs, n).__doc__ or ""
        assert len(doc.strip()) > 40, n
        if n.startswith("olp_register_") and n != "olp_register_commands":
            assert "register(name" in doc, n


def test_lifecycle_hooks_run_in_order(toy_plugins, toy_job, tmp_path):
    from olp_core.jobs import load_job
    from olp_core.runner import run_job

    calls = []

    class Spy:
        @hookimpl
        def olp_before_stage(self, stage, ctx, state):
            held = sum(getattr(state, f) is not None for f in type(state).model_fields)
            calls.append(f"before {stage.stage} ({held})")

        @hookimpl
        def olp_after_stage(self, stage, ctx, artifact, seconds):
            calls.append(f"after {stage.stage} {type(artifact).__name__}")

        @hookimpl
        def olp_on_stage_error(self, stage, ctx, error):
            calls.append(f"error {stage.stage}")

    toy_plugins.pm.register(Spy(), name="spy")
    run_job(load_job(toy_job), toy_plugins, out=tmp_path / "out")
    assert calls == [  # with the number of artifacts the state holds before each stage
        "before read (0)", "after read BlockSet",
        "before arrange (1)", "after arrange Block",
        "before classify (2)", "after classify SeamSet",
        "before sequence (3)", "after sequence Sequence",
        "before plan (4)", "after plan Plan",
        "before write (5)", "after write ProgramSet",
    ]
