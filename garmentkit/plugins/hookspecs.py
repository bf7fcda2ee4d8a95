"""Hook specifications a garmentkit plugin can implement, and the spec a component is registered with.

A plugin is a module with functions decorated by ``garmentkit.plugins.hookspecs.hookimpl``,
declared under the entry-point group ``garmentkit`` in its ``pyproject.toml``::

    [project.entry-points.garmentkit]
    my_plugin = "my_package.plugin"

Each ``register_*`` hook receives a ``register`` callable. The built-in components register through
these same hooks (``garmentkit.plugins.builtin``).
"""

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pluggy

PROJECT = "garmentkit"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)

#: The kinds of replaceable component, and what a factory of each kind returns.
COMPONENT_KINDS: dict[str, str] = {
    "body_model": "a garmentkit.body.BodyModel",
    "detector": "a 2D pose + person-mask detector (garmentkit.frontend.detector.Detector)",
    "clothing_segmenter": "a clothing-silhouette estimator (garmentkit.frontend.clothing.ClothingSegmenter)",
    "stage": "a pipeline stage (garmentkit.stages.Stage): a garment bundle and a config in, files out",
}


@dataclass(frozen=True)
class ComponentSpec:
    """One registered component: config keys choose it by ``kind`` and ``name`` (e.g.
    ``body.model=my_body``); ``factory()`` builds it. A bad kind or name fails at registration."""

    kind: str
    name: str
    factory: Callable[[], Any]
    description: str = ""

    def __post_init__(self) -> None:
        if self.kind not in COMPONENT_KINDS:
            raise ValueError(f"unknown component kind '{self.kind}' (kinds: {', '.join(sorted(COMPONENT_KINDS))})")
        if not isinstance(self.name, str) or not self.name.strip() or any(c.isspace() or c in "=," for c in self.name):
            raise ValueError(f"{self.kind} name {self.name!r} must be a non-empty word (no spaces, '=' or ',')")
        if not callable(self.factory):
            raise ValueError(f"{self.kind} '{self.name}': factory {self.factory!r} is not callable")


@hookspec
def register_garments(register: Callable[[Path], None]) -> None:
    """Register garment bundles: a bundle directory, or a folder whose subfolders are bundles."""


@hookspec
def register_components(register: Callable[[ComponentSpec], None]) -> None:
    """Register replaceable components as ``register(ComponentSpec(kind, name, factory, description))``.

    Kinds are the keys of ``COMPONENT_KINDS``. A plugin replaces a built-in by registering another
    name and the user selecting it in the config.
    """


@hookspec
def register_commands(cli: Any) -> None:
    """Add commands to the ``garmentkit`` Typer app (``cli`` is a ``typer.Typer``)."""
