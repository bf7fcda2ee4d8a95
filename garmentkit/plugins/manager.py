"""The plugin manager: built-ins plus every installed ``garmentkit`` entry point.

A plugin that fails to import is reported in one line on stderr and skipped. Set
``GARMENTKIT_NO_PLUGINS=1`` to load only the built-ins.
"""

import functools
import importlib.metadata
import os
import sys

import pluggy

from garmentkit.plugins import builtin, hookspecs

ENTRY_POINT_GROUP = "garmentkit"


def _load_entry_points(pm: pluggy.PluginManager) -> None:
    for entry_point in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        if pm.get_plugin(entry_point.name) is not None:
            continue
        try:
            plugin = entry_point.load()
            pm.register(plugin, name=entry_point.name)
        except Exception as exc:  # a broken third-party plugin must not break garmentkit
            reason = " ".join(str(exc).split()) or type(exc).__name__
            print(f"warning: plugin '{entry_point.name}' ({entry_point.value}) skipped: {reason}", file=sys.stderr)


@functools.cache
def plugin_manager() -> pluggy.PluginManager:
    """The process-wide plugin manager, built on first use."""
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    pm.register(builtin, name="garmentkit.builtin")
    if not os.environ.get("GARMENTKIT_NO_PLUGINS"):
        _load_entry_points(pm)
    return pm
