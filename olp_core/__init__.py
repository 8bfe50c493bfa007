"""olp: off-line programming for shipyard welding robots.

Writing a plugin
----------------
A plugin is its own distribution with an entry point in the group ``olp``::

    [project.entry-points.olp]
    mybrand = "olp_mybrand.plugin"

``olp_mybrand/plugin.py`` implements hooks from :mod:`olp_core.hookspecs`, each
marked with :data:`hookimpl`::

    from olp_core import hookimpl

    @hookimpl
    def olp_register_program_writers(register):
        from olp_mybrand.writer import MyWriter   # heavy imports stay lazy
        register("mybrand", MyWriter)

A job then says ``use: mybrand`` for its ``write`` stage. ``olp plugins`` lists what
is installed and ``olp stages`` what each plugin registered. A plugin imports only the
core modules of :data:`olp_core.api.PUBLIC_MODULES`.
"""

from __future__ import annotations

from typing import Callable, TypeVar

import pluggy

__all__ = ["hookimpl", "__version__"]
__version__ = "0.1.0"

_F = TypeVar("_F", bound=Callable[..., object])
hookimpl: Callable[[_F], _F] = pluggy.HookimplMarker("olp")
