"""Rows for ``olp plugins`` and ``olp stages``."""

from __future__ import annotations

from typing import Any

from olp_core.plugins import Plugins


def plugin_rows(plugins: Plugins) -> list[dict[str, Any]]:
    """One row per plugin: name, distribution, version, status, and per kind the names it registered."""
    registry = plugins.registry
    rows = []
    for info in plugins.infos:
        entries = registry.by_plugin(info.name)
        kinds: dict[str, list[str]] = {}
        for e in entries:
            kinds.setdefault(registry.kinds[e.kind].label, []).append(e.name)
        plugin = plugins.pm.get_plugin(info.name)
        hooks = sorted(h.name for h in plugins.pm.get_hookcallers(plugin) or []) if plugin is not None else []
        rows.append({
            "plugin": info.name,
            "distribution": info.distribution,
            "version": info.version,
            "status": info.status,
            "error": info.error,
            "hooks": hooks,
            "registers": [{"kind": k, "names": sorted(v)} for k, v in sorted(kinds.items())],
        })
    return rows


def stage_rows(plugins: Plugins) -> list[dict[str, Any]]:
    """One row per registered implementation, in stage order."""
    registry = plugins.registry
    order = list(registry.kinds)
    rows = []
    for e in sorted(registry.entries.values(), key=lambda e: (order.index(e.kind), e.name)):
        k = registry.kinds[e.kind]
        desc = (e.impl.describe() if hasattr(e.impl, "describe")
                else ((e.impl.__doc__ or "").strip().splitlines() or [""])[0])
        rows.append({"stage": k.stage, "kind": k.label, "name": e.name, "plugin": e.plugin, "description": desc})
    return rows
