"""Hook specifications a garmentkit plugin can implement, and the spec a component is registered with.

A plugin is a module with functions decorated by ``garmentkit.plugins.hookspecs.hookimpl``,
declared under the entry-point group ``garmentkit`` in its ``pyproject.toml``::

    [project.entry-points.garmentkit]
    my_plugin = "my_package.plugin"

Each ``register_*`` hook receives a ``register`` callable. The built-in components register through
these same hooks (``garmentkit.plugins.builtin``).
"""

import dataclasses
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
    "stage": "a pipeline stage: factory(garmentkit.stages.StageContext) returns a garmentkit.stages.Stage",
}


@dataclass(frozen=True)
class ComponentSpec:
    """One registered component: config keys choose it by ``kind`` and ``name`` (e.g.
    ``body.model=my_body``); ``factory()`` builds it (a stage's ``factory(context)``, given a
    ``garmentkit.stages.StageContext``). A stage may declare ``config``, a dataclass whose fields
    become the config section named after the stage (``garmentkit run NAME NAME.key=value``). A bad
    kind, name or config fails at registration."""

    kind: str
    name: str
    factory: Callable[..., Any]
    description: str = ""
    config: type | None = None

    def __post_init__(self) -> None:
        if self.kind not in COMPONENT_KINDS:
            raise ValueError(f"unknown component kind '{self.kind}' (kinds: {', '.join(sorted(COMPONENT_KINDS))})")
        if not isinstance(self.name, str) or not self.name.strip() or any(c.isspace() or c in "=," for c in self.name):
            raise ValueError(f"{self.kind} name {self.name!r} must be a non-empty word (no spaces, '=' or ',')")
        if not callable(self.factory):
            raise ValueError(f"{self.kind} '{self.name}': factory {self.factory!r} is not callable")
        if self.config is not None and (self.kind != "stage" or not dataclasses.is_dataclass(self.config)
                                        or not isinstance(self.config, type) or not self.name.isidentifier()):
            raise ValueError(f"{self.kind} '{self.name}': config must be a dataclass, given only by a stage "
                             "whose name is a Python identifier (it names the config section)")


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
