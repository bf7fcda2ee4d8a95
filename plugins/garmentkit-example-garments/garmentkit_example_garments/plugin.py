"""The hooks garmentkit calls: this package's garment bundles live in ``garments/`` beside this file,
and it adds one stage, ``turntable`` (``turntable.py``), with its own config section."""

from collections.abc import Callable
from pathlib import Path

from garmentkit.plugins.hookspecs import ComponentSpec, hookimpl
from garmentkit_example_garments.config import TurntableConfig

GARMENTS_DIR = Path(__file__).resolve().parent / "garments"


def _turntable_stage(context):
    from garmentkit_example_garments.turntable import TurntableStage  # imported when the stage is built

    return TurntableStage(context)


@hookimpl
def register_garments(register: Callable[[Path], None]) -> None:
    register(GARMENTS_DIR)  # a folder whose subfolders are bundles


@hookimpl
def register_components(register: Callable[[ComponentSpec], None]) -> None:
    register(ComponentSpec("stage", "turntable", _turntable_stage,
                           "a retarget result's garment from all around: one PNG strip and a GIF (turntable.result=DIR)",
                           config=TurntableConfig))
