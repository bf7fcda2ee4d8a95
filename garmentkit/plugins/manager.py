"""The plugin manager: every installed ``garmentkit`` entry point, garmentkit's own built-ins first.

The built-ins (``garmentkit.plugins.builtin``) are an entry point of garmentkit's own distribution,
found like any third party's. Hooks are called through pluggy one plugin at a time
(``call_plugin``), so a plugin whose hook raises is reported in one line on stderr and skipped
without hiding the others. A plugin that fails to import, or whose ``register_*`` hooks fail when
first tried, is reported once and unregistered. Set ``GARMENTKIT_NO_PLUGINS=1`` to load only the
built-ins.
"""

import functools
import importlib.metadata
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pluggy

from garmentkit.errors import GarmentkitError
from garmentkit.plugins import hookspecs

ENTRY_POINT_GROUP = "garmentkit"
#: The entry point of garmentkit's own built-in plugin (``pyproject.toml``).
BUILTIN_NAME = "garmentkit.builtin"


def reason(exc: BaseException) -> str:
    """An exception as one short line."""
    return " ".join(str(exc).split()) or type(exc).__name__


def warn(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr)


def call_plugin(pm: pluggy.PluginManager, plugin: Any, hook: str, **kwargs: Any) -> bool:
    """Call ``hook`` of ``plugin`` alone through pluggy; False (and one warning line) if it raised."""
    others = [p for p in pm.get_plugins() if p is not plugin]
    try:
        pm.subset_hook_caller(hook, remove_plugins=others)(**kwargs)
    except Exception as exc:  # a broken third-party plugin must not break garmentkit
        warn(f"plugin '{pm.get_name(plugin)}' skipped: {hook}: {reason(exc)}")
        return False
    return True


def implementers(pm: pluggy.PluginManager, hook: str) -> list[Any]:
    """Plugins implementing ``hook``, garmentkit's built-ins first, then in registration order
    (pluggy's ``get_hookimpls()`` lists registration order, moved by ``tryfirst``/``trylast``)."""
    plugins = list(dict.fromkeys(impl.plugin for impl in getattr(pm.hook, hook).get_hookimpls()))
    return sorted(plugins, key=lambda plugin: pm.get_name(plugin) != BUILTIN_NAME)


def check_path(item: Any) -> Path:
    """What ``register_garments`` may register: a path."""
    if not isinstance(item, (str, os.PathLike)):
        raise TypeError(f"register_garments takes a folder path, not {type(item).__name__}")
    return Path(item)


def check_spec(item: Any) -> hookspecs.ComponentSpec:
    """What ``register_components`` may register: a ``ComponentSpec``."""
    if not isinstance(item, hookspecs.ComponentSpec):
        raise TypeError(f"register_components takes a garmentkit.plugins.hookspecs.ComponentSpec, not {type(item).__name__}")
    return item


#: Hooks tried once when a plugin loads (cheap: they only name things), with what checks each item.
CHECKED_HOOKS: dict[str, Callable[[Any], Any]] = {"register_garments": check_path, "register_components": check_spec}


def _works(pm: pluggy.PluginManager, plugin: Any) -> bool:
    return all(call_plugin(pm, plugin, hook, register=check) for hook, check in CHECKED_HOOKS.items()
               if plugin in implementers(pm, hook))


def _entry_points(builtin_only: bool) -> list[importlib.metadata.EntryPoint]:
    """The group's entry points, the built-in one first; a missing built-in one means a broken install."""
    found = list(importlib.metadata.entry_points(group=ENTRY_POINT_GROUP))
    if not any(e.name == BUILTIN_NAME for e in found):
        raise GarmentkitError(f"garmentkit's built-in plugin (entry point '{BUILTIN_NAME}') is not installed: "
                              "install garmentkit with `bash scripts/setup.sh` or `pip install -e .`")
    return sorted((e for e in found if e.name == BUILTIN_NAME or not builtin_only), key=lambda e: e.name != BUILTIN_NAME)


def _load_entry_points(pm: pluggy.PluginManager, builtin_only: bool) -> None:
    for entry_point in _entry_points(builtin_only):
        if pm.get_plugin(entry_point.name) is not None:
            continue
        try:
            plugin = entry_point.load()
            pm.register(plugin, name=entry_point.name)
        except Exception as exc:
            warn(f"plugin '{entry_point.name}' ({entry_point.value}) skipped: {reason(exc)}")
            continue
        if not _works(pm, plugin):
            pm.unregister(plugin)


@functools.cache
def plugin_manager() -> pluggy.PluginManager:
    """The process-wide plugin manager, built on first use."""
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    _load_entry_points(pm, builtin_only=bool(os.environ.get("GARMENTKIT_NO_PLUGINS")))
    return pm
