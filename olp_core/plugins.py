"""Loading plugins and building the registry.

Steps (nothing happens at import time):

1. a :class:`pluggy.PluginManager` for ``"olp"`` with :mod:`olp_core.hookspecs`;
2. names in ``OLP_DISABLE_PLUGINS`` (comma separated) are blocked;
3. the core's built-in plugin (:mod:`olp_core.builtin`) is registered;
4. entry points of the group ``olp`` are loaded (each plugin distribution has one);
   ``OLP_LOAD_PLUGINS`` (comma separated) restricts loading to the names given;
5. ``pm.check_pending()`` rejects hook implementations that match no hook;
6. on first use of ``Plugins.registry``, every registration hook is called, one
   plugin at a time, so each registered implementation is attributed to its plugin.
"""

from __future__ import annotations

import importlib.metadata as md
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable

import pluggy

from olp_core import hookspecs
from olp_core.errors import DuplicateImplementationError, PluginError
from olp_core.registry import Kind, Registry

GROUP = "olp"
BUILTIN = "olp_core.builtin"


def stage_kinds() -> dict[str, Kind]:
    """The registry's kinds: one per stage of :data:`olp_core.pipeline.STAGES`, and robot
    models (not a stage: the cell's ``robots[].model`` names them)."""
    from olp_core.pipeline import STAGES

    ks = [Kind(s.kind, s.name, s.hook, s.base, s.label) for s in STAGES]
    ks.append(Kind("robot_model", None, "olp_register_robot_models", None, "robot model"))
    return {k.name: k for k in ks}


def kind_for_stage(stage: str) -> Kind | None:
    for k in stage_kinds().values():
        if k.stage == stage:
            return k
    return None


@dataclass
class PluginInfo:
    name: str
    distribution: str | None
    version: str | None
    status: str = "ok"
    error: str | None = None


@dataclass
class Plugins:
    """The loaded plugin manager, what was loaded (or failed), and the registry.

    The registry is built on first use (calling every registration hook), so commands
    that do not need it (``olp --help``) stay fast.
    """

    pm: pluggy.PluginManager
    infos: list[PluginInfo] = field(default_factory=list)
    strict: bool = True
    _registry: Registry | None = None

    def failed(self) -> list[PluginInfo]:
        return [i for i in self.infos if i.status != "ok"]

    @property
    def registry(self) -> Registry:
        if self._registry is None:
            self._registry = build_registry(self.pm, None if self.strict else self._registration_failed)
        return self._registry

    def _registration_failed(self, plugin: str, error: PluginError) -> None:
        for info in self.infos:
            if info.name == plugin:
                info.status = "failed"
                info.error = f"{info.error}; {error}" if info.error else str(error)
                return
        self.infos.append(PluginInfo(plugin, None, None, "failed", str(error)))


def build_registry(pm: pluggy.PluginManager,
                   on_error: Callable[[str, PluginError], None] | None = None) -> Registry:
    """Call every registration hook, one plugin at a time, attributing each entry.

    A duplicate (kind, name) always raises :class:`DuplicateImplementationError`. Any
    other failure of a plugin's hook raises :class:`PluginError`, or, when ``on_error``
    is given, is handed to it (what that hook registered before failing stays).
    """
    registry = Registry(stage_kinds())

    for kind in registry.kinds.values():
        caller = getattr(pm.hook, kind.hook)
        for impl in caller.get_hookimpls():  # registration order: core, entry points, extra
            plugin_name = impl.plugin_name

            def register(name: str, obj: Any, _kind: str = kind.name, _plugin: str = plugin_name) -> None:
                registry.add(_kind, name, obj, _plugin)

            try:
                impl.function(register=register)
            except DuplicateImplementationError:
                raise
            except Exception as exc:  # noqa: BLE001 - attributed to the plugin
                err = exc if isinstance(exc, PluginError) else PluginError(
                    plugin_name, f"{kind.hook} failed: {type(exc).__name__}: {exc}")
                if on_error is None:
                    raise err from exc
                on_error(plugin_name, err)
    return registry


def _split_env(var: str) -> set[str]:
    return {s.strip() for s in os.environ.get(var, "").split(",") if s.strip()}


def new_plugin_manager() -> pluggy.PluginManager:
    pm = pluggy.PluginManager(GROUP)
    pm.add_hookspecs(hookspecs)
    if os.environ.get("OLP_TRACE_PLUGINS"):
        import sys

        pm.trace.root.setwriter(lambda msg: print(msg, end="", file=sys.stderr))
        pm.enable_tracing()
    return pm


def load_plugins(*, entry_points: bool = True, extra: Iterable[tuple[str, Any]] = (),
                 strict: bool = True) -> Plugins:
    """Load plugins and build the registry.

    :param entry_points: load the ``olp`` entry points (tests pass False and register
        throwaway plugins through ``extra``).
    :param extra: ``(name, plugin object)`` pairs registered after the built-in plugin.
    :param strict: raise :class:`PluginError` when a plugin fails to import; with
        ``False`` the failure is recorded in ``Plugins.infos`` (for ``olp plugins``).
    """
    pm = new_plugin_manager()
    infos: list[PluginInfo] = []
    blocked = _split_env("OLP_DISABLE_PLUGINS")
    only = _split_env("OLP_LOAD_PLUGINS")
    for name in blocked:
        pm.set_blocked(name)
    import importlib

    pm.register(importlib.import_module(BUILTIN), name="olp-core")
    infos.append(PluginInfo("olp-core", "olp-core", _version("olp-core")))
    if entry_points:
        eps = sorted(md.entry_points(group=GROUP), key=lambda e: e.name)
        for ep in eps:
            if ep.name in blocked or (only and ep.name not in only):
                continue
            dist = getattr(ep, "dist", None)
            info = PluginInfo(ep.name, dist.name if dist else None, dist.version if dist else None)
            infos.append(info)
            if pm.get_plugin(ep.name) is not None:
                raise PluginError(ep.name, f"two installed distributions use the entry point name {ep.name!r}")
            try:
                module = ep.load()
            except Exception as exc:  # noqa: BLE001 - attributed and reported
                info.status, info.error = "failed", f"{type(exc).__name__}: {exc}"
                if strict:
                    raise PluginError(ep.name, f"failed to import {ep.value}: {exc}") from exc
                continue
            pm.register(module, name=ep.name)
    for name, obj in extra:
        pm.register(obj, name=name)
        infos.append(PluginInfo(name, None, None))
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        culprit = getattr(exc, "plugin", None)
        raise PluginError(pm.get_name(culprit) if culprit is not None else "?", str(exc)) from exc
    return Plugins(pm, infos=infos, strict=strict)


def _version(dist: str) -> str | None:
    try:
        return md.version(dist)
    except md.PackageNotFoundError:
        return None
