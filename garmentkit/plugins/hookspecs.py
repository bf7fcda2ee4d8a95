"""Hook specifications a garmentkit plugin can implement.

A plugin is a module with functions decorated by ``garmentkit.plugins.hookspecs.hookimpl``,
declared under the entry-point group ``garmentkit`` in its ``pyproject.toml``::

    [project.entry-points.garmentkit]
    my_plugin = "my_package.plugin"

Each ``register_*`` hook receives a ``register`` callable. The built-in components register through
these same hooks (``garmentkit.plugins.builtin``).
"""

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pluggy

PROJECT = "garmentkit"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def register_garments(register: Callable[[Path], None]) -> None:
    """Register garment bundles: a bundle directory, or a folder whose subfolders are bundles."""


@hookspec
def register_components(register: Callable[[str, str, Callable[..., Any]], None]) -> None:
    """Register replaceable components as ``register(kind, name, factory)``.

    Kinds used by garmentkit: ``body_model`` (factory() -> BodyModel), ``detector`` (2D pose +
    person mask), ``clothing_segmenter`` (clothing silhouette), and ``stage`` (synthesize, train,
    refine, export...). Config keys choose a component by name, so a plugin replaces a built-in
    by registering another name and the user selecting it (e.g. ``body.model=my_body``).
    """


@hookspec
def register_commands(cli: Any) -> None:
    """Add commands to the ``garmentkit`` Typer app (``cli`` is a ``typer.Typer``)."""
