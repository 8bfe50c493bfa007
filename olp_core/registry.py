"""The registry of named implementations, filled by the registration hooks."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from olp_core.errors import DuplicateImplementationError, PluginError, UnknownImplementationError

NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


@dataclass(frozen=True)
class Kind:
    """A kind of registered implementation.

    ``stage`` is the job's stage name (``None`` for robot models, which are not a
    stage), ``hook`` the registration hook, ``base`` the required base class.
    """

    name: str
    stage: str | None
    hook: str
    base: Any
    label: str


@dataclass(frozen=True)
class Entry:
    kind: str
    name: str
    impl: Any
    plugin: str


@dataclass
class Registry:
    """Implementations by (kind, name). ``add`` rejects duplicates naming both plugins."""

    kinds: dict[str, Kind]
    entries: dict[tuple[str, str], Entry] = field(default_factory=dict)

    def add(self, kind: str, name: str, impl: Any, plugin: str) -> None:
        k = self.kinds[kind]
        if not isinstance(name, str) or not NAME_RE.match(name):
            raise PluginError(plugin, f"{k.label} name {name!r} is not valid (letters, digits, '-', '_', '.')")
        if k.base is not None and not (isinstance(impl, type) and issubclass(impl, k.base)):
            raise PluginError(plugin, f"{k.label} {name!r} must be a subclass of {k.base.__module__}.{k.base.__name__}")
        if k.base is None and not callable(impl):
            raise PluginError(plugin, f"{k.label} {name!r} must be a callable returning the model")
        key = (kind, name)
        if key in self.entries:
            raise DuplicateImplementationError(k.label, name, self.entries[key].plugin, plugin)
        self.entries[key] = Entry(kind, name, impl, plugin)

    def names(self, kind: str) -> list[str]:
        return sorted(n for (k, n) in self.entries if k == kind)

    def get(self, kind: str, name: str) -> Entry:
        try:
            return self.entries[(kind, name)]
        except KeyError:
            label = self.kinds[kind].label
            choices = ", ".join(self.names(kind)) or "none"
            raise UnknownImplementationError(f"no {label} named {name!r}; registered: {choices}") from None

    def by_plugin(self, plugin: str) -> list[Entry]:
        return [e for e in self.entries.values() if e.plugin == plugin]
