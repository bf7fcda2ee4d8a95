"""The stage interface: a garment bundle plus a config in, files out.

Stages (synthesize, and the train, refine, export and benchmark stages that build on it) register
as components of kind ``stage`` through the plugin hook, the built-ins like any third party's;
``garmentkit list-stages`` lists them. A stage keeps its outputs in folders keyed by what they
depend on, so running it again with the same inputs finds them and skips the work.
"""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from garmentkit.garment.bundle import GarmentBundle


@dataclass
class StageResult:
    """What a stage run produced: its output folder, the files written and a short summary."""

    folder: Path
    files: list[Path] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)  # counts and measures, JSON-ready
    skipped: bool = False  # everything was already there for this config



class Stage(Protocol):
    """One step of the pipeline, run against whichever garment is selected. Its name and
    description are those of its ``ComponentSpec`` (listed without building the stage)."""

    def run(self, bundle: GarmentBundle, cfg: Any, progress: bool = True) -> StageResult:
        """Run on ``bundle`` with the composed config ``cfg``; write files, return what was made."""
        ...
