"""Look-ups over what the plugins registered: garment bundles and named components."""

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pluggy

from garmentkit.errors import BundleError, ConfigError
from garmentkit.plugins import builtin
from garmentkit.plugins.manager import plugin_manager

BUNDLE_FILE = "garment.yaml"


@dataclass(frozen=True)
class GarmentEntry:
    """Where a garment bundle lives and which plugin registered it."""

    name: str
    path: Path
    plugin: str


def _bundle_dirs(path: Path) -> list[Path]:
    path = Path(path)
    if (path / BUNDLE_FILE).is_file():
        return [path]
    if not path.is_dir():
        return []
    return sorted(p for p in path.iterdir() if (p / BUNDLE_FILE).is_file())


def _builtin_first(hook: pluggy.HookCaller) -> list[pluggy.HookImpl]:
    """A hook's implementations, garmentkit's built-ins first, then plugins in registration order.

    pluggy's ``get_hookimpls()`` lists them in registration order (it *calls* them in reverse), and
    a plugin's ``tryfirst``/``trylast`` moves it in that list, so the built-ins are put first here.
    """
    return sorted(hook.get_hookimpls(), key=lambda impl: impl.plugin is not builtin)


def garment_entries() -> dict[str, GarmentEntry]:
    """All registered garments by name; on a name clash the built-ins win, then the first plugin."""
    entries: dict[str, GarmentEntry] = {}
    pm = plugin_manager()
    for impl in _builtin_first(pm.hook.register_garments):
        plugin_name = pm.get_name(impl.plugin) or "?"
        found: list[Path] = []
        impl.function(register=found.append)
        for bundle_dir in (d for path in found for d in _bundle_dirs(path)):
            name = bundle_dir.name
            if name in entries:
                if entries[name].path.resolve() != bundle_dir.resolve():
                    print(f"warning: garment '{name}' from {plugin_name} ignored: "
                          f"the name is already taken by {entries[name].path}", file=sys.stderr)
                continue
            entries[name] = GarmentEntry(name, bundle_dir, plugin_name)
    return entries


def garment_path(name: str) -> Path:
    """The bundle directory of garment ``name``, or a ``BundleError`` listing what exists."""
    entries = garment_entries()
    if name not in entries:
        available = ", ".join(sorted(entries)) or "none"
        raise BundleError(f"unknown garment '{name}' (available: {available}); add one with `garmentkit add-garment`")
    return entries[name].path


def components(kind: str) -> dict[str, Callable[..., Any]]:
    """Registered factories of one kind (``body_model``, ``detector``, ...) by name."""
    found: dict[str, Callable[..., Any]] = {}

    def register(component_kind: str, name: str, factory: Callable[..., Any]) -> None:
        if component_kind == kind:
            found.setdefault(name, factory)

    for impl in _builtin_first(plugin_manager().hook.register_components):
        impl.function(register=register)
    return found


def component(kind: str, name: str) -> Callable[..., Any]:
    """The factory registered as ``name`` for ``kind``, or a ``ConfigError`` listing the choices."""
    found = components(kind)
    if name not in found:
        raise ConfigError(f"unknown {kind} '{name}' (registered: {', '.join(sorted(found)) or 'none'})")
    return found[name]
