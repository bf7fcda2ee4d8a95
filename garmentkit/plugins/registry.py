"""Look-ups over what the plugins registered: garment bundles and named components.

Each plugin's hook is called on its own (``manager.call_plugin``): the built-ins first, so they win
name clashes whatever order pluggy keeps the hooks in, and a plugin whose hook raises is skipped
with one warning line.
"""

from dataclasses import dataclass
from pathlib import Path

from garmentkit.errors import BundleError, ConfigError
from garmentkit.garment.bundle import BUNDLE_FILE, GarmentEntry
from garmentkit.plugins.hookspecs import COMPONENT_KINDS, ComponentSpec
from garmentkit.plugins.manager import call_plugin, check_path, check_spec, implementers, plugin_manager, warn


@dataclass(frozen=True)
class ComponentEntry:
    """A registered component and the plugin that registered it."""

    spec: ComponentSpec
    plugin: str


def _bundle_dirs(path: Path) -> list[Path]:
    if (path / BUNDLE_FILE).is_file():
        return [path]
    if not path.is_dir():
        return []
    return sorted(p for p in path.iterdir() if (p / BUNDLE_FILE).is_file())


def _collect(hook: str, check) -> list[tuple[str, list]]:
    """(plugin name, what it registered) for each plugin whose ``hook`` ran without error."""
    pm = plugin_manager()
    found = []
    for plugin in implementers(pm, hook):
        items: list = []
        if call_plugin(pm, plugin, hook, register=lambda item: items.append(check(item))):
            found.append((pm.get_name(plugin) or "?", items))
    return found


def garment_entries() -> dict[str, GarmentEntry]:
    """All registered garments by name; on a name clash the built-ins win, then the first plugin."""
    entries: dict[str, GarmentEntry] = {}
    for plugin_name, paths in _collect("register_garments", check_path):
        for bundle_dir in (d for path in paths for d in _bundle_dirs(path)):
            name = bundle_dir.name
            if name in entries:
                if entries[name].path.resolve() != bundle_dir.resolve():
                    warn(f"garment '{name}' from {plugin_name} ignored: the name is already taken by {entries[name].path}")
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


def component_entries(kind: str) -> dict[str, ComponentEntry]:
    """Registered components of one kind by name; on a clash the built-ins win, then the first plugin."""
    if kind not in COMPONENT_KINDS:
        raise ValueError(f"unknown component kind '{kind}'")
    found: dict[str, ComponentEntry] = {}
    for plugin_name, specs in _collect("register_components", check_spec):
        for spec in specs:
            if spec.kind == kind:
                found.setdefault(spec.name, ComponentEntry(spec, plugin_name))
    return found


def component(kind: str, name: str) -> ComponentSpec:
    """The spec registered as ``name`` for ``kind``, or a ``ConfigError`` listing the choices."""
    found = component_entries(kind)
    if name not in found:
        raise ConfigError(f"unknown {kind} '{name}' (registered: {', '.join(sorted(found)) or 'none'})")
    return found[name].spec
