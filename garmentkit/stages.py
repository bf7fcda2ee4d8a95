"""The stage interface: a stage is built with a ``StageContext`` and run on a garment bundle.

A stage (synthesize, train, evaluate, benchmark, or a plugin's) registers as a component of kind
``stage`` (``ComponentSpec("stage", name, factory, description, config=...)``); the edge (CLI,
Python API, pipeline) builds the context once and calls ``factory(context)``. ``garmentkit
list-stages`` lists the stages and ``garmentkit run NAME`` runs any of them. A stage keeps its
outputs in folders keyed by what they depend on, so running it again with the same inputs finds
them and skips the work.
"""

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from garmentkit.body.model import BodyModel
from garmentkit.frontend.detect import Frontend
from garmentkit.garment.bundle import GarmentBundle


@dataclass
class StageResult:
    """What a stage run produced: its output folder, the files written and a short summary."""

    folder: Path
    files: list[Path] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)  # counts and measures, JSON-ready
    skipped: bool = False  # everything was already there for this config


@dataclass
class StageContext:
    """What a stage gets from the edge: the validated config (``garmentkit.config_schema.
    GarmentkitConfig``: every section a typed dataclass), the configured body model and front end,
    whether to show progress bars, and the checkpoint a garment name stands for (``train.init``). The
    factories build on first use and return the same object after; ``body_factory`` is picklable, so
    worker processes build their own body model with it."""

    config: Any
    body_factory: Callable[[], BodyModel]
    frontend_factory: Callable[[], Frontend]
    progress: bool = True
    section_name: str = ""  # the stage this context was handed to (names a plugin stage's own section)
    checkpoint_of: Callable[[str], Path | None] = lambda garment: None  # a garment's checkpoint by name (train.init)

    @property
    def body(self) -> BodyModel:
        return self.body_factory()

    @property
    def frontend(self) -> Frontend:
        return self.frontend_factory()

    @property
    def section(self) -> Any:
        """The stage's own config section (``config.<stage name>``)."""
        if not self.section_name or not hasattr(self.config, self.section_name):
            raise AttributeError(f"stage '{self.section_name}' declares no config section")
        return getattr(self.config, self.section_name)


class Stage(Protocol):
    """One step of the pipeline, built by its ``ComponentSpec.factory(context)``. Its name and
    description are those of its spec (listed without building the stage)."""

    def run(self, bundle: GarmentBundle) -> StageResult:
        """Run on ``bundle``; write files, return what was made."""
        ...
